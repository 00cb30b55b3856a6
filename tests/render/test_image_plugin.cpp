// The image plug-in is loaded on demand (core/image/image_backend.h) and the PNG encoder that
// needs no plug-in writes what a PNG decoder reads back. This executable links brdfmap_image
// only, never OpenImageIO itself: whether OpenImageIO is in the process is the plug-in's doing.
// The PNG is decoded here with zlib alone (an independent reading of the format).
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "image/display_pixels.h"
#include "image/image_backend.h"
#include "image/image_io.h"
#include "image/plots.h"
#include "image/png_writer.h"
#include "math/errors.h"
#include "synth/analytic_brdfs.h"
#include "test_brdfs.h"

using namespace brdfmap;

namespace {

bool open_image_io_mapped() {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    if (line.find("libOpenImageIO") != std::string::npos) return true;
  }
  return false;
}

RenderImage holey_render() {
  static const AnisotropicWard ward(WardParameters{});
  const test::ThetaCutoffBrdf measured(ward, degrees_to_radians(75.0));
  RenderOptions options;
  options.size = 37;
  return render_sphere(measured, {directional_light_from_degrees(30.0, 0.0, {3.0, 2.0, 1.0})},
                       options);
}

std::uint32_t read_u32(const std::vector<unsigned char>& bytes, std::size_t at) {
  return (std::uint32_t{bytes.at(at)} << 24) | (std::uint32_t{bytes.at(at + 1)} << 16) |
         (std::uint32_t{bytes.at(at + 2)} << 8) | std::uint32_t{bytes.at(at + 3)};
}

/// Decodes an 8-bit RGB, non-interlaced PNG with any of the five row filters; checks every
/// chunk's CRC. Returns the pixels and sets width and height.
std::vector<unsigned char> decode_png_rgb8(const std::vector<unsigned char>& png, int& width,
                                           int& height) {
  const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  REQUIRE(png.size() > 8);
  REQUIRE(std::equal(signature, signature + 8, png.begin()));
  std::vector<unsigned char> compressed;
  bool ended = false;
  for (std::size_t at = 8; at < png.size() && !ended;) {
    const std::uint32_t length = read_u32(png, at);
    const std::string type(png.begin() + at + 4, png.begin() + at + 8);
    REQUIRE(at + 12 + length <= png.size());
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), png.data() + at + 4, length + 4);
    REQUIRE(read_u32(png, at + 8 + length) == crc);
    const unsigned char* data = png.data() + at + 8;
    if (type == "IHDR") {
      width = static_cast<int>(read_u32(png, at + 8));
      height = static_cast<int>(read_u32(png, at + 12));
      REQUIRE(data[8] == 8);   // bit depth
      REQUIRE(data[9] == 2);   // RGB
      REQUIRE(data[12] == 0);  // not interlaced
    } else if (type == "IDAT") {
      compressed.insert(compressed.end(), data, data + length);
    } else if (type == "IEND") {
      ended = true;
    }
    at += 12 + length;
  }
  REQUIRE(ended);
  const std::size_t stride = 3 * static_cast<std::size_t>(width);
  std::vector<unsigned char> raw((stride + 1) * height);
  uLongf raw_size = raw.size();
  REQUIRE(uncompress(raw.data(), &raw_size, compressed.data(), compressed.size()) == Z_OK);
  REQUIRE(raw_size == raw.size());
  std::vector<unsigned char> pixels(stride * height);
  for (int y = 0; y < height; ++y) {
    const unsigned char filter = raw[y * (stride + 1)];
    const unsigned char* in = &raw[y * (stride + 1) + 1];
    unsigned char* out = &pixels[y * stride];
    const unsigned char* up = y > 0 ? &pixels[(y - 1) * stride] : nullptr;
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= 3 ? out[i - 3] : 0, b = up ? up[i] : 0, c = (up && i >= 3) ? up[i - 3] : 0;
      int predictor = 0;
      if (filter == 1) predictor = a;
      if (filter == 2) predictor = b;
      if (filter == 3) predictor = (a + b) / 2;
      if (filter == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        predictor = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
      }
      REQUIRE(filter <= 4);
      out[i] = static_cast<unsigned char>(in[i] + predictor);
    }
  }
  return pixels;
}

}  // namespace

TEST_CASE("A PNG preview is encoded without loading the image plug-in and decodes exactly") {
  REQUIRE_FALSE(image_detail::image_backend_loaded());
  REQUIRE_FALSE(open_image_io_mapped());
  const RenderImage image = holey_render();
  PngOptions options;
  options.exposure_ev = 0.5;
  options.checker_size = 3;
  const std::vector<unsigned char> png = encode_png(image, options);
  int width = 0, height = 0;
  const std::vector<unsigned char> pixels = decode_png_rgb8(png, width, height);
  REQUIRE(width == image.size);
  REQUIRE(height == image.size);
  REQUIRE(pixels == image_detail::render_to_srgb8(image, options));
  // Same pixels, same bytes (no time stamp).
  REQUIRE(encode_png(image, options) == png);
  REQUIRE_FALSE(image_detail::image_backend_loaded());
  REQUIRE_FALSE(open_image_io_mapped());
}

/// The chunk types of a PNG in file order.
std::vector<std::string> chunk_types(const std::vector<unsigned char>& png) {
  std::vector<std::string> types;
  for (std::size_t at = 8; at + 8 <= png.size(); at += 12 + read_u32(png, at)) {
    types.emplace_back(png.begin() + at + 4, png.begin() + at + 8);
  }
  return types;
}

/// `width` x `height` RGB test pixels: "noise" is uniform random bytes (incompressible, so
/// deflate's output outgrows its input), "shaded" a flat background with a smooth disc.
std::vector<unsigned char> test_pixels(int width, int height, bool noise, std::uint64_t seed) {
  std::vector<unsigned char> pixels(3 * static_cast<std::size_t>(width) * height);
  std::mt19937_64 random(seed);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      unsigned char* p = &pixels[3 * (static_cast<std::size_t>(y) * width + x)];
      const double u = (x + 0.5) / width - 0.5, v = (y + 0.5) / height - 0.5;
      const bool inside = u * u + v * v < 0.2;
      for (int c = 0; c < 3; ++c) {
        p[c] = noise    ? static_cast<unsigned char>(random() & 0xffu)
               : inside ? static_cast<unsigned char>(255.0 * (0.5 + u * (c + 1) * 0.4 - v * 0.3))
                        : kPngBackground;
      }
    }
  }
  return pixels;
}

TEST_CASE("The band-parallel PNG encoder decodes to its pixels at every size and thread count") {
  struct Size {
    int width, height;
  };
  // 1 x 1; odd widths; one band only; several bands with a short last one (513 is 42 rows a
  // band); a width whose one row exceeds a band (a band a row).
  const std::vector<Size> sizes = {{1, 1},   {1, 5},     {5, 1},     {2, 3},
                                   {37, 37}, {513, 300}, {256, 512}, {30001, 3}};
  REQUIRE(image_detail::png_band_rows(513) == 42);
  REQUIRE(image_detail::png_band_rows(30001) == 1);
  for (const Size size : sizes) {
    for (const bool noise : {false, true}) {
      CAPTURE(size.width, size.height, noise);
      const std::vector<unsigned char> pixels =
          test_pixels(size.width, size.height, noise, 1000u * size.width + size.height);
      const std::vector<unsigned char> png =
          image_detail::encode_png_rgb8(pixels.data(), size.width, size.height, 1);
      REQUIRE(chunk_types(png) == std::vector<std::string>{"IHDR", "sRGB", "IDAT", "IEND"});
      int width = 0, height = 0;
      // Checks the signature and every chunk's CRC; zlib's uncompress checks the stream's
      // Adler-32 and that it ends where the IDAT does.
      REQUIRE(decode_png_rgb8(png, width, height) == pixels);
      REQUIRE(width == size.width);
      REQUIRE(height == size.height);
      for (const int threads : {2, 3, 0}) {
        CAPTURE(threads);
        REQUIRE(image_detail::encode_png_rgb8(pixels.data(), size.width, size.height, threads) ==
                png);
      }
      const std::size_t raw = pixels.size() + static_cast<std::size_t>(size.height);
      if (noise) {
        // Incompressible: deflate's stored blocks, a few bytes over the raw size.
        REQUIRE(png.size() < raw + raw / 50 + 200);
      } else if (size.width >= 256) {
        // The flat background and the smooth disc (a gradient per channel) to under a fifth.
        REQUIRE(png.size() < raw / 5);
      }
    }
  }
}

TEST_CASE("A preview's PNG is the same on any thread count and its errors name the cause") {
  const RenderImage image = holey_render();
  PngOptions options;
  options.checker_size = 2;
  const std::vector<unsigned char> png = encode_png(image, options, 1);
  int width = 0, height = 0;
  REQUIRE(decode_png_rgb8(png, width, height) == image_detail::render_to_srgb8(image, options));
  REQUIRE(encode_png(image, options, 2) == png);
  REQUIRE(encode_png(image, options, 0) == png);
  // A one-pixel render.
  static const AnisotropicWard ward(WardParameters{});
  RenderOptions one_pixel;
  one_pixel.size = 1;
  const RenderImage dot =
      render_sphere(ward, {directional_light_from_degrees(0.0, 0.0)}, one_pixel);
  REQUIRE(decode_png_rgb8(encode_png(dot, options, 2), width, height) ==
          image_detail::render_to_srgb8(dot, options));
  REQUIRE(width == 1);
  REQUIRE(height == 1);

  REQUIRE_THROWS_WITH(encode_png(image, options, -1), Catch::Contains("threads"));
  REQUIRE_THROWS_WITH(encode_png(image, options, 257), Catch::Contains("threads"));
  REQUIRE_THROWS_WITH(image_detail::encode_png_rgb8(
                          0, 4, [](int, unsigned char*) {}, 1),
                      Catch::Contains("0 x 4"));
  // What the row source throws reaches the caller from the encoder's threads.
  const image_detail::PngRowSource failing = [](int row, unsigned char* out) {
    if (row == 300) throw FormatError("row 300 cannot be read");
    std::fill(out, out + 3 * 64, 0);
  };
  REQUIRE_THROWS_AS(image_detail::encode_png_rgb8(64, 400, failing, 2), FormatError);
  options.checker_size = 0;
  REQUIRE_THROWS_WITH(encode_png(image, options, 2), Catch::Contains("checker_size"));
}

TEST_CASE("The display code lookup gives the sRGB curve's code for every value") {
  const double scale = std::exp2(0.0);
  std::mt19937_64 random(29);
  std::uniform_real_distribution<double> unit(-0.1, 1.2);
  for (int k = 0; k < 200000; ++k) {
    const double v = k < 100000 ? unit(random) : std::pow(10.0, -8.0 + 8.0 * unit(random));
    REQUIRE(image_detail::srgb8_of_scaled(v * scale) == tone_map_to_srgb8(v, 0.0));
  }
  // Both sides of every step: the smallest value of each code and the largest of the one below.
  for (int code = 1; code <= 255; ++code) {
    double low = 0.0, high = 1.0;
    while (std::nextafter(low, high) < high) {
      const double middle = low + 0.5 * (high - low);
      (tone_map_to_srgb8(middle, 0.0) >= code ? high : low) = middle;
    }
    REQUIRE(image_detail::srgb8_of_scaled(high) == code);
    REQUIRE(image_detail::srgb8_of_scaled(low) == code - 1);
  }
  REQUIRE(image_detail::srgb8_of_scaled(std::nan("")) == 0);
  REQUIRE(image_detail::srgb8_of_scaled(HUGE_VAL) == tone_map_to_srgb8(HUGE_VAL, 0.0));
}

TEST_CASE("A render encoded while it goes on equals the render and its PNG one after the other") {
  static const AnisotropicWard ward(WardParameters{});
  const test::ThetaCutoffBrdf measured(ward, degrees_to_radians(75.0));
  const std::vector<DirectionalLight> lights = {
      directional_light_from_degrees(30.0, 0.0, {3.0, 2.0, 1.0}),
      directional_light_from_degrees(50.0, 120.0)};
  PngOptions png;
  png.checker_size = 3;
  for (const int size : {1, 37, 300}) {
    RenderOptions options;
    options.size = size;
    const RenderImage reference = render_sphere(measured, lights, options);
    const std::vector<unsigned char> reference_png = encode_png(reference, png, 1);
    for (const int render_threads : {1, 2}) {
      for (const int encode_threads : {1, 2, 0}) {
        CAPTURE(size, render_threads, encode_threads);
        options.threads = render_threads;
        std::atomic<int> rows_reported{0};
        options.row_done = [&rows_reported](int) { ++rows_reported; };
        const RenderedPng rendered =
            render_sphere_png(measured, lights, options, png, encode_threads);
        REQUIRE(rows_reported.load() == size);
        REQUIRE(rendered.image.rgb == reference.rgb);
        REQUIRE(rendered.image.on_sphere == reference.on_sphere);
        REQUIRE(rendered.image.hole == reference.hole);
        REQUIRE(rendered.image.covered_pixels == reference.covered_pixels);
        REQUIRE(rendered.image.hole_pixels == reference.hole_pixels);
        REQUIRE(rendered.png == reference_png);
      }
    }
  }
  REQUIRE(render_sphere(measured, lights, RenderOptions{}).hole_pixels > 0);
  // A cancelled render stops the encoder that waits on its rows (no hang) and is reported.
  RenderOptions cancelled;
  cancelled.size = 300;
  cancelled.threads = 2;
  std::atomic<int> polls{0};
  cancelled.keep_going = [&polls] { return ++polls < 100; };
  REQUIRE_THROWS_AS(render_sphere_png(measured, lights, cancelled, png, 2), Cancelled);
  png.checker_size = 0;
  REQUIRE_THROWS_WITH(render_sphere_png(measured, lights, RenderOptions{}, png, 1),
                      Catch::Contains("checker_size"));
}

TEST_CASE("The unscaled float lookup gives the double lookup's code for every float") {
  auto of_bits = [](std::uint32_t bits) {
    float value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
  };
  // Every float from just below the step to code 1 (about 1.5e-4) up to 1.0f, one by one.
  const std::uint32_t first = 0x39000000u, one = 0x3f800000u;
  REQUIRE(image_detail::srgb8_of_scaled(static_cast<double>(of_bits(first))) == 0);
  std::size_t mismatches = 0;
  for (std::uint32_t bits = first; bits <= one; ++bits) {
    const float value = of_bits(bits);
    mismatches += image_detail::srgb8_of_unscaled_float(value) !=
                  image_detail::srgb8_of_scaled(static_cast<double>(value));
  }
  REQUIRE(mismatches == 0);
  // Below it, above 1, negative, infinite, NaN and denormal values, by random bit patterns.
  std::mt19937 random(7);
  for (int k = 0; k < 1000000; ++k) {
    const float value = of_bits(static_cast<std::uint32_t>(random()));
    if (std::isnan(value)) {
      REQUIRE(image_detail::srgb8_of_unscaled_float(value) == 0);
    } else {
      REQUIRE(image_detail::srgb8_of_unscaled_float(value) ==
              image_detail::srgb8_of_scaled(static_cast<double>(value)));
    }
  }
  for (const float value : {0.0f, -0.0f, 1.0f, std::nextafter(1.0f, 0.0f), HUGE_VALF, -HUGE_VALF,
                            std::numeric_limits<float>::denorm_min()}) {
    REQUIRE(image_detail::srgb8_of_unscaled_float(value) ==
            image_detail::srgb8_of_scaled(static_cast<double>(value)));
  }
  // The display codes of a render at exposure 0 (the table's path, the encoder's default) are
  // the documented rule's, pixel by pixel.
  const RenderImage image = holey_render();
  std::vector<unsigned char> expected(3 * image.on_sphere.size());
  for (std::size_t i = 0; i < image.on_sphere.size(); ++i) {
    const int row = static_cast<int>(i) / image.size, column = static_cast<int>(i) % image.size;
    for (int c = 0; c < 3; ++c) {
      expected[3 * i + c] = !image.on_sphere[i] ? kPngBackground
                            : image.hole[i]
                                ? (c == 1 || !hole_checker_is_magenta(row, column, 8) ? 0 : 255)
                                : tone_map_to_srgb8(image.rgb[3 * i + c], 0.0);
    }
  }
  REQUIRE(image_detail::render_to_srgb8(image, PngOptions{}) == expected);
}

TEST_CASE("An EXR loads the image plug-in on first use, and its errors keep their types") {
  const RenderImage image = holey_render();
  const std::vector<unsigned char> exr = encode_exr(image);
  REQUIRE(exr.size() > 4);
  REQUIRE(read_u32(exr, 0) == 0x762f3101u);  // the OpenEXR magic number, 20000630 little-endian
  REQUIRE(image_detail::image_backend_loaded());
  REQUIRE(open_image_io_mapped());
  // An InvalidArgument thrown inside the plug-in is caught as one here.
  DistributionPlotData data;
  data.fitted.theta_h = {0.1, 0.2};
  data.fitted.phi_h = {0.0};
  data.fitted.values = {1.0};  // two cells, one value
  REQUIRE_THROWS_AS(plot_distribution_png(data), InvalidArgument);
  REQUIRE_THROWS_WITH(read_environment_map("/nonexistent/sky.exr"),
                      Catch::Contains("/nonexistent/sky.exr"));
}
