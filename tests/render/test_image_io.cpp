// Image files: EXR renders read back with the same size and values, PNGs are valid and draw
// holes and the tone curve as documented, environment maps read back (EXR, HDR).
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "image/image_io.h"
#include "math/errors.h"
#include "synth/analytic_brdfs.h"
#include "test_brdfs.h"

using namespace brdfmap;

namespace {

std::filesystem::path temp_path(const std::string& name) {
  static std::atomic<int> counter{0};
  const auto dir =
      std::filesystem::temp_directory_path() / ("brdfmap_image_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / (std::to_string(counter++) + "_" + name);
}

std::vector<unsigned char> read_all(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A render with holes (view or light above 75 degrees) and lit pixels.
RenderImage holey_render() {
  static const AnisotropicWard ward(WardParameters{});
  const test::ThetaCutoffBrdf measured(ward, degrees_to_radians(75.0));
  RenderOptions options;
  options.size = 40;
  return render_sphere(measured, {directional_light_from_degrees(30.0, 0.0, {3.0, 2.0, 1.0})},
                       options);
}

}  // namespace

TEST_CASE("sRGB tone curve and exposure") {
  REQUIRE(tone_map_to_srgb8(0.0, 0.0) == 0);
  REQUIRE(tone_map_to_srgb8(1.0, 0.0) == 255);
  REQUIRE(tone_map_to_srgb8(7.0, 0.0) == 255);
  REQUIRE(tone_map_to_srgb8(-1.0, 0.0) == 0);
  REQUIRE(tone_map_to_srgb8(0.5, 0.0) == 188);   // 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354
  REQUIRE(tone_map_to_srgb8(0.25, 1.0) == 188);  // one stop up
  REQUIRE(tone_map_to_srgb8(0.002, 0.0) == 7);   // linear toe: 12.92 * 0.002 * 255 = 6.6
}

TEST_CASE("EXR render reads back with the same size, values and masks") {
  const RenderImage image = holey_render();
  REQUIRE(image.hole_pixels > 0);
  const auto path = temp_path("render.exr");
  write_render(path.string(), image);
  auto input = OIIO::ImageInput::open(path.string());
  REQUIRE(input);
  const OIIO::ImageSpec spec = input->spec();
  REQUIRE(spec.width == image.size);
  REQUIRE(spec.height == image.size);
  REQUIRE(spec.nchannels == 5);
  REQUIRE(spec.alpha_channel == 3);
  const int hole_channel = spec.channelindex("hole");
  REQUIRE(hole_channel == 4);
  REQUIRE(spec.channelindex("R") == 0);
  std::vector<float> pixels(5 * static_cast<std::size_t>(image.size) * image.size);
  REQUIRE(input->read_image(0, 0, 0, 5, OIIO::TypeDesc::FLOAT, pixels.data()));
  for (std::size_t i = 0; i < image.on_sphere.size(); ++i) {
    for (int c = 0; c < 3; ++c) REQUIRE(pixels[5 * i + c] == image.rgb[3 * i + c]);
    REQUIRE(pixels[5 * i + 3] == (image.on_sphere[i] ? 1.0f : 0.0f));
    REQUIRE(pixels[5 * i + 4] == (image.hole[i] ? 1.0f : 0.0f));
  }
  // The in-memory encoder produces the very same file, also a second later (no time stamp).
  REQUIRE(encode_exr(image) == read_all(path));
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  REQUIRE(encode_exr(image) == read_all(path));
}

TEST_CASE("PNG render is valid and draws holes, sphere and background as documented") {
  const RenderImage image = holey_render();
  PngOptions options;
  options.exposure_ev = 1.0;
  options.checker_size = 4;
  const auto path = temp_path("render.png");
  write_render(path.string(), image, options);
  REQUIRE(encode_png(image, options) == read_all(path));
  auto input = OIIO::ImageInput::open(path.string());
  REQUIRE(input);
  REQUIRE(std::string(input->format_name()) == "png");
  const OIIO::ImageSpec spec = input->spec();
  REQUIRE(spec.width == image.size);
  REQUIRE(spec.height == image.size);
  REQUIRE(spec.nchannels == 3);
  std::vector<unsigned char> pixels(3 * static_cast<std::size_t>(image.size) * image.size);
  REQUIRE(input->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, pixels.data()));
  std::size_t magenta = 0, black_holes = 0, shaded = 0;
  for (int r = 0; r < image.size; ++r) {
    for (int c = 0; c < image.size; ++c) {
      const std::size_t i = image.index(r, c);
      const unsigned char* p = &pixels[3 * i];
      if (!image.on_sphere[i]) {
        REQUIRE((p[0] == kPngBackground && p[1] == kPngBackground && p[2] == kPngBackground));
      } else if (image.hole[i]) {
        const bool is_magenta = hole_checker_is_magenta(r, c, options.checker_size);
        REQUIRE(p[0] == (is_magenta ? 255 : 0));
        REQUIRE(p[1] == 0);
        REQUIRE(p[2] == (is_magenta ? 255 : 0));
        (is_magenta ? magenta : black_holes)++;
      } else {
        for (int ch = 0; ch < 3; ++ch) {
          REQUIRE(p[ch] == tone_map_to_srgb8(image.rgb[3 * i + ch], options.exposure_ev));
        }
        shaded += p[0] > 0;
      }
    }
  }
  REQUIRE(magenta > 0);
  REQUIRE(black_holes > 0);
  REQUIRE(shaded > 0);
  REQUIRE_THROWS_AS(write_render(temp_path("render.tif").string(), image), InvalidArgument);
}

TEST_CASE("Environment maps read back from EXR and HDR") {
  LatLongImage map;
  map.width = 16;
  map.height = 8;
  map.rgb.resize(3 * 16 * 8);
  for (std::size_t i = 0; i < map.rgb.size(); ++i) map.rgb[i] = 0.1f + 0.37f * (i % 11);
  for (const std::string extension : {"exr", "hdr"}) {
    const auto path = temp_path("env." + extension);
    {
      auto output = OIIO::ImageOutput::create(path.string());
      REQUIRE(output);
      REQUIRE(output->open(path.string(), OIIO::ImageSpec(16, 8, 3, OIIO::TypeDesc::FLOAT)));
      REQUIRE(output->write_image(OIIO::TypeDesc::FLOAT, map.rgb.data()));
      REQUIRE(output->close());
    }
    const LatLongImage read = read_environment_map(path.string());
    REQUIRE(read.width == 16);
    REQUIRE(read.height == 8);
    REQUIRE(read.rgb.size() == map.rgb.size());
    // RGBE (HDR) shares one exponent per pixel: 8 bits of mantissa relative to the pixel's
    // largest channel. EXR float is exact.
    for (std::size_t i = 0; i < map.rgb.size(); ++i) {
      const std::size_t p = i - i % 3;
      const float largest = std::max({map.rgb[p], map.rgb[p + 1], map.rgb[p + 2]});
      const double margin = extension == "exr" ? 0.0 : largest / 128.0;
      REQUIRE(read.rgb[i] == Approx(map.rgb[i]).epsilon(0.0).margin(margin));
    }
  }
  REQUIRE_THROWS_AS(read_environment_map(temp_path("missing.exr").string()), std::runtime_error);
}
