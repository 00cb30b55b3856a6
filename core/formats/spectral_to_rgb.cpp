#include "formats/spectral_to_rgb.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <numeric>
#include <string>

#include "math/errors.h"

namespace brdfmap {
namespace {

/// The piecewise Gaussian of the fit: width sigma_below left of the centre, sigma_above right.
double lobe(double nm, double centre, double sigma_below, double sigma_above) {
  const double t = (nm - centre) / (nm < centre ? sigma_below : sigma_above);
  return std::exp(-0.5 * t * t);
}

/// XYZ -> linear sRGB, D65 white (IEC 61966-2-1).
constexpr double kXyzToSrgb[3][3] = {
    {3.2406, -1.5372, -0.4986},
    {-0.9689, 1.8758, 0.0415},
    {0.0557, -0.2040, 1.0570},
};

/// Integration step (nm): the fit is smooth on this scale and the hat functions are linear.
constexpr double kStepNm = 1.0;

}  // namespace

std::optional<double> wavelength_from_column_name(std::string_view name) {
  if (name.size() < 3) return std::nullopt;
  const std::string_view unit = name.substr(name.size() - 2);
  if (std::tolower(static_cast<unsigned char>(unit[0])) != 'n' ||
      std::tolower(static_cast<unsigned char>(unit[1])) != 'm') {
    return std::nullopt;
  }
  const std::string_view number = name.substr(0, name.size() - 2);
  // Digits with an optional fraction only: no sign, exponent or spaces ("1e3nm" is not a name
  // an instrument writes, and accepting it would make the rule harder to state).
  bool seen_dot = false;
  for (std::size_t i = 0; i < number.size(); ++i) {
    const char c = number[i];
    if (c == '.' && !seen_dot && i > 0 && i + 1 < number.size()) {
      seen_dot = true;
    } else if (!std::isdigit(static_cast<unsigned char>(c))) {
      return std::nullopt;
    }
  }
  double value = 0.0;
  const auto result = std::from_chars(number.data(), number.data() + number.size(), value);
  if (result.ec != std::errc() || result.ptr != number.data() + number.size()) return std::nullopt;
  return value;
}

std::array<double, 3> cie1931_xyz(double nm) {
  // Wyman, Sloan and Shirley, "Simple Analytic Approximations to the CIE XYZ Color Matching
  // Functions", JCGT 2(2), 2013: the multi-lobe piecewise Gaussian fit of the 1931 2-degree
  // observer.
  const double x = 1.056 * lobe(nm, 599.8, 37.9, 31.0) + 0.362 * lobe(nm, 442.0, 16.0, 26.7) -
                   0.065 * lobe(nm, 501.1, 20.4, 26.2);
  const double y = 0.821 * lobe(nm, 568.8, 46.9, 40.5) + 0.286 * lobe(nm, 530.9, 16.3, 31.1);
  const double z = 1.217 * lobe(nm, 437.0, 11.8, 36.0) + 0.681 * lobe(nm, 459.0, 26.0, 13.8);
  return {x, y, z};
}

SpectralWeights spectral_to_rgb_weights(const std::vector<double>& wavelengths) {
  if (wavelengths.empty()) {
    throw InvalidArgument("spectral_to_rgb_weights: needs at least one wavelength");
  }
  for (double nm : wavelengths) {
    if (!std::isfinite(nm) || nm < kSpectralMinNm || nm > kSpectralMaxNm) {
      throw InvalidArgument("wavelength " + std::to_string(nm) + " nm is outside 360-830 nm");
    }
  }
  const std::size_t n = wavelengths.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return wavelengths[a] < wavelengths[b]; });
  for (std::size_t k = 1; k < n; ++k) {
    if (wavelengths[order[k]] == wavelengths[order[k - 1]]) {
      throw InvalidArgument("wavelength " + std::to_string(wavelengths[order[k]]) +
                            " nm is given twice");
    }
  }
  SpectralWeights out;
  out.wavelengths = wavelengths;
  for (auto& row : out.weights) row.assign(n, 0.0);
  // The interpolated spectrum is sum_k value_k * hat_k(nm), so each sample's weight is the
  // integral of its hat function against the colour-matching functions.
  const int steps = static_cast<int>(std::lround((kSpectralMaxNm - kSpectralMinNm) / kStepNm));
  for (int i = 0; i <= steps; ++i) {
    const double nm = kSpectralMinNm + kStepNm * i;
    const double trapezoid = (i == 0 || i == steps) ? 0.5 : 1.0;
    const std::array<double, 3> xyz = cie1931_xyz(nm);
    double rgb[3];
    for (int c = 0; c < 3; ++c) {
      rgb[c] = kXyzToSrgb[c][0] * xyz[0] + kXyzToSrgb[c][1] * xyz[1] + kXyzToSrgb[c][2] * xyz[2];
    }
    // The hat functions at nm: flat beyond the end samples, linear between neighbours.
    std::size_t lower = 0, upper = 0;
    double t = 0.0;
    if (nm <= wavelengths[order.front()]) {
      lower = upper = order.front();
    } else if (nm >= wavelengths[order.back()]) {
      lower = upper = order.back();
    } else {
      std::size_t k = 1;
      while (wavelengths[order[k]] < nm) ++k;
      lower = order[k - 1];
      upper = order[k];
      t = (nm - wavelengths[lower]) / (wavelengths[upper] - wavelengths[lower]);
    }
    for (int c = 0; c < 3; ++c) {
      out.weights[static_cast<std::size_t>(c)][lower] += trapezoid * (1.0 - t) * rgb[c];
      out.weights[static_cast<std::size_t>(c)][upper] += trapezoid * t * rgb[c];
    }
  }
  // Why per-row normalisation: it maps a flat spectrum to a neutral grey of the same value
  // (the white point of the result is the equal-energy spectrum), which is what a BRDF value
  // in 1/sr per wavelength means for a grey sample.
  for (auto& row : out.weights) {
    const double sum = std::accumulate(row.begin(), row.end(), 0.0);
    for (double& w : row) w /= sum;
  }
  return out;
}

}  // namespace brdfmap
