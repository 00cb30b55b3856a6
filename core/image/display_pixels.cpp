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

/// Where the display code changes, and a coarse index into it.
struct CodeLookup {
  /// lower[code - 1]: the smallest scaled linear value of display code 1..255 under
  /// scaled_to_srgb8, found by bisection on doubles, so a lookup gives exactly the formula's code.
  std::array<double, 255> lower{};
  /// bucket[k]: the code of k / kBuckets. The curve rises by at most 0.05 codes per bucket
  /// (its steepest part, 12.92 * 255 codes per unit near 0, per 1/65536), so a lookup starts at
  /// its bucket's code and almost never moves. Why so fine: with 4,096 buckets (up to 0.8 codes
  /// each near black) the steps were frequent and unpredictable there, and the conversion of a
  /// 512 x 512 preview took 2.0 ms against 1.6 ms with these (64 KiB of table).
  static constexpr int kBuckets = 65536;
  std::array<unsigned char, kBuckets + 1> bucket{};
};

CodeLookup make_code_lookup() {
  CodeLookup lookup;
  for (int code = 1; code <= 255; ++code) {
    double low = 0.0, high = 1.0;  // scaled_to_srgb8(low) < code <= scaled_to_srgb8(high)
    while (std::nextafter(low, high) < high) {
      const double middle = low + 0.5 * (high - low);
      (scaled_to_srgb8(middle, 1.0) >= code ? high : low) = middle;
    }
    lookup.lower[code - 1] = high;
  }
  for (int k = 0; k <= CodeLookup::kBuckets; ++k) {
    const double v = static_cast<double>(k) / CodeLookup::kBuckets;
    lookup.bucket[k] = static_cast<unsigned char>(
        std::upper_bound(lookup.lower.begin(), lookup.lower.end(), v) - lookup.lower.begin());
  }
  return lookup;
}

}  // namespace

unsigned char tone_map_to_srgb8(double linear, double exposure_ev) {
  return scaled_to_srgb8(linear, std::exp2(exposure_ev));
}

namespace image_detail {

namespace {

/// Built once per process (about 15,000 evaluations of the curve, well under a millisecond).
const CodeLookup& code_lookup() {
  static const CodeLookup lookup = make_code_lookup();
  return lookup;
}

inline unsigned char code_of(const CodeLookup& lookup, double scaled_linear) {
  // Non-finite values display as black, as in scaled_to_srgb8; the display range is [0, 1].
  if (!std::isfinite(scaled_linear) || scaled_linear <= 0.0) return 0;
  if (scaled_linear >= 1.0) return 255;
  int code = lookup.bucket[static_cast<int>(scaled_linear * CodeLookup::kBuckets)];
  // The bucket's code is that of its lower edge; the product above may also round up into the
  // next bucket, so the search can go either way.
  while (code < 255 && lookup.lower[code] <= scaled_linear) ++code;
  while (code > 0 && lookup.lower[code - 1] > scaled_linear) --code;
  return static_cast<unsigned char>(code);
}

}  // namespace

unsigned char srgb8_of_scaled(double scaled_linear) {
  return code_of(code_lookup(), scaled_linear);
}

void render_row_to_srgb8(const RenderImage& image, const PngOptions& options, int row,
                         unsigned char* out) {
  const double scale = std::exp2(options.exposure_ev);
  const CodeLookup& lookup = code_lookup();
  for (int column = 0; column < image.size; ++column, out += 3) {
    const std::size_t i = image.index(row, column);
    if (!image.on_sphere[i]) {
      std::fill(out, out + 3, kPngBackground);
    } else if (image.hole[i]) {
      const unsigned char magenta =
          hole_checker_is_magenta(row, column, options.checker_size) ? 255 : 0;
      out[0] = magenta;
      out[1] = 0;
      out[2] = magenta;
    } else {
      for (int c = 0; c < 3; ++c) out[c] = code_of(lookup, image.rgb[3 * i + c] * scale);
    }
  }
}

std::vector<unsigned char> render_to_srgb8(const RenderImage& image, const PngOptions& options) {
  options.validate();
  const std::size_t row_bytes = 3 * static_cast<std::size_t>(image.size);
  std::vector<unsigned char> pixels(row_bytes * image.size);
  for (int row = 0; row < image.size; ++row) {
    render_row_to_srgb8(image, options, row, pixels.data() + row * row_bytes);
  }
  return pixels;
}

}  // namespace image_detail
}  // namespace brdfmap
