// Multilinear interpolation of a gridded BRDF table: rho_table(k1, k2) in the paper's eq. 22.
//
// The table's 4-D grid (theta_i, phi_i, theta_o, phi_o) is interpolated linearly along each
// axis (16 corners). The phi axes are periodic with period 2 pi: between the last azimuth and
// the first one + 2 pi the interpolation wraps (UTIA: between 352.5 and 360 = 0 deg). The theta
// axes are not periodic.
//
// "No data" rule (evaluate returns std::nullopt):
//   * theta_i or theta_o outside [first, last] grid value (beyond a 1e-9 rad tolerance that
//     absorbs the rounding of direction -> angle conversions) -- unless clamp_theta_to_edge;
//   * a direction on or below the horizon (z <= 0), or a non-finite angle;
//   * with CornerRule::strict (the default, eq. 22 as written): any corner that carries a
//     non-zero weight is a missing sample. Corners with weight exactly zero are ignored, so
//     evaluating at a grid node returns that node's value even when its neighbours are missing.
//     CornerRule::renormalize instead averages the present corners with their weights divided
//     by the weight they sum to (no data only when every weighted corner is missing);
//     CornerRule::nearest takes the present corner of largest weight, without blending. Both
//     keep a table with scattered dropouts from previewing as a checkerboard of holes.
//
// Pole nodes: at theta = 0 every azimuth is the same direction, so a missing node on a theta
// axis that starts at 0 takes the mean of the measured nodes at that pole (the same node for
// every phi_o when theta_o = 0, every phi_i when theta_i = 0). Goniometers measure theta_s = 0
// once (at phi_s = 0); without this the other phi_s nodes there would be holes around the
// normal.
//
// One phi_i (a goniometer's plane of incidence, isotropic by construction): the grid holds
// only f(theta_i, theta_o, phi_o - phi_i), so a query is rotated about the normal onto the
// measured plane, evaluating (theta_i, phi_i_table, theta_o, phi_o - phi_i + phi_i_table).
// With several phi_i the grid itself covers the azimuths and is interpolated as it is.
// With clamp_theta_to_edge, theta is clamped into [first, last] before interpolating: this is
// the baseline "holes above the last measured elevation filled from the nearest edge".
//
// Exactness: on data that is multilinear in (theta_i, phi_i, theta_o, phi_o) within the grid
// cells the result is exact (up to rounding). Cost: a few array look-ups (uniform axes are
// indexed directly, others by binary search), one acos and atan2 per direction and at most 16
// corners; no allocation; thread-safe (all state is immutable after construction).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "table/brdf_function.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// What a missing corner of the interpolation cell does (see the rule above).
enum class CornerRule {
  strict,       ///< no data when a weighted corner is missing (the default)
  renormalize,  ///< blend the present corners, weights renormalised to sum to 1
  nearest,      ///< the present corner of largest weight
};

/// How values between two measured incidences are found (see IncidenceRule below).
enum class IncidenceRule {
  linear,  ///< multilinear in theta_i like every axis (the default, eq. 22)
  mirror,  ///< each bracketing incidence's slice read at the same offset from its mirror direction
};

/// "strict", "renormalize", "nearest".
const char* to_string(CornerRule rule);
/// Parses the names of to_string; throws InvalidArgument listing them.
CornerRule parse_corner_rule(const std::string& text);
/// "linear", "mirror".
const char* to_string(IncidenceRule rule);
/// Parses the names of to_string; throws InvalidArgument listing them.
IncidenceRule parse_incidence_rule(const std::string& text);

/// Options of TableInterpolator.
struct InterpolatorOptions {
  /// Clamp theta_i / theta_o into the grid's measured range instead of returning no data.
  bool clamp_theta_to_edge = false;
  /// How missing corners are treated.
  CornerRule corners = CornerRule::strict;
  /// Between measured incidences. A goniometer measures a few theta_i (a Mini-Diff: 0, 20, 40,
  /// 60 deg); linear in theta_i, the peak of a query at 30 deg blends the 20 and 40 deg slices at
  /// the same theta_o, both off their peaks, and a rendered highlight splits in two. `mirror`
  /// reads each bracketing slice theta_k at the query's offset from the mirror direction: the
  /// configuration turned about the axis normal to the plane of incidence, k1 by
  /// theta_k - theta_i and k2 by the opposite angle, so the mirror direction of the turned k1 is
  /// where the query's mirror direction went. A slice whose turned k2 leaves the hemisphere has
  /// no data there (the corner rule then decides). At a measured incidence both rules agree.
  IncidenceRule incidence = IncidenceRule::linear;
};

/// The measured table as a BrdfFunction, by multilinear interpolation (eq. 22).
class TableInterpolator final : public BrdfFunction {
 public:
  /// Copies the values of `table`, which must be gridded (table.grid set, samples in
  /// RegularGrid order, every axis non-empty and strictly increasing, phi in [0, 2 pi)).
  /// Throws InvalidArgument otherwise (e.g. scattered or MERL tables).
  explicit TableInterpolator(const BrdfTable& table, const InterpolatorOptions& options = {});

  /// f_r at unit directions k1 (light) and k2 (viewer), or std::nullopt per the rule above.
  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override;

  /// The same from spherical angles (radians; phi wrapped into [0, 2 pi) first).
  std::optional<Rgb> evaluate_angles(double theta_i, double phi_i, double theta_o,
                                     double phi_o) const;

  /// The grid the table was measured on.
  const RegularGrid& grid() const { return grid_; }
  /// The options given at construction.
  const InterpolatorOptions& options() const { return options_; }
  /// True when the grid has a single phi_i and queries are rotated onto it.
  bool single_incidence_azimuth() const { return grid_.phi_i.size() == 1; }

 private:
  /// One axis prepared for fast look-up.
  struct Axis {
    std::vector<double> values;
    bool periodic = false;
    bool uniform = false;  ///< equally spaced (within 1e-9 relative): index computed directly
    double origin = 0.0;
    double step = 0.0;
  };
  /// The two neighbouring node indices along an axis and the weight of the upper one.
  struct Bracket {
    std::size_t lower = 0;
    std::size_t upper = 0;
    double weight_upper = 0.0;
  };

  static Axis make_axis(const std::vector<double>& values, bool periodic, const char* name);
  /// Brackets a theta value; false when it is outside the axis and clamping is off.
  bool bracket_theta(const Axis& axis, double theta, Bracket& out) const;
  /// Brackets a (wrapped) phi value on a periodic axis.
  static void bracket_phi(const Axis& axis, double phi, Bracket& out);
  /// Fills missing nodes at theta = 0 from the measured nodes at the same pole.
  void fill_pole_nodes();
  /// IncidenceRule::mirror between the slices of `bracket` (theta_i strictly inside it).
  std::optional<Rgb> evaluate_mirror(double theta_i, double phi_i, double theta_o, double phi_o,
                                     const Bracket& bracket) const;

  RegularGrid grid_;
  InterpolatorOptions options_;
  Axis theta_i_, phi_i_, theta_o_, phi_o_;
  std::vector<double> values_;  ///< 3 per grid node, node order of RegularGrid; NaN = missing
  std::size_t stride_theta_i_ = 0, stride_phi_i_ = 0, stride_theta_o_ = 0, stride_phi_o_ = 0;
};

}  // namespace brdfmap
