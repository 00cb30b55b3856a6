#include "export/rgl_writer.h"

#include <Eigen/Dense>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <algorithm>
#include <array>
#include <cmath>
#include <thread>
#include <vector>

#include "formats/rgl_format.h"
#include "formats/rgl_warp.h"
#include "formats/spectral_to_rgb.h"
#include "formats/tensor_file.h"
#include "math/errors.h"

namespace brdfmap {
namespace {

/// The bands of spectral files: 380-780 nm.
constexpr double kSpectralFirstNm = 380.0;
constexpr double kSpectralLastNm = 780.0;

/// The last theta_i node (the loaders hold its slice above it): below 90 deg, where the BRDF
/// still has a value and the horizon leaves part of the value grid valid.
///
/// Where the nodes lie below it (RglWriteOptions::theta_i_exponent, q): theta_k = 89 deg
/// sin(90 deg (k / (n - 1))^q). A value-grid row's horizon moves with the incidence fastest at
/// grazing incidence (at theta_i, |d 2 theta_h / d phi_i| reaches tan theta_i where the half
/// vector is at right angles to the plane of incidence), and the loaders' linear interpolation
/// between slices misses it most there; in isotropic files the rows follow the horizon's
/// swing instead (vndf_grid). Measured for anisotropic files (log RMS over 6 seeds of 10,000
/// pairs each, ramp of height 2 and half width 12; satin, brushed, fabric; lobes 0.2 x 0.067,
/// GGX profile 0.35 x 0.05, 0.3 x 0.02): q 1: 0.0183, 0.0181, 0.0160; 0.0136, 0.0160, 0.0242;
/// q 0.8: 0.0173, 0.0169, 0.0145; 0.0128, 0.0150, 0.0231; q 0.7: 0.0185, 0.0174, 0.0177; q 0.6:
/// 0.0252, 0.0238, 0.0290 (the first slices then lie too far apart, 17 deg at q 0.6). Isotropic
/// files keep q = 1 (they meet their bounds, tests/export/test_rgl_round_trip.cpp).
const double kLastThetaI = degrees_to_radians(89.0);

/// w of the warp density, the share of the grid spread over the whole hemisphere: chosen by
/// the round-trip error (tests/export/test_rgl_round_trip.cpp) of GGX lobes alpha 0.01-0.4;
/// anisotropic files, interpolated over phi_i too and warped by an elliptical lobe that
/// follows theirs, do better with more nodes on the lobe (log RMS of the satin and brushed
/// suite fits, 24 x 61 slices of 64 x 64, no horizon ramp, 5,000 pairs: with the warp's
/// widths + 0.08, w 0.5 0.0256 and 0.0295, 0.3 0.0199 and 0.0181, 0.2 0.0200 and 0.0173;
/// with them widened by 0.11 in quadrature, w 0.25 0.0168 and 0.0175).
constexpr double kBroadWeightIsotropic = 0.7;
constexpr double kBroadWeightAnisotropic = 0.25;

/// What isotropic files add to rgl_warp_alpha for the warp lobe's width. Why: a fitted
/// lobe's tail is often heavier than GGX's (a student-t profile), and a warp as narrow as the
/// lobe's core left the tail, 2-10 deg from the peak, with few value-grid nodes while the
/// value (f_r over D_w) rose steeply across it; a width added (rather than a factor) widens
/// narrow lobes most, where that matters, and broad ones hardly, whose sampling density
/// (test "samples k_o in proportion") suffers from a warp broader than the lobe. Measured
/// (the round-trip test; alpha 0.012, 0.05, 0.15, 0.4 lobes, the RGL development file
/// cg_sunflower's fit; spread of the sampling density's ratio at theta_i 84 deg):
///   + 0:    log RMS 0.0115, 0.0066, 0.0061, 0.0069; 0.0203; 6.4 %
///   + 0.02: log RMS 0.0074, 0.0063, 0.0062, 0.0070; 0.0093; 8.4 %
///   + 0.03: log RMS 0.0068, 0.0063, 0.0062, 0.0070; 0.0087; 9.3 %
///   x 2:    log RMS 0.0076, 0.0064, 0.0077, 0.0092; 0.0114; 19 %
/// Anisotropic files widen their elliptical lobe in quadrature instead
/// (kWarpWidthAnisotropic).
constexpr double kWarpWidthIsotropic = 0.02;

/// What anisotropic files add in quadrature to each axis of their elliptical warp lobe,
/// alpha -> sqrt(alpha^2 + 0.11^2). Why: as in isotropic files the fitted lobe's tail needs
/// nodes, most along the narrow axis (a brushed fit's 0.054 becomes 0.12, its long axis 0.35
/// 0.37); added linearly the broad satin lobe got too wide. Measured (log RMS of satin and
/// brushed, no horizon ramp): unwidened 0.0257 and 0.1215 (16 x 61 slices, w 0.5, 10,000
/// pairs; the round warp lobe gave 0.0288 and 0.0821 there); 24 x 61 slices, 5,000 pairs:
/// + 0.05 linearly 0.0180 and 0.0281, + 0.12 linearly 0.0226 and 0.0159 (w 0.3), 0.08 in
/// quadrature 0.0156 and 0.0274, 0.11 in quadrature 0.0168 and 0.0175 (w 0.25).
constexpr double kWarpWidthAnisotropic = 0.11;

/// Half width, in vndf nodes, and height, in units of the row's mean density above its
/// horizon, of the ramp anisotropic files add to each row's density at its horizon
/// (SliceWriter::add_horizon_ramp).
constexpr double kHorizonRampNodes = 12.0;
constexpr double kHorizonRampHeight = 2.0;

/// GGX's isotropic D(theta_m) and Smith Lambda(theta) (Walter et al. 2007, eqs. 33 and 72).
double ggx_d(double theta_m, double alpha) {
  const double c = std::cos(theta_m), t2 = std::tan(theta_m) * std::tan(theta_m);
  if (c <= 0.0) return 0.0;
  const double a2 = alpha * alpha, denominator = a2 + t2;
  return a2 / (kPi * c * c * c * c * denominator * denominator);
}

double ggx_lambda(double theta, double alpha) {
  const double t = std::tan(std::min(theta, kHalfPi - 1e-9));
  return 0.5 * (-1.0 + std::sqrt(1.0 + alpha * alpha * t * t));
}

/// GGX's D of an elliptical lobe (Walter et al. 2007 eq. 33 with the widths alpha_x, alpha_y
/// along axes turned by psi from x): 1 / (pi alpha_x alpha_y cos^4 theta_m (1 + tan^2 theta_m
/// (cos^2(phi - psi) / alpha_x^2 + sin^2(phi - psi) / alpha_y^2))^2).
double ggx_d_elliptical(double theta_m, double phi_m, double alpha_x, double alpha_y, double psi) {
  const double c = std::cos(theta_m), t2 = std::tan(theta_m) * std::tan(theta_m);
  if (c <= 0.0) return 0.0;
  const double cos_p = std::cos(phi_m - psi), sin_p = std::sin(phi_m - psi);
  const double q =
      1.0 + t2 * (cos_p * cos_p / (alpha_x * alpha_x) + sin_p * sin_p / (alpha_y * alpha_y));
  return 1.0 / (kPi * alpha_x * alpha_y * c * c * c * c * q * q);
}

/// The warp density D_w and its projected area sigma (header comment). Isotropic files use
/// the round lobe (alpha); anisotropic ones an elliptical lobe (alpha_x, alpha_y, psi), whose
/// Smith Lambda is the round one's with the width alpha(phi) = sqrt(alpha_x^2 cos^2(phi -
/// psi) + alpha_y^2 sin^2(phi - psi)) of the direction's azimuth (Heitz 2014, eq. 86).
struct WarpDensity {
  double alpha = 0.1;
  double broad = 0.3;
  bool elliptical = false;
  double alpha_x = 0.1, alpha_y = 0.1, psi = 0.0;
  double d(double theta_m, double phi_m) const {
    const double lobe = elliptical ? ggx_d_elliptical(theta_m, phi_m, alpha_x, alpha_y, psi)
                                   : ggx_d(theta_m, alpha);
    return (1.0 - broad) * lobe + broad / kPi;
  }
  double sigma(double theta, double phi) const {
    const double c = std::cos(theta);
    double width = alpha;
    if (elliptical) {
      const double cos_p = std::cos(phi - psi), sin_p = std::sin(phi - psi);
      width = std::sqrt(alpha_x * alpha_x * cos_p * cos_p + alpha_y * alpha_y * sin_p * sin_p);
    }
    return (1.0 - broad) * c * (1.0 + ggx_lambda(theta, width)) + broad * 0.5 * (1.0 + c);
  }
};

double luminance_of(const Rgb& value) { return (value[0] + value[1] + value[2]) / 3.0; }

Rgb evaluate_or_zero(const BrdfFunction& brdf, const Vec3& k_i, const Vec3& k_o) {
  const std::optional<Rgb> value = brdf.evaluate(k_i, k_o);
  return value ? *value : Rgb{0.0, 0.0, 0.0};
}

/// The BRDF's mean channel at normal incidence along a half-vector profile (theta_h to 44 deg,
/// azimuth phi_h): its half width (tan theta_h) above the floor, its peak above the floor and
/// the floor.
struct LobeProfile {
  double half_width_tangent = 1.0;
  double peak = 0.0;
  double floor = 0.0;
};

LobeProfile lobe_profile(const BrdfFunction& brdf, double phi_h) {
  const Vec3 normal{0.0, 0.0, 1.0};
  std::vector<double> values, theta_h;
  for (int i = 0; i <= 200; ++i) {
    const double t = degrees_to_radians(44.0) * i / 200.0;
    const Vec3 m = direction_from_spherical(t, phi_h);
    values.push_back(luminance_of(evaluate_or_zero(brdf, normal, m * (2.0 * m.z) - normal)));
    theta_h.push_back(t);
  }
  LobeProfile out;
  out.floor = std::max(0.0, *std::min_element(values.begin(), values.end()));
  out.peak = std::max(0.0, values.front() - out.floor);
  // Why the threshold: a BRDF without a lobe (Lambert) has no width; the broad part of the
  // warp then does the work.
  if (out.peak <= 1e-9 * std::max(out.floor, 1e-12)) return out;
  out.half_width_tangent = std::tan(theta_h.back());
  for (std::size_t i = 1; i < values.size(); ++i) {
    if (values[i] - out.floor <= 0.5 * out.peak) {
      out.half_width_tangent = std::tan(theta_h[i]);
      break;
    }
  }
  return out;
}

std::string text_bytes(const std::string& text) { return text.empty() ? std::string(" ") : text; }

/// How fast the horizon's half vector moves with the relative azimuth delta = phi_m - phi_i
/// at incidence k_i: |d (2 theta_h) / d delta| (rad / rad) for tan 2 theta_h = -cot theta_i /
/// cos delta (vndf_grid). 0 at normal incidence; at grazing incidence it peaks at delta =
/// +-90 deg with tan theta_i, and its integral over delta is 4 theta_i.
double horizon_swing(const Vec3& k_i, double delta) {
  const double cos_i = k_i.z, sin_i = std::sqrt(std::max(0.0, 1.0 - cos_i * cos_i));
  const double cos_d = std::cos(delta);
  // cot theta_i |sin delta| / (cot^2 theta_i + cos^2 delta), times sin^2 theta_i above and
  // below so that normal incidence needs no cot.
  const double denominator = cos_i * cos_i + sin_i * sin_i * cos_d * cos_d;
  return denominator > 0.0 ? cos_i * sin_i * std::abs(std::sin(delta)) / denominator : 0.0;
}

/// One incidence slice: its vndf grid (ny_v x nx_v), value grid (channels x ny x nx) and
/// luminance (ny x nx).
struct Slice {
  std::vector<float> vndf;
  std::vector<float> values;
  std::vector<float> luminance;
};

struct SliceWriter {
  const BrdfFunction& brdf;
  bool isotropic;
  const RglWriteOptions& options;
  const WarpDensity& density;
  const ParametricWarp2D& ndf;
  const ParametricWarp2D& sigma;

  /// The density of u_m along one row of the vndf grid (azimuth phi_m), whose k_o reaches
  /// the horizon at node coordinate `horizon` (node k = floor(horizon) above it, k + 1
  /// below): D_w in the measure d omega = 2 pi^2 u sin theta du dv up to the horizon and past
  /// it, as far as puts the row's share `kept` of its mass above the horizon, then zero.
  /// Why a fixed share: the value grid's column x = kept then lies on the horizon in every
  /// row and every theta_i slice, so the loaders' interpolation across rows and slices puts
  /// the zero of the value (f_r cos theta_o ...) where cos theta_o is zero (a horizon that
  /// moves from column to column makes the value divided by a small cos theta_o wrong by
  /// tens of percent). Why D_w past the horizon: a row between two warp rows, or a theta_i
  /// between two slices, has its horizon between theirs, where its density is then D_w too.
  void vndf_row(double horizon, double kept, double phi_m, float* row) const {
    const std::size_t nw = options.warp_nodes;
    const std::size_t k = std::min(static_cast<std::size_t>(horizon), nw - 2);
    const double t = horizon - static_cast<double>(k);
    std::vector<double> d(nw);
    for (std::size_t ix = 0; ix < nw; ++ix) {
      const double u = static_cast<double>(ix) / (nw - 1);
      const double theta_m = rgl_theta_from_u(u);
      d[ix] = density.d(theta_m, phi_m) * 2.0 * kPi * kPi * std::max(u * std::sin(theta_m), 1e-6);
    }
    if (!isotropic) add_horizon_ramp(horizon, k, d);
    for (std::size_t ix = 0; ix <= k; ++ix) row[ix] = static_cast<float>(d[ix]);
    // Masses in units of the node spacing (bilinear: trapezoids between nodes).
    double mass = 0.0;
    for (std::size_t ix = 0; ix < k; ++ix) mass += 0.5 * (d[ix] + d[ix + 1]);
    const double above = mass + t * d[k] + 0.5 * t * t * (d[k + 1] - d[k]);
    const double wanted_below = above * (1.0 - kept) / kept;
    // Below the horizon with nodes k+1 .. k+n at D_w and node k+n+1 at rho: B_n + rho, and
    // B_{n+1} = B_n + d[k+n+1], so the share is met by the first n with B_n + d >= wanted.
    double below = (1.0 - t) * d[k] + 0.5 * (1.0 - t * t) * (d[k + 1] - d[k]) + 0.5 * d[k + 1];
    if (below <= wanted_below) {
      std::size_t n = 1;
      row[k + 1] = static_cast<float>(d[k + 1]);
      while (k + n + 1 < nw && below + d[k + n + 1] < wanted_below) {
        below += d[k + n + 1];
        ++n;
        row[k + n] = static_cast<float>(d[k + n]);
      }
      if (k + n + 1 < nw) row[k + n + 1] = static_cast<float>(wanted_below - below);
      return;
    }
    // A row too short for the share (the horizon a few nodes from the pole, at grazing
    // incidence): node k + 1 lowered so that the density ends there; at 0 the share is the
    // nearest this grid can do.
    const double above_if_zero = mass + t * d[k] - 0.5 * t * t * d[k];
    const double rho = (above_if_zero - kept * (mass + 0.5 * d[k])) / (kept - 0.5 * t * t);
    row[k + 1] = static_cast<float>(std::clamp(rho, 0.0, d[k + 1]));
  }

  /// Anisotropic files: adds to a row's density (`d`, nodes 0 .. k above its horizon at node
  /// coordinate `horizon`) a ramp of height kHorizonRampHeight times the row's mean density
  /// above the horizon, falling to 0 at kHorizonRampNodes nodes either side of it. Why: the
  /// value is divided by cos theta_o, so near the horizon a small error of the interpolated
  /// value is a large one of f_r, and with D_w alone the last columns before the horizon lay
  /// in the warp's tail, degrees apart (satin and brushed fits: log RMS 0.0248 and 0.0285
  /// without the ramp, 0.0222 and 0.0258 with one of height 1 and half width 8, 16 x 61
  /// slices of 64 x 64). Height and width measured again on the export's 20 x 61 slices of
  /// 56 x 56, as the log RMS over 6 seeds of 10,000 pairs each (satin, brushed, fabric; the
  /// test lobes 0.2 x 0.067, GGX profile 0.35 x 0.05, 0.3 x 0.02): height 1, width 8: 0.0191,
  /// 0.0190, 0.0161; 0.0145, 0.0171, 0.0247; height 2, width 12: 0.0183, 0.0181, 0.0160;
  /// 0.0136, 0.0160, 0.0242; 3 and 16 or 4 and 8 no better (0.0192, 0.0191; 0.0190, 0.0181 for
  /// satin and brushed), 0.5 and 8 worse (0.0197, 0.0205). With the incidence nodes moved
  /// towards grazing (theta_i_exponent) and 8 columns past the horizon: 0.0167, 0.0163,
  /// 0.0131; 0.0131, 0.0151, 0.0226. Isotropic files place their rows by the horizon's swing
  /// instead (vndf_grid) and were not measured with it.
  void add_horizon_ramp(double horizon, std::size_t k, std::vector<double>& d) const {
    double mean = 0.0;
    for (std::size_t ix = 0; ix < k; ++ix) mean += 0.5 * (d[ix] + d[ix + 1]);
    mean /= std::max(1.0, horizon);
    for (std::size_t ix = 0; ix < d.size(); ++ix) {
      const double distance = std::abs(horizon - static_cast<double>(ix));
      d[ix] += kHorizonRampHeight * mean * std::max(0.0, 1.0 - distance / kHorizonRampNodes);
    }
  }

  /// Scales one vndf row so that its integral (the loaders' trapezoids) is `share`: the
  /// marginal of the vndf, which places the value grid's rows, then follows the shares
  /// instead of the rows' masses.
  void scale_to_row_share(float* row, double share) const {
    double mass = 0.0;
    for (std::size_t ix = 0; ix + 1 < options.warp_nodes; ++ix) mass += 0.5 * (row[ix] + row[ix + 1]);
    // Why the guard: a row without mass stays without it.
    if (!(mass > 0.0)) return;
    for (std::size_t ix = 0; ix < options.warp_nodes; ++ix) {
      row[ix] = static_cast<float>(row[ix] * share / mass);
    }
  }

  /// The slice's vndf grid, row by row (vndf_row). The horizon of a row in closed form:
  /// cos theta_o = sin theta_i cos(phi_m - phi_i) sin 2 theta_m + cos theta_i cos 2 theta_m,
  /// zero at 2 theta_m = atan2(sin theta_i cos(phi_m - phi_i), cos theta_i) + pi / 2.
  std::vector<float> vndf_grid(const Vec3& k_i, double phi_in) const {
    const std::size_t nw = options.warp_nodes, nv = options.warp_azimuths;
    const double kept = 1.0 - static_cast<double>(options.horizon_columns) /
                                  static_cast<double>(options.grid_nodes - 1);
    const double sin_i = std::sqrt(std::max(0.0, 1.0 - k_i.z * k_i.z));
    std::vector<float> grid(nw * nv, 0.0f);
    for (std::size_t iy = 0; iy < nv; ++iy) {
      // Isotropic files: the azimuth relative to phi_i; anisotropic ones: absolute.
      const double phi_m = rgl_phi_from_u(static_cast<double>(iy) / (nv - 1)) +
                           (isotropic ? phi_in : 0.0);
      const double twice_theta_h = std::atan2(sin_i * std::cos(phi_m - phi_in), k_i.z) + kHalfPi;
      const double horizon = rgl_u_from_theta(0.5 * twice_theta_h) * static_cast<double>(nw - 1);
      float* row = grid.data() + iy * nw;
      vndf_row(horizon, kept, phi_m, row);
    }
    // Isotropic files: each row's share of the value grid's rows (the vndf's marginal) is
    // its mass relative to the mean plus horizon_swing. Why: a value-grid column at a given
    // x stands for an elevation theta_m that scales with its row's horizon; at grazing
    // incidence the horizon swings from near the normal to near 90 deg within a few degrees
    // of delta = +-90 deg (at theta_i 85.7 deg from 18 to 65 deg between two rows of 96),
    // and the bilinear interpolation between such rows mixes the values of half vectors tens
    // of degrees apart (a narrow lobe's 1e3 with a tail's 0.3). Rows placed by their masses
    // alone put 1.5 rows on that swing; with the swing added (its integral over delta is 4
    // theta_i, the masses' 2 pi) about half of them at grazing incidence, none at normal
    // incidence. Measured (the round-trip test, alpha 0.012, 0.05, 0.15, 0.4): log RMS
    // 0.0242, 0.0149, 0.0068, 0.0057 by mass alone; 0.0123, 0.0085, 0.0086, 0.0098 by the
    // swing alone (uniform at normal incidence); 0.0115, 0.0066, 0.0061, 0.0069 by both.
    // Anisotropic files keep their rows by mass:
    // there the marginal is interpolated between phi_i slices whose swings lie at other
    // absolute azimuths, and the mixture does worse (0.144 against 0.045).
    if (isotropic) {
      std::vector<double> masses(nv, 0.0);
      double mean = 0.0;
      for (std::size_t iy = 0; iy < nv; ++iy) {
        const float* row = grid.data() + iy * nw;
        for (std::size_t ix = 0; ix + 1 < nw; ++ix) masses[iy] += 0.5 * (row[ix] + row[ix + 1]);
        mean += masses[iy] / static_cast<double>(nv);
      }
      for (std::size_t iy = 0; iy < nv; ++iy) {
        const double delta = rgl_phi_from_u(static_cast<double>(iy) / (nv - 1));
        const double share = (mean > 0.0 ? masses[iy] / mean : 1.0) + horizon_swing(k_i, delta);
        scale_to_row_share(grid.data() + iy * nw, share);
      }
    }
    return grid;
  }

  /// What the value grid should hold at a point s of it, f_r cos theta_o / J (0 past the
  /// horizon), with what the luminance field and the least-squares fit (fit_values) need:
  /// the half vector, cos theta_o and the metric's offset (1e-3 per sr of f_r, the round
  /// trip's) in value units.
  struct Target {
    Rgb value{};
    UnitPoint u_m{};
    double theta_m = 0.0, phi_m = 0.0, cos_i_m = 0.0, cos_o = 0.0, offset = 0.0;
  };

  Target target(const UnitPoint& s, const Vec3& k_i, double phi_in, double sigma_i,
                const ParametricWarp2D& vndf) const {
    Target out;
    out.u_m = vndf.sample(s, {}).first;
    out.theta_m = rgl_theta_from_u(out.u_m[0]);
    out.phi_m = rgl_phi_from_u(out.u_m[1]) + (isotropic ? phi_in : 0.0);
    const Vec3 m = direction_from_spherical(out.theta_m, out.phi_m);
    out.cos_i_m = k_i.dot(m);
    const Vec3 k_o = m * (2.0 * out.cos_i_m) - k_i;
    out.cos_o = k_o.z;
    const double jacobian = ndf.eval(out.u_m, {}) / (4.0 * sigma_i);
    // A node past the horizon (the last horizon_columns columns, vndf_row) holds 0. Why
    // not the linear continuation f_r cos theta_o < 0: where the horizon is steep across
    // the vndf's azimuths (grazing theta_i, m at right angles to k_i) the interpolation
    // mixes in such nodes for pairs above the horizon, and negative ones take the value to
    // 0 (the whole-hemisphere log RMS of a fitted plastic 0.050 against 0.011 with 0);
    // where the horizon is on its column, these nodes are never interpolated.
    const Rgb f = k_o.z > 0.0 ? evaluate_or_zero(brdf, k_i, k_o) : Rgb{0.0, 0.0, 0.0};
    for (int c = 0; c < 3; ++c) out.value[c] = f[c] * std::max(0.0, k_o.z) / jacobian;
    out.offset = 1e-3 * std::max(0.0, k_o.z) / jacobian;
    return out;
  }

  Slice write(double theta_in, double phi_in) const {
    const std::size_t nx = options.grid_nodes, ny = options.grid_nodes;
    const Vec3 k_i = direction_from_spherical(theta_in, phi_in);
    Slice slice;
    slice.vndf = vndf_grid(k_i, phi_in);
    slice.values.assign(3 * nx * ny, 0.0f);
    slice.luminance.assign(nx * ny, 0.0f);
    // As the loaders build it from the file's float32 field.
    const ParametricWarp2D vndf(std::vector<double>(slice.vndf.begin(), slice.vndf.end()),
                                options.warp_nodes, options.warp_azimuths, {}, true, true);
    const double sigma_i = sigma.eval({rgl_u_from_theta(theta_in), rgl_u_from_phi(phi_in)}, {});
    const auto at = [&](const UnitPoint& s) { return target(s, k_i, phi_in, sigma_i, vndf); };
    std::vector<Target> nodes(nx * ny);
    for (std::size_t iy = 0; iy < ny; ++iy) {
      for (std::size_t ix = 0; ix < nx; ++ix) {
        const UnitPoint s{static_cast<double>(ix) / (nx - 1), static_cast<double>(iy) / (ny - 1)};
        const Target& node = nodes[iy * nx + ix] = at(s);
        for (int c = 0; c < 3; ++c) {
          slice.values[(c * ny + iy) * nx + ix] = static_cast<float>(node.value[c]);
        }
        // The sampling density of k_o the loaders derive, luminance(s) vndf(u_m) /
        // (2 pi^2 u sin theta_m 4 (k_i . m)), is then proportional to f_r cos theta_o.
        const double measure = density.d(node.theta_m, node.phi_m) * 2.0 * kPi * kPi *
                               std::max(node.u_m[0] * std::sin(node.theta_m), 1e-6);
        const double vndf_density = vndf.eval(node.u_m, {});
        slice.luminance[iy * nx + ix] = static_cast<float>(
            vndf_density > 0.0 ? std::max(0.0, luminance_of(node.value)) *
                                     std::max(0.0, node.cos_i_m) * measure / vndf_density
                               : 0.0);
      }
    }
    if (options.least_squares_values) fit_values(nodes, at, slice.values);
    return slice;
  }

  /// RglWriteOptions::least_squares_values: replaces the nodes' point values by those whose
  /// bilinear interpolation, as the loaders interpolate within the slice, best matches the
  /// value at the nodes and at the cells' centres, in the round trip's log scale: weighted
  /// least squares, each point weighted by 1 / (v + offset)^2 (v and the offset of the mean
  /// channel, one weight for the three). Why: a point-sampled grid interpolates a curved
  /// value with an error of one sign across a cell (above a convex one, below a concave
  /// one); the fit shares it out. Nodes past the horizon keep 0, and a cell with a corner
  /// past it gives no centre point: the zeros there are no continuation of the value, and
  /// with those centres (weighted heavily, the value small near the horizon) the nodes next
  /// to the horizon column moved off the linear fall to its zero (satin fit, 10,000 pairs:
  /// worst of six seeds 0.0181 but the grazing error up by a third). Measured (satin fit and
  /// the 0.3 x 0.02 test lobe, worst of six seeds of 20,000 pairs; point values 0.0211 and
  /// 0.0241): as here 0.0180 and 0.0192 (0.0181 and 0.0194 before negatives were clamped);
  /// with those centres and only nodes whose k_o is within 85 deg of the normal fitted,
  /// 0.0192 and 0.0191 (80 deg 0.0204 and 0.0204, 88 deg 0.0355 and 0.0335); the centres
  /// weighted by their solid angle too 0.0195 and 0.0195; the midpoints of the cells' edges
  /// added changed nothing in the fourth digit (nodes within 80 deg fitted). Negative
  /// results are clamped to 0: beside a lobe the grid hardly resolves the fit rings below
  /// zero (a renderer would evaluate a negative BRDF there; the test lobe on 24 x 24 grids:
  /// within-slice log RMS 0.068 unclamped, 0.054 clamped, 0.058 with point values). Solved by
  /// conjugate gradients from the point values (the normal equations are symmetric positive
  /// definite: each free node has its own point). The luminance field keeps the point
  /// values (it only steers sampling).
  template <class At>
  void fit_values(const std::vector<Target>& nodes, const At& at,
                  std::vector<float>& values) const {
    const std::size_t n = options.grid_nodes, unknowns = n * n;
    const auto is_free = [&](std::size_t i) { return nodes[i].cos_o > 0.0; };
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(unknowns * 18);
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns, 3);
    // One point's equation: its bilinear weights on up to 4 free nodes against its value.
    const auto add_point = [&](const Target& point, const std::array<std::size_t, 4>& index,
                               const std::array<double, 4>& weight, int count) {
      const double scale = luminance_of(point.value) + point.offset;
      if (!(scale > 0.0)) return;
      const double w = 1.0 / (scale * scale);
      for (int i = 0; i < count; ++i) {
        for (int c = 0; c < 3; ++c) rhs(index[i], c) += w * weight[i] * point.value[c];
        for (int j = 0; j < count; ++j)
          entries.emplace_back(index[i], index[j], w * weight[i] * weight[j]);
      }
    };
    for (std::size_t i = 0; i < unknowns; ++i) {
      if (is_free(i)) add_point(nodes[i], {i, 0, 0, 0}, {1.0, 0, 0, 0}, 1);
    }
    for (std::size_t iy = 0; iy + 1 < n; ++iy) {
      for (std::size_t ix = 0; ix + 1 < n; ++ix) {
        const std::size_t corner = iy * n + ix;
        if (!(is_free(corner) && is_free(corner + 1) && is_free(corner + n) &&
              is_free(corner + n + 1))) {
          continue;
        }
        const Target centre = at({(ix + 0.5) / (n - 1), (iy + 0.5) / (n - 1)});
        add_point(centre, {corner, corner + 1, corner + n, corner + n + 1},
                  {0.25, 0.25, 0.25, 0.25}, 4);
      }
    }
    for (std::size_t i = 0; i < unknowns; ++i) {
      if (!is_free(i)) entries.emplace_back(i, i, 1.0);
    }
    Eigen::SparseMatrix<double> normal(unknowns, unknowns);
    normal.setFromTriplets(entries.begin(), entries.end());
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> solver(
        normal);
    solver.setTolerance(1e-6);
    for (int c = 0; c < 3; ++c) {
      Eigen::VectorXd guess(unknowns);
      for (std::size_t i = 0; i < unknowns; ++i) guess(i) = is_free(i) ? nodes[i].value[c] : 0.0;
      const Eigen::VectorXd solved = solver.solveWithGuess(rhs.col(c), guess);
      for (std::size_t i = 0; i < unknowns; ++i) {
        if (is_free(i)) values[c * unknowns + i] = static_cast<float>(std::max(0.0, solved(i)));
      }
    }
  }
};

/// The bands of a spectral file and, per band, the weights of R, G and B in its value.
struct SpectralBasis {
  std::vector<double> nm;
  std::vector<std::array<double, 3>> weights;
};

/// Gaussian primaries (610, 545, 450 nm, sigma 40 nm) mixed so that the RGB reduction of
/// formats/spectral_to_rgb.h (CIE 1931, linear sRGB, a flat spectrum grey) gives back the RGB
/// exactly: basis = G (W G)^-1, W the reduction's 3 x n weights.
SpectralBasis rgb_to_spectrum(std::size_t bands) {
  SpectralBasis out;
  for (std::size_t k = 0; k < bands; ++k) {
    out.nm.push_back(kSpectralFirstNm + (kSpectralLastNm - kSpectralFirstNm) * k / (bands - 1));
  }
  const SpectralWeights reduction = spectral_to_rgb_weights(out.nm);
  const double centre[3] = {610.0, 545.0, 450.0};
  Eigen::MatrixXd primaries(bands, 3), weights(3, bands);
  for (std::size_t k = 0; k < bands; ++k) {
    for (int c = 0; c < 3; ++c) {
      const double d = (out.nm[k] - centre[c]) / 40.0;
      primaries(k, c) = std::exp(-0.5 * d * d);
      weights(c, k) = reduction.weights[c][k];
    }
  }
  const Eigen::MatrixXd basis = primaries * (weights * primaries).inverse();
  for (std::size_t k = 0; k < bands; ++k) out.weights.push_back({basis(k, 0), basis(k, 1), basis(k, 2)});
  return out;
}

void check_options(const RglWriteOptions& options) {
  if (options.theta_i_nodes < 2 || options.phi_i_nodes < 3 || options.grid_nodes < 2 ||
      options.horizon_columns + 1 >= options.grid_nodes || options.warp_nodes < 2 ||
      options.warp_azimuths < 2 || options.density_azimuths < 2 ||
      !(options.theta_i_exponent > 0.0 && options.theta_i_exponent <= 1.0) ||
      (options.spectral && options.spectral_bands < 3) || options.threads < 1) {
    throw InvalidArgument("RGL writer options: theta_i_nodes >= 2, theta_i_exponent in (0, 1], "
                          "phi_i_nodes >= 3, grids >= "
                          "2 x 2, horizon_columns < grid_nodes - 1, warp_nodes, warp_azimuths "
                          "and density_azimuths >= 2, "
                          "threads >= 1, spectral_bands >= 3");
  }
}

/// The elliptical warp density of an anisotropic BRDF: the half widths of its lobe at normal
/// incidence along four azimuths phi_h (0, 45, 90, 135 deg; lobe_profile) give the quadratic
/// form q(phi) = (sqrt 2 - 1) / tan^2 theta_half(phi) that GGX's D halves at (cos^4 aside),
/// q(phi) = a cos^2 phi + 2 b cos phi sin phi + c sin^2 phi with a = q(0), c = q(90 deg) and
/// b = (q(45 deg) - q(135 deg)) / 2; its eigenvalues are 1 / alpha^2 along its axes, each
/// alpha then widened (kWarpWidthAnisotropic). A lobe turned about the normal: the warp
/// follows it (test "an anisotropic RGL file's warp lobe follows the fit's lobe").
WarpDensity elliptical_warp_density(const BrdfFunction& brdf) {
  const double scale2 = std::sqrt(2.0) - 1.0;
  std::array<double, 4> q{};
  for (int k = 0; k < 4; ++k) {
    const double tangent = lobe_profile(brdf, 0.25 * kPi * k).half_width_tangent;
    q[k] = scale2 / (tangent * tangent);
  }
  const double a = q[0], c = q[2], b = 0.5 * (q[1] - q[3]);
  const double mean = 0.5 * (a + c), radius = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  // Why the clamps: a profile without a lobe, or four widths no ellipse has (the form not
  // positive), fall back to widths within the range rgl_warp_alpha allows.
  const auto width = [](double eigenvalue) {
    return eigenvalue > 0.0 ? std::clamp(1.0 / std::sqrt(eigenvalue), 0.01, 1.0) : 1.0;
  };
  WarpDensity out;
  out.broad = kBroadWeightAnisotropic;
  out.elliptical = true;
  const auto widened = [](double alpha) {
    return std::min(1.0, std::sqrt(alpha * alpha + kWarpWidthAnisotropic * kWarpWidthAnisotropic));
  };
  out.alpha_x = widened(width(mean + radius));
  out.alpha_y = widened(width(mean - radius));
  out.psi = 0.5 * std::atan2(2.0 * b, a - c);
  out.alpha = std::sqrt(out.alpha_x * out.alpha_y);
  return out;
}

}  // namespace

RglWriteOptions rgl_default_options(bool isotropic) {
  RglWriteOptions options;
  if (isotropic) {
    options.theta_i_nodes = 24;
    options.grid_nodes = 96;
    options.horizon_columns = 12;
  } else {
    // Measured: rgl_writer.cpp, kLastThetaI and add_horizon_ramp.
    options.theta_i_exponent = 0.8;
    options.horizon_columns = 8;
    options.least_squares_values = true;
  }
  return options;
}

double rgl_warp_alpha(const BrdfFunction& brdf) {
  // GGX falls to half its peak at tan^2 theta_h = alpha^2 (sqrt 2 - 1) (cos^4 aside).
  const double scale = std::sqrt(std::sqrt(2.0) - 1.0);
  const double tangent = 0.5 * (lobe_profile(brdf, 0.0).half_width_tangent +
                                lobe_profile(brdf, kHalfPi).half_width_tangent);
  return std::clamp(tangent / scale, 0.01, 1.0);
}

std::string rgl_bytes(const BrdfFunction& brdf, bool isotropic, const std::string& description) {
  return rgl_bytes(brdf, isotropic, description, rgl_default_options(isotropic));
}

std::string rgl_bytes(const BrdfFunction& brdf, bool isotropic, const std::string& description,
                      const RglWriteOptions& options) {
  check_options(options);
  const WarpDensity density =
      isotropic ? WarpDensity{std::min(1.0, kWarpWidthIsotropic + rgl_warp_alpha(brdf)),
                              kBroadWeightIsotropic}
                : elliptical_warp_density(brdf);
  const std::size_t nw = options.warp_nodes, nx = options.grid_nodes, ny = options.grid_nodes;
  // Isotropic files: D_w and sigma depend on theta alone (two identical rows); anisotropic
  // ones: rows over phi in [-pi, pi].
  const std::size_t na = isotropic ? 2 : options.density_azimuths;
  std::vector<float> ndf(na * nw), sigma(na * nw);
  for (std::size_t a = 0; a < na; ++a) {
    const double phi = rgl_phi_from_u(static_cast<double>(a) / (na - 1));
    for (std::size_t i = 0; i < nw; ++i) {
      const double theta = rgl_theta_from_u(static_cast<double>(i) / (nw - 1));
      ndf[a * nw + i] = static_cast<float>(density.d(theta, phi));
      sigma[a * nw + i] = static_cast<float>(density.sigma(theta, phi));
    }
  }
  // As the loaders build them from the file's float32 fields.
  const ParametricWarp2D ndf_warp(std::vector<double>(ndf.begin(), ndf.end()), nw, na, {}, false,
                                  false);
  const ParametricWarp2D sigma_warp(std::vector<double>(sigma.begin(), sigma.end()), nw, na, {},
                                    false, false);

  std::vector<double> theta_nodes(options.theta_i_nodes), phi_nodes{0.0};
  for (std::size_t t = 0; t < theta_nodes.size(); ++t) {
    const double fraction = static_cast<double>(t) / (theta_nodes.size() - 1);
    theta_nodes[t] = kLastThetaI * std::sin(kHalfPi * std::pow(fraction, options.theta_i_exponent));
  }
  if (!isotropic) {
    phi_nodes.resize(options.phi_i_nodes);
    for (std::size_t p = 0; p < phi_nodes.size(); ++p) {
      phi_nodes[p] = -kPi + kTwoPi * static_cast<double>(p) / (phi_nodes.size() - 1);
    }
  }
  const std::size_t n_theta = theta_nodes.size(), n_phi = phi_nodes.size();
  const std::size_t slices = n_theta * n_phi;
  std::vector<Slice> written(slices);
  const SliceWriter writer{brdf, isotropic, options, density, ndf_warp, sigma_warp};
  std::vector<std::thread> workers;
  const std::size_t thread_count = std::min<std::size_t>(options.threads, slices);
  for (std::size_t w = 0; w < thread_count; ++w) {
    workers.emplace_back([&, w] {
      for (std::size_t k = w; k < slices; k += thread_count) {
        written[k] = writer.write(theta_nodes[k % n_theta], phi_nodes[k / n_theta]);
      }
    });
  }
  for (std::thread& t : workers) t.join();

  const auto floats = [](const std::vector<double>& v) {
    return std::vector<float>(v.begin(), v.end());
  };
  // The per-slice fields' bytes are built slice by slice and each slice's part released once
  // written: an anisotropic spectral file is some 360 MB, and a concatenated copy of every
  // field before its bytes would double the peak.
  const auto slice_bytes = [&](std::vector<float> Slice::*member) {
    std::string out;
    out.reserve(4 * written.size() * (written.front().*member).size());
    for (Slice& slice : written) {
      out += float32_bytes(slice.*member);
      std::vector<float>().swap(slice.*member);
    }
    return out;
  };
  std::vector<TensorFieldBytes> fields;
  const std::string text = text_bytes(description);
  fields.push_back({"description", TensorType::uint8, {text.size()}, text});
  fields.push_back({"theta_i", TensorType::float32, {n_theta}, float32_bytes(floats(theta_nodes))});
  fields.push_back({"phi_i", TensorType::float32, {n_phi}, float32_bytes(floats(phi_nodes))});
  fields.push_back({"sigma", TensorType::float32, {na, nw}, float32_bytes(sigma)});
  fields.push_back({"ndf", TensorType::float32, {na, nw}, float32_bytes(ndf)});
  fields.push_back({"vndf", TensorType::float32, {n_phi, n_theta, options.warp_azimuths, nw},
                    slice_bytes(&Slice::vndf)});
  fields.push_back({"luminance", TensorType::float32, {n_phi, n_theta, ny, nx},
                    slice_bytes(&Slice::luminance)});
  if (options.spectral) {
    // Each band's value from the node's R, G and B (rgb_to_spectrum).
    const SpectralBasis basis = rgb_to_spectrum(options.spectral_bands);
    const std::size_t nodes = nx * ny, bands = basis.nm.size();
    std::vector<float> spectra(bands * nodes);
    std::string spectra_bytes;
    spectra_bytes.reserve(4 * slices * spectra.size());
    for (Slice& slice : written) {
      for (std::size_t b = 0; b < bands; ++b) {
        for (std::size_t i = 0; i < nodes; ++i) {
          double v = 0.0;
          for (int c = 0; c < 3; ++c) v += basis.weights[b][c] * slice.values[c * nodes + i];
          spectra[b * nodes + i] = static_cast<float>(v);
        }
      }
      spectra_bytes += float32_bytes(spectra);
      std::vector<float>().swap(slice.values);
    }
    fields.push_back({"wavelengths", TensorType::float32, {bands}, float32_bytes(floats(basis.nm))});
    fields.push_back({"spectra", TensorType::float32, {n_phi, n_theta, bands, ny, nx},
                      std::move(spectra_bytes)});
  } else {
    fields.push_back({"rgb", TensorType::float32, {n_phi, n_theta, 3, ny, nx},
                      slice_bytes(&Slice::values)});
  }
  fields.push_back({"jacobian", TensorType::uint8, {1}, std::string(1, '\1')});
  return tensor_file_bytes(fields);
}

}  // namespace brdfmap
