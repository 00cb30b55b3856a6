#include "image/display_pixels.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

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

/// The smallest double of display code `code` (1..255) under scaled_to_srgb8, by bisection on
/// doubles. The bracket starts a millionth of a percent around the inverse curve at the code's
/// rounding edge ((code - 0.5) / 255), about 26 halvings from adjacent doubles instead of 60
/// from [0, 1] (each one a pow), and widens to [0, 1] if the inverse's rounding put the step
/// outside it.
double lowest_of_code(int code) {
  const double encoded = (code - 0.5) / 255.0;
  const double guess =
      encoded <= 12.92 * 0.0031308 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
  double low = guess * (1.0 - 1e-8), high = std::min(1.0, guess * (1.0 + 1e-8));
  if (!(scaled_to_srgb8(low, 1.0) < code && scaled_to_srgb8(high, 1.0) >= code)) {
    low = 0.0;
    high = 1.0;
  }
  // Invariant: scaled_to_srgb8(low) < code <= scaled_to_srgb8(high).
  while (std::nextafter(low, high) < high) {
    const double middle = low + 0.5 * (high - low);
    (scaled_to_srgb8(middle, 1.0) >= code ? high : low) = middle;
  }
  return high;
}

CodeLookup make_code_lookup() {
  CodeLookup lookup;
  for (int code = 1; code <= 255; ++code) lookup.lower[code - 1] = lowest_of_code(code);
  // One sweep: the codes of k / kBuckets only rise with k.
  int code = 0;
  for (int k = 0; k <= CodeLookup::kBuckets; ++k) {
    const double v = static_cast<double>(k) / CodeLookup::kBuckets;
    while (code < 255 && lookup.lower[code] <= v) ++code;
    lookup.bucket[k] = static_cast<unsigned char>(code);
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

/// Display codes of float values that no exposure scales (exposure 0, the default): indexed by
/// the float's bits, so a lookup is two loads and a comparison. A bucket holds the 2^15 floats
/// with the same top 17 bits (the exponent and 9 bits of the mantissa: 0.2 % of the value wide),
/// while two steps of the code are at least 0.8 % of the value apart (near 1; 1.7 % near 0.2, a
/// tenth of the value near the linear toe), so a bucket holds at most one step: its code is that
/// of its smallest float, plus one from the step on. Buckets below the first step (code 0) are
/// not stored: the table covers about 3,300 buckets (16 KiB). A bucket with more than one step
/// (none, by the spacing above; kept for safety) is looked up through code_of.
struct FloatCodeLookup {
  static constexpr int kShift = 15;
  static constexpr std::uint32_t kOneBits = 0x3f800000u;  ///< the bits of 1.0f
  std::uint32_t first_bucket = 0;   ///< bucket of the smallest float with code 1
  std::vector<unsigned char> code;  ///< code of each bucket's smallest float
  std::vector<float> step;          ///< the bucket's smallest float of code + 1; +inf: none;
                                    ///< NaN: more than one step (look up through code_of)
};

float float_of_bits(std::uint32_t bits) {
  float value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

std::uint32_t bits_of_float(float value) {
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

FloatCodeLookup make_float_code_lookup(const CodeLookup& lookup) {
  FloatCodeLookup table;
  // The smallest float at or above the step to code 1 (a double).
  float first = static_cast<float>(lookup.lower[0]);
  if (static_cast<double>(first) < lookup.lower[0]) first = std::nextafter(first, 2.0f);
  table.first_bucket = bits_of_float(first) >> FloatCodeLookup::kShift;
  const std::uint32_t end_bucket = FloatCodeLookup::kOneBits >> FloatCodeLookup::kShift;
  for (std::uint32_t bucket = table.first_bucket; bucket < end_bucket; ++bucket) {
    const float low = float_of_bits(bucket << FloatCodeLookup::kShift);
    const float high =
        float_of_bits((bucket << FloatCodeLookup::kShift) | ((1u << FloatCodeLookup::kShift) - 1));
    const unsigned char low_code = code_of(lookup, low), high_code = code_of(lookup, high);
    float step = std::numeric_limits<float>::infinity();
    if (high_code == low_code + 1) {
      // lower[low_code] is where code low_code + 1 starts: the smallest float at or above it.
      step = static_cast<float>(lookup.lower[low_code]);
      if (static_cast<double>(step) < lookup.lower[low_code]) step = std::nextafter(step, 2.0f);
    } else if (high_code != low_code) {
      step = std::numeric_limits<float>::quiet_NaN();
    }
    table.code.push_back(low_code);
    table.step.push_back(step);
  }
  return table;
}

const FloatCodeLookup& float_code_lookup() {
  static const FloatCodeLookup table = make_float_code_lookup(code_lookup());
  return table;
}

/// The table's arrays as plain pointers: the conversion loop writes bytes, which may alias
/// anything, so the vectors' fields would be reloaded for every value.
struct FloatCodeView {
  const unsigned char* code;
  const float* step;
  std::uint32_t first_bucket;
  const CodeLookup* lookup;
};

FloatCodeView view_of(const FloatCodeLookup& table, const CodeLookup& lookup) {
  return {table.code.data(), table.step.data(), table.first_bucket, &lookup};
}

/// code_of(lookup, linear) for an unscaled float, through the bucket table.
inline unsigned char code_of_float(const FloatCodeView& table, float linear) {
  const std::uint32_t bits = bits_of_float(linear);
  // At or above 1.0f: white, except +inf and NaN (and every negative value, sign bit set),
  // which display as black as in scaled_to_srgb8.
  if (bits >= FloatCodeLookup::kOneBits) return bits < 0x7f800000u ? 255 : 0;
  const std::uint32_t bucket = bits >> FloatCodeLookup::kShift;
  if (bucket < table.first_bucket) return 0;
  const std::size_t k = bucket - table.first_bucket;
  const float step = table.step[k];
  if (std::isnan(step)) return code_of(*table.lookup, linear);
  return static_cast<unsigned char>(table.code[k] + (linear >= step ? 1 : 0));
}

}  // namespace

unsigned char srgb8_of_scaled(double scaled_linear) {
  return code_of(code_lookup(), scaled_linear);
}

unsigned char srgb8_of_unscaled_float(float linear) {
  return code_of_float(view_of(float_code_lookup(), code_lookup()), linear);
}

void render_row_to_srgb8(const RenderImage& image, const PngOptions& options, int row,
                         unsigned char* out) {
  const double scale = std::exp2(options.exposure_ev);
  const CodeLookup& lookup = code_lookup();
  // Without exposure (scale exactly 1) the float itself indexes the bucket table.
  const bool unscaled = scale == 1.0;
  const FloatCodeView table = view_of(float_code_lookup(), lookup);
  const int size = image.size;
  const std::size_t first = image.index(row, 0);
  const std::uint8_t* on_sphere = image.on_sphere.data() + first;
  const std::uint8_t* hole = image.hole.data() + first;
  const float* linear = image.rgb.data() + 3 * first;
  for (int column = 0; column < size; ++column, out += 3, linear += 3) {
    if (!on_sphere[column]) {
      std::fill(out, out + 3, kPngBackground);
    } else if (hole[column]) {
      const unsigned char magenta =
          hole_checker_is_magenta(row, column, options.checker_size) ? 255 : 0;
      out[0] = magenta;
      out[1] = 0;
      out[2] = magenta;
    } else if (unscaled) {
      const unsigned char r = code_of_float(table, linear[0]), g = code_of_float(table, linear[1]),
                          b = code_of_float(table, linear[2]);
      out[0] = r;
      out[1] = g;
      out[2] = b;
    } else {
      for (int c = 0; c < 3; ++c) out[c] = code_of(lookup, linear[c] * scale);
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
