# brdfmap_service: the HTTP fitting service as a library (config, job store, worker pool,
# routes; sub-folders http/, jobs/, store/, routes/, web/); brdfmapd: its thin main.
# cpp-httplib has no CMake config on Debian: pkg-config.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)

# The service serves its own API description (GET /openapi.yaml): api/openapi.yaml compiled in.
set(BRDFMAP_OPENAPI_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/openapi_yaml.h)
add_custom_command(OUTPUT ${BRDFMAP_OPENAPI_HEADER}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/api/openapi.yaml
          -DOUTPUT=${BRDFMAP_OPENAPI_HEADER} -DSYMBOL=kOpenApiYaml
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/api/openapi.yaml ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "api/openapi.yaml -> generated/openapi_yaml.h")

# The web viewer (GET /): web/ inlined into one page and embedded as a header.
set(BRDFMAP_VIEWER_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.css
  ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.js)
set(BRDFMAP_VIEWER_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/daemon/viewer_page.h)
add_custom_command(OUTPUT ${BRDFMAP_VIEWER_HEADER} ${CMAKE_CURRENT_BINARY_DIR}/viewer/index.html
  COMMAND ${CMAKE_COMMAND} -DWEB_DIR=${CMAKE_CURRENT_SOURCE_DIR}/web
          -DOUTPUT=${BRDFMAP_VIEWER_HEADER}
          -DPAGE_OUTPUT=${CMAKE_CURRENT_BINARY_DIR}/viewer/index.html
          -P ${CMAKE_CURRENT_SOURCE_DIR}/web/embed_page.cmake
  DEPENDS ${BRDFMAP_VIEWER_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/web/embed_page.cmake
  COMMENT "server/daemon/web -> viewer_page.h")

add_library(brdfmap_service STATIC
  server_config.cpp
  store/data_dir_lock.cpp
  http/connection_guard.cpp
  http/head_limits.cpp
  http/request_framing.cpp
  http/problem.cpp
  store/job_store.cpp
  jobs/worker_job_queue.cpp
  jobs/job_manager.cpp
  http/metrics.cpp
  http/server_timing.cpp
  http/thread_slice.cpp
  routes/render_cache.cpp
  routes/render_flights.cpp
  routes/job_document.cpp
  jobs/render_pool.cpp
  jobs/finished_jobs.cpp
  jobs/thread_priority.cpp
  jobs/work_slots.cpp
  http/http_params.cpp
  jobs/fit_backend.cpp
  jobs/fit_upload.cpp
  service.cpp
  heap_release.cpp
  routes/service_routes.cpp
  routes/result_routes.cpp
  routes/export_routes.cpp
  ${BRDFMAP_OPENAPI_HEADER}
  routes/viewer_routes.cpp
  ${BRDFMAP_VIEWER_HEADER}
)
target_include_directories(brdfmap_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(brdfmap_service PRIVATE BRDFMAP_VERSION="${PROJECT_VERSION}")
target_link_libraries(brdfmap_service
  PUBLIC brdfmap_core brdfmap_json brdfmap_image PkgConfig::HTTPLIB spdlog::spdlog
         nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE brdfmap_warnings)

# The PostgreSQL job store shared by brdfmapd replicas: libpq's C API (PkgConfig::LIBPQ, found
# at the top level so that the tests see it too).
add_library(brdfmap_postgres_store STATIC store/postgres_job_store.cpp jobs/replica_job_manager.cpp)
target_link_libraries(brdfmap_postgres_store
  PUBLIC brdfmap_service PkgConfig::LIBPQ
  PRIVATE brdfmap_warnings)

add_executable(brdfmapd main.cpp)
target_link_libraries(brdfmapd PRIVATE brdfmap_service brdfmap_postgres_store brdfmap_warnings)
install(TARGETS brdfmapd RUNTIME DESTINATION bin)
