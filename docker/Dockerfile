# brdfmapd container image, multi-stage: a build stage with the Debian 12 toolchain and -dev
# packages, and a runtime stage with only the shared libraries, running as a non-root user.
#
#   docker build -f docker/Dockerfile -t brdfmapd .          (from the repository root)
#   docker run --rm -p 127.0.0.1:8080:8080 -v brdfmap-data:/var/lib/brdfmap brdfmapd
#
# BASE_IMAGE may be any Debian 12 (bookworm) image; the tests build it with podman on a
# debootstrap base (tests/container/run.sh) because no registry is reachable there.
ARG BASE_IMAGE=debian:bookworm-slim

FROM ${BASE_IMAGE} AS build
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      build-essential cmake pkg-config ca-certificates \
      libeigen3-dev nlohmann-json3-dev libcpp-httplib-dev libopenimageio-dev libspdlog-dev \
      libpq-dev zlib1g-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY CMakeLists.txt ./
COPY core core
COPY server server
# The daemon serves api/openapi.yaml (GET /openapi.yaml), compiled in at build time.
COPY api api
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release \
      -DBRDFMAP_BUILD_TESTS=OFF -DBRDFMAP_BUILD_BENCH=OFF \
 && cmake --build /build -j"$(nproc)" --target brdfmapd brdfmap \
 && strip /build/server/daemon/brdfmapd /build/server/cli/brdfmap \
      /build/core/image/libbrdfmap_image_oiio.so

FROM ${BASE_IMAGE} AS runtime
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libcpp-httplib0.11 libopenimageio2.4 libspdlog1.10 libpq5 fonts-dejavu-core curl \
      ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --user-group --home-dir /var/lib/brdfmap \
      --shell /usr/sbin/nologin brdfmap \
 && mkdir -p /var/lib/brdfmap \
 && chown brdfmap:brdfmap /var/lib/brdfmap
COPY --from=build /build/server/daemon/brdfmapd /build/server/cli/brdfmap /usr/local/bin/
# The image plug-in (OpenImageIO: EXR, environment maps, plots), opened by both executables on
# first use from ../lib/brdfmap/ relative to their own directory.
COPY --from=build /build/core/image/libbrdfmap_image_oiio.so /usr/local/lib/brdfmap/
# Inside the container the service listens on every interface of the container's own network
# namespace; publish it on the host's loopback only (-p 127.0.0.1:8080:8080).
ENV BRDFMAP_HOST=0.0.0.0 \
    BRDFMAP_PORT=8080 \
    BRDFMAP_DATA_DIR=/var/lib/brdfmap
USER brdfmap
WORKDIR /var/lib/brdfmap
VOLUME ["/var/lib/brdfmap"]
EXPOSE 8080
STOPSIGNAL SIGTERM
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD curl -fsS "http://127.0.0.1:${BRDFMAP_PORT}/readyz" > /dev/null || exit 1
ENTRYPOINT ["/usr/local/bin/brdfmapd"]
