#include "table/table_interpolator.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "math/errors.h"

namespace brdfmap {
namespace {

/// Tolerance (radians) on the theta range: direction -> angle conversions (acos of a computed
/// z) land a few ulps beside the grid value they came from.
constexpr double kThetaTolerance = 1e-9;
/// Weights this close to 0 or 1 are snapped, so a query at a grid node ignores the neighbour
/// (which may be missing) instead of giving it a weight of 1e-16.
constexpr double kWeightSnap = 1e-9;

double snap_weight(double weight) {
  if (weight < kWeightSnap) return 0.0;
  if (weight > 1.0 - kWeightSnap) return 1.0;
  return weight;
}

}  // namespace

TableInterpolator::Axis TableInterpolator::make_axis(const std::vector<double>& values,
                                                     bool periodic, const char* name) {
  if (values.empty()) {
    throw InvalidArgument(std::string("TableInterpolator: grid axis ") + name + " is empty");
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i]) || (i > 0 && !(values[i] > values[i - 1]))) {
      throw InvalidArgument(std::string("TableInterpolator: grid axis ") + name +
                            " must be finite and strictly increasing");
    }
  }
  if (periodic && (values.front() < 0.0 || values.back() >= kTwoPi)) {
    throw InvalidArgument(std::string("TableInterpolator: grid axis ") + name +
                          " must lie in [0, 2 pi)");
  }
  if (!periodic && (values.front() < 0.0 || values.back() > kHalfPi + kThetaTolerance)) {
    throw InvalidArgument(std::string("TableInterpolator: grid axis ") + name +
                          " must lie in [0, pi/2]");
  }
  Axis axis;
  axis.values = values;
  axis.periodic = periodic;
  axis.origin = values.front();
  if (values.size() >= 2) {
    axis.step = (values.back() - values.front()) / static_cast<double>(values.size() - 1);
    axis.uniform = true;
    for (std::size_t i = 0; i < values.size(); ++i) {
      const double expected = axis.origin + axis.step * static_cast<double>(i);
      if (std::abs(values[i] - expected) > 1e-9 * axis.step) axis.uniform = false;
    }
  }
  return axis;
}

TableInterpolator::TableInterpolator(const BrdfTable& table, const InterpolatorOptions& options)
    : options_(options) {
  if (!table.grid) {
    throw InvalidArgument("TableInterpolator needs a gridded table (table.grid set); this one "
                          "is scattered" + std::string(table.isotropic ? " and isotropic (MERL?)" : ""));
  }
  grid_ = *table.grid;
  if (grid_.size() != table.samples.size()) {
    throw InvalidArgument("TableInterpolator: the grid has " + std::to_string(grid_.size()) +
                          " nodes but the table " + std::to_string(table.samples.size()) + " samples");
  }
  theta_i_ = make_axis(grid_.theta_i, false, "theta_i");
  phi_i_ = make_axis(grid_.phi_i, true, "phi_i");
  theta_o_ = make_axis(grid_.theta_o, false, "theta_o");
  phi_o_ = make_axis(grid_.phi_o, true, "phi_o");
  values_.resize(3 * table.samples.size());
  missing_.resize(table.samples.size());
  for (std::size_t i = 0; i < table.samples.size(); ++i) {
    const BrdfSample& s = table.samples[i];
    // A sample without a finite value cannot contribute; treat it as missing.
    const bool usable = !s.missing && std::isfinite(s.value[0]) && std::isfinite(s.value[1]) &&
                        std::isfinite(s.value[2]);
    missing_[i] = usable ? 0 : 1;
    for (std::size_t c = 0; c < 3; ++c) values_[3 * i + c] = usable ? s.value[c] : 0.0;
  }
}

bool TableInterpolator::bracket_theta(const Axis& axis, double theta, Bracket& out) const {
  const double first = axis.values.front();
  const double last = axis.values.back();
  if (theta < first - kThetaTolerance || theta > last + kThetaTolerance) {
    if (!options_.clamp_theta_to_edge) return false;
  }
  // Clamp: within the tolerance (or with clamp_theta_to_edge) use the edge value.
  theta = std::min(std::max(theta, first), last);
  const std::size_t n = axis.values.size();
  if (n == 1) {
    out = {0, 0, 0.0};
    return true;
  }
  std::size_t lower = 0;
  if (axis.uniform) {
    const double position = (theta - axis.origin) / axis.step;
    lower = static_cast<std::size_t>(std::max(0.0, std::floor(position)));
  } else {
    lower = static_cast<std::size_t>(
        std::upper_bound(axis.values.begin(), axis.values.end(), theta) - axis.values.begin());
    lower = lower == 0 ? 0 : lower - 1;
  }
  // The last node belongs to the last interval.
  lower = std::min(lower, n - 2);
  const double span = axis.values[lower + 1] - axis.values[lower];
  out.lower = lower;
  out.upper = lower + 1;
  out.weight_upper = snap_weight(std::min(1.0, std::max(0.0, (theta - axis.values[lower]) / span)));
  return true;
}

void TableInterpolator::bracket_phi(const Axis& axis, double phi, Bracket& out) {
  const std::size_t n = axis.values.size();
  if (n == 1) {
    out = {0, 0, 0.0};
    return;
  }
  const double first = axis.values.front();
  const double last = axis.values.back();
  if (phi >= last || phi < first) {
    // The wrap-around interval from the last azimuth to the first one + 2 pi.
    const double gap = first + kTwoPi - last;
    const double offset = phi >= last ? phi - last : phi + kTwoPi - last;
    out.lower = n - 1;
    out.upper = 0;
    out.weight_upper = snap_weight(std::min(1.0, std::max(0.0, offset / gap)));
    return;
  }
  std::size_t lower = 0;
  if (axis.uniform) {
    lower = static_cast<std::size_t>(std::max(0.0, std::floor((phi - axis.origin) / axis.step)));
  } else {
    lower = static_cast<std::size_t>(
        std::upper_bound(axis.values.begin(), axis.values.end(), phi) - axis.values.begin());
    lower = lower == 0 ? 0 : lower - 1;
  }
  lower = std::min(lower, n - 2);
  const double span = axis.values[lower + 1] - axis.values[lower];
  out.lower = lower;
  out.upper = lower + 1;
  out.weight_upper = snap_weight(std::min(1.0, std::max(0.0, (phi - axis.values[lower]) / span)));
}

std::optional<Rgb> TableInterpolator::evaluate_angles(double theta_i, double phi_i,
                                                      double theta_o, double phi_o) const {
  // NaN or infinite angles have no bracket (and would make the index arithmetic undefined).
  if (!std::isfinite(theta_i) || !std::isfinite(phi_i) || !std::isfinite(theta_o) ||
      !std::isfinite(phi_o)) {
    return std::nullopt;
  }
  Bracket b[4];
  if (!bracket_theta(theta_i_, theta_i, b[0])) return std::nullopt;
  bracket_phi(phi_i_, wrap_angle(phi_i), b[1]);
  if (!bracket_theta(theta_o_, theta_o, b[2])) return std::nullopt;
  bracket_phi(phi_o_, wrap_angle(phi_o), b[3]);

  Rgb sum{0.0, 0.0, 0.0};
  for (int corner = 0; corner < 16; ++corner) {
    double weight = 1.0;
    std::size_t index[4];
    for (int axis = 0; axis < 4; ++axis) {
      const bool upper = (corner >> axis) & 1;
      weight *= upper ? b[axis].weight_upper : 1.0 - b[axis].weight_upper;
      index[axis] = upper ? b[axis].upper : b[axis].lower;
    }
    if (weight == 0.0) continue;
    const std::size_t node = grid_.index(index[0], index[1], index[2], index[3]);
    if (missing_[node]) return std::nullopt;
    for (std::size_t c = 0; c < 3; ++c) sum[c] += weight * values_[3 * node + c];
  }
  return sum;
}

std::optional<Rgb> TableInterpolator::evaluate(const Vec3& k1, const Vec3& k2) const {
  // Below the horizon there is no reflection measurement.
  if (k1.z <= 0.0 || k2.z <= 0.0) return std::nullopt;
  const Spherical incident = spherical_from_direction(k1);
  const Spherical outgoing = spherical_from_direction(k2);
  return evaluate_angles(incident.theta, incident.phi, outgoing.theta, outgoing.phi);
}

}  // namespace brdfmap
