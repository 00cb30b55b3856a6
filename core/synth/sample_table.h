// Synthetic BRDF tables: sample a BrdfFunction on a grid or a list of directions, then degrade
// the result the way real measurements are degraded (holes, noise, detector negatives).
//
// Options and defaults (every field below is documented where it is declared):
//   SynthGrid    default SynthGrid::utia(): theta 0..75 deg step 15, phi 0..352.5 deg step 7.5,
//                the same for incidence and view: 6*48*6*48 = 82,944 direction pairs, in the
//                UTIA sample order (RegularGrid). Also SynthGrid::dense() (theta 0..85 step 5,
//                phi 0..345 step 15), SynthGrid::regular(theta_step, theta_max, phi_step),
//                SynthGrid::scattered(pairs) and SynthGrid::instrument(...), the goniometer
//                layout below.
//   instrument   SynthGrid::instrument(incidence_deg, phi_i_deg, theta_o_step_deg,
//                phi_o_step_deg, theta_o_max_deg = 90): what a goniometer measures, a few
//                incidences and fine outgoing steps. For every incidence theta_i (each of
//                incidence_deg) at every phi_i (each of phi_i_deg), in that order: theta_o = 0
//                once (at phi_o = 0: it is one direction whatever phi_o), then theta_o = step,
//                2 step, ... <= theta_o_max_deg, each with phi_o = 0, phi_step, ... < 360,
//                phi_o fastest. A scattered table (table.grid empty). Example, a Light Tec
//                Mini-Diff V2: instrument({0, 20, 40, 60}, {180}, 1, 10) gives
//                4 * (1 + 90 * 36) = 12,964 pairs. Limits (InvalidArgument naming the argument
//                otherwise): both lists non-empty, no duplicates, incidence_deg in [0, 90],
//                phi_i_deg in [-360, 360] (wrapped into [0, 360)), theta_o_step_deg in (0, 90],
//                phi_o_step_deg in (0, 360], theta_o_max_deg in [0, 90].
//   MissingMask  default: nothing missing. theta_cutoff_deg (a sample with theta_i or theta_o
//                strictly above it is missing), azimuth_gaps (phi ranges, per direction),
//                dropout_fraction (each sample independently missing with that probability).
//   NoiseOptions default: no noise. relative_sigma: multiplicative Gaussian noise
//                v * max(0, 1 + relative_sigma * z); additive_sigma: v + additive_sigma * z,
//                which pushes small values below zero like a real detector's dark noise.
//   seed         std::mt19937_64 seed. The random stream is consumed in a fixed pattern (per
//                sample: 1 uniform for drop-out, 3 normals for the multiplicative noise, 3 for
//                the additive noise, in sample order, whether or not an option is enabled), so
//                the output is a pure function of (function, grid, mask, noise, seed) and
//                changing one option does not reshuffle the others' random draws.
// Missing samples keep their directions, have missing == true and NaN values (BrdfTable).
// Where the function itself returns std::nullopt the sample is missing too.
#pragma once

#include <cstdint>
#include <vector>

#include "table/brdf_function.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// One (incident, outgoing) direction pair in spherical angles, radians.
struct DirectionPair {
  double theta_i = 0.0;
  double phi_i = 0.0;
  double theta_o = 0.0;
  double phi_o = 0.0;
};

/// Where sample_table evaluates the function: a regular 4-D grid or a scattered list.
struct SynthGrid {
  /// When set, the samples are exactly this grid in RegularGrid order and the table's `grid`
  /// is set; `pairs` is ignored.
  std::optional<RegularGrid> regular_grid;
  /// Used when regular_grid is empty: the directions, in this order (table stays scattered).
  std::vector<DirectionPair> pairs;

  /// The UTIA layout: theta 0, 15, ..., 75 deg and phi 0, 7.5, ..., 352.5 deg (i and o).
  static SynthGrid utia();
  /// A dense evaluation grid: theta 0..85 deg step 5, phi 0..345 deg step 15 (186,624 pairs).
  static SynthGrid dense();
  /// theta = 0, step, 2 step, ... <= theta_max_deg (<= 90), phi = 0, step, ... < 360 (degrees),
  /// the same axes for incidence and view. Throws InvalidArgument for non-positive steps, a
  /// theta_max outside [0, 90] or phi_step > 360.
  static SynthGrid regular(double theta_step_deg, double theta_max_deg, double phi_step_deg);
  /// A scattered list. Throws InvalidArgument for an angle outside theta in [0, pi/2] or
  /// a non-finite phi (phi is wrapped into [0, 2 pi)).
  static SynthGrid scattered(std::vector<DirectionPair> pairs);
  /// The goniometer layout (see the option block at the top of this file): every incidence
  /// (theta_i of incidence_deg x phi_i of phi_i_deg, degrees) with theta_o = 0 once and then
  /// theta_o = k theta_o_step_deg <= theta_o_max_deg at phi_o = 0, phi_o_step_deg, ... < 360.
  /// A scattered list (regular_grid empty). Throws InvalidArgument, naming the argument, for
  /// an empty list, a duplicate, an angle out of range or a step that is not positive.
  static SynthGrid instrument(const std::vector<double>& incidence_deg,
                              const std::vector<double>& phi_i_deg, double theta_o_step_deg,
                              double phi_o_step_deg, double theta_o_max_deg = 90.0);
};

/// Which direction(s) an azimuth gap removes.
enum class GapTarget { incident, outgoing, both };

/// A range of azimuths with no data: phi in [begin_deg, end_deg) (degrees, wrapped into
/// [0, 360); begin > end wraps through 0, e.g. {350, 10}).
struct AzimuthGap {
  double begin_deg = 0.0;
  double end_deg = 0.0;
  GapTarget target = GapTarget::both;  ///< both: missing when phi_i OR phi_o falls in the gap
};

/// Which samples sample_table marks missing. Default: none.
struct MissingMask {
  /// Samples with theta_i > cutoff or theta_o > cutoff (degrees) are missing. Negative = off.
  double theta_cutoff_deg = -1.0;
  std::vector<AzimuthGap> azimuth_gaps;
  /// Probability in [0, 1] that any remaining sample is dropped at random.
  double dropout_fraction = 0.0;
};

/// Noise applied to every observed value, per channel. Default: none.
struct NoiseOptions {
  /// v <- v * max(0, 1 + relative_sigma * z), z ~ N(0, 1). >= 0.
  double relative_sigma = 0.0;
  /// v <- v + additive_sigma * z, z ~ N(0, 1), after the multiplicative noise. >= 0.
  double additive_sigma = 0.0;
};

/// Samples `function` at every direction pair of `grid`, applies `mask` and `noise` with a
/// deterministic random stream seeded by `seed`, and returns an RGB table (channel_count 3).
/// metadata: source_format=synthetic, seed, and the mask/noise settings.
/// Throws InvalidArgument for options outside their documented domains.
BrdfTable sample_table(const BrdfFunction& function, const SynthGrid& grid = SynthGrid::utia(),
                       const MissingMask& mask = {}, const NoiseOptions& noise = {},
                       std::uint64_t seed = 1);

/// The axis values 0, step, 2 step, ... up to `max_deg` inclusive (degrees in, radians out),
/// tolerant of rounding at the end point. Used for the synthetic grids.
std::vector<double> make_axis_radians(double step_deg, double max_deg, bool exclude_max);

}  // namespace brdfmap
