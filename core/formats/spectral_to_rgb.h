// Spectral value columns (one per wavelength, e.g. 465nm, 525nm, 630nm) reduced to linear sRGB.
//
// Method (docs/formats.md, "Spectral columns"):
//   * the spectrum between the samples is piecewise linear; below the shortest and above the
//     longest sampled wavelength it holds the end value (a flat extension, so a spectrum that
//     is flat where it is sampled is flat everywhere);
//   * CIE 1931 2-degree colour-matching functions from the multi-lobe Gaussian fit of Wyman,
//     Sloan and Shirley (2013), integrated over 360-830 nm (trapezoid rule, 1 nm steps);
//   * XYZ -> linear sRGB with the IEC 61966-2-1 (D65) matrix;
//   * each RGB row scaled so its weights sum to 1: a flat spectrum of value v gives (v, v, v).
// The whole chain is linear in the sample values, so it reduces to a 3 x n weight matrix
// computed once per file: RGB_c = sum_k weight[c][k] * value_k. With three samples near the
// sRGB primaries (465, 525, 630 nm) the matrix is close to a permutation: each wavelength
// feeds mainly the primary nearest to it, with small (possibly negative) cross terms.
// Strongly saturated spectra can map outside the sRGB gamut (a negative channel); the values
// are kept as they are, like detector negatives.
#pragma once

#include <array>
#include <optional>
#include <string_view>
#include <vector>

namespace brdfmap {

/// Shortest and longest wavelength (nm) a spectral column may name: the support of the
/// colour-matching functions used here.
constexpr double kSpectralMinNm = 360.0;
constexpr double kSpectralMaxNm = 830.0;

/// The wavelength named by a column name such as "465nm" or "532.5NM" (digits, an optional
/// fraction, then "nm" in any case, nothing else); std::nullopt for any other name.
std::optional<double> wavelength_from_column_name(std::string_view name);

/// CIE 1931 2-degree colour-matching functions (x-bar, y-bar, z-bar) at `nm` from the analytic
/// multi-lobe fit of Wyman, Sloan and Shirley (2013).
std::array<double, 3> cie1931_xyz(double nm);

/// Weights mapping n spectral samples to linear sRGB: rgb[c] = sum_k weights[c][k] * value[k].
struct SpectralWeights {
  std::vector<double> wavelengths;               ///< as given (nm)
  std::array<std::vector<double>, 3> weights;    ///< per channel R, G, B: one weight per sample
};

/// The weights for samples at `wavelengths` (any order, n >= 1). Throws InvalidArgument when a
/// wavelength is outside [kSpectralMinNm, kSpectralMaxNm], not finite, or given twice.
SpectralWeights spectral_to_rgb_weights(const std::vector<double>& wavelengths);

}  // namespace brdfmap
