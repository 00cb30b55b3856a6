#include "image/display_pixels.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "math/errors.h"

namespace brdfmap {

void PngOptions::validate() const {
  if (!std::isfinite(exposure_ev) || std::fabs(exposure_ev) > 64.0) {
    throw InvalidArgument("png option exposure_ev: expected a finite value in [-64, 64]");
  }
  if (checker_size < 1) {
    throw InvalidArgument("png option checker_size: expected >= 1, got " +
                          std::to_string(checker_size));
  }
}

namespace {

/// tone_map_to_srgb8 with the exposure already turned into a scale (render_to_srgb8 calls it
/// three times per pixel with one exposure).
unsigned char scaled_to_srgb8(double linear, double scale) {
  double v = linear * scale;
  // Display range: negative light does not exist and values above white saturate.
  v = std::clamp(std::isfinite(v) ? v : 0.0, 0.0, 1.0);
  const double encoded = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  return static_cast<unsigned char>(std::lround(std::clamp(encoded, 0.0, 1.0) * 255.0));
}

/// Smallest scaled linear value of each display code 1..255 under scaled_to_srgb8, found by
/// bisection on doubles, so that looking a value up gives exactly the code of the formula.
std::array<double, 255> code_thresholds() {
  std::array<double, 255> lower{};
  for (int code = 1; code <= 255; ++code) {
    double low = 0.0, high = 1.0;  // scaled_to_srgb8(low) < code <= scaled_to_srgb8(high)
    while (std::nextafter(low, high) < high) {
      const double middle = low + 0.5 * (high - low);
      (scaled_to_srgb8(middle, 1.0) >= code ? high : low) = middle;
    }
    lower[code - 1] = high;
  }
  return lower;
}

}  // namespace

unsigned char tone_map_to_srgb8(double linear, double exposure_ev) {
  return scaled_to_srgb8(linear, std::exp2(exposure_ev));
}

namespace image_detail {

unsigned char srgb8_of_scaled(double scaled_linear) {
  // Built once per process (about 15,000 evaluations of the curve, well under a millisecond).
  static const std::array<double, 255> lower = code_thresholds();
  // Non-finite values display as black, as in scaled_to_srgb8.
  if (!std::isfinite(scaled_linear)) return 0;
  return static_cast<unsigned char>(std::upper_bound(lower.begin(), lower.end(), scaled_linear) -
                                    lower.begin());
}

std::vector<unsigned char> render_to_srgb8(const RenderImage& image, const PngOptions& options) {
  options.validate();
  std::vector<unsigned char> pixels(3 * static_cast<std::size_t>(image.size) * image.size);
  const double scale = std::exp2(options.exposure_ev);
  for (int row = 0; row < image.size; ++row) {
    for (int column = 0; column < image.size; ++column) {
      const std::size_t i = image.index(row, column);
      unsigned char* out = &pixels[3 * i];
      if (!image.on_sphere[i]) {
        std::fill(out, out + 3, kPngBackground);
      } else if (image.hole[i]) {
        const unsigned char magenta =
            hole_checker_is_magenta(row, column, options.checker_size) ? 255 : 0;
        out[0] = magenta;
        out[1] = 0;
        out[2] = magenta;
      } else {
        for (int c = 0; c < 3; ++c) out[c] = srgb8_of_scaled(image.rgb[3 * i + c] * scale);
      }
    }
  }
  return pixels;
}

}  // namespace image_detail
}  // namespace brdfmap
