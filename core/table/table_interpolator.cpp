#include "table/table_interpolator.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

/// Elevation of a direction (need not be exactly unit length).
double theta_of(const Vec3& k) {
  const double z = k.z / std::sqrt(k.x * k.x + k.y * k.y + k.z * k.z);
  // Clamp: rounding can push z a hair past 1 and acos would return NaN.
  return std::acos(std::min(1.0, z));
}

/// Azimuth of a direction in [0, 2 pi), without the fmod of wrap_angle.
double phi_of(const Vec3& k) {
  const double phi = std::atan2(k.y, k.x);
  if (phi >= 0.0) return phi;
  const double wrapped = phi + kTwoPi;
  // -tiny + 2 pi rounds to exactly 2 pi, which is outside [0, 2 pi).
  return wrapped < kTwoPi ? wrapped : 0.0;
}

/// wrap_angle without the fmod for the common case of an angle already in [0, 2 pi).
double wrap_fast(double phi) { return phi >= 0.0 && phi < kTwoPi ? phi : wrap_angle(phi); }

}  // namespace

const char* to_string(CornerRule rule) {
  switch (rule) {
    case CornerRule::strict:
      return "strict";
    case CornerRule::renormalize:
      return "renormalize";
    case CornerRule::nearest:
      return "nearest";
  }
  return "unknown";
}

CornerRule parse_corner_rule(const std::string& text) {
  if (text == "strict") return CornerRule::strict;
  if (text == "renormalize") return CornerRule::renormalize;
  if (text == "nearest") return CornerRule::nearest;
  throw InvalidArgument("measured interpolation '" + text +
                        "': expected one of strict, renormalize, nearest");
}

const char* to_string(IncidenceRule rule) {
  switch (rule) {
    case IncidenceRule::linear:
      return "linear";
    case IncidenceRule::mirror:
      return "mirror";
  }
  return "unknown";
}

IncidenceRule parse_incidence_rule(const std::string& text) {
  if (text == "linear") return IncidenceRule::linear;
  if (text == "mirror") return IncidenceRule::mirror;
  throw InvalidArgument("incidence interpolation '" + text + "': expected one of linear, mirror");
}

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
    throw InvalidArgument(
        "TableInterpolator needs a gridded table (table.grid set); this one is scattered (" +
        std::to_string(table.samples.size()) + " samples)");
  }
  grid_ = *table.grid;
  if (grid_.size() != table.samples.size()) {
    throw InvalidArgument("TableInterpolator: the grid has " + std::to_string(grid_.size()) +
                          " nodes but the table " + std::to_string(table.samples.size()) +
                          " samples");
  }
  theta_i_ = make_axis(grid_.theta_i, false, "theta_i");
  phi_i_ = make_axis(grid_.phi_i, true, "phi_i");
  theta_o_ = make_axis(grid_.theta_o, false, "theta_o");
  phi_o_ = make_axis(grid_.phi_o, true, "phi_o");
  values_.resize(3 * table.samples.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < table.samples.size(); ++i) {
    const BrdfSample& s = table.samples[i];
    // A missing sample is stored as NaN: any interpolation that gives it a non-zero weight
    // produces NaN, which evaluate_angles turns into "no data" with one check at the end.
    const bool usable = !s.missing && std::isfinite(s.value[0]) && std::isfinite(s.value[1]) &&
                        std::isfinite(s.value[2]);
    for (std::size_t c = 0; c < 3; ++c) values_[3 * i + c] = usable ? s.value[c] : nan;
  }
  stride_theta_i_ = 3 * grid_.phi_i.size() * grid_.theta_o.size() * grid_.phi_o.size();
  stride_phi_i_ = 3 * grid_.theta_o.size() * grid_.phi_o.size();
  stride_theta_o_ = 3 * grid_.phi_o.size();
  stride_phi_o_ = 3;
  fill_pole_nodes();
}

void TableInterpolator::fill_pole_nodes() {
  const std::size_t n_ti = grid_.theta_i.size(), n_pi = grid_.phi_i.size();
  const std::size_t n_to = grid_.theta_o.size(), n_po = grid_.phi_o.size();
  // Mean of the present nodes in one pole group (given by their offsets); the missing ones get it.
  const auto fill_group = [this](const std::vector<std::size_t>& offsets) {
    double sum[3] = {0.0, 0.0, 0.0};
    std::size_t present = 0;
    for (std::size_t o : offsets) {
      if (std::isnan(values_[o])) continue;
      for (std::size_t c = 0; c < 3; ++c) sum[c] += values_[o + c];
      ++present;
    }
    if (present == 0 || present == offsets.size()) return;
    for (std::size_t o : offsets) {
      if (!std::isnan(values_[o])) continue;
      for (std::size_t c = 0; c < 3; ++c) values_[o + c] = sum[c] / static_cast<double>(present);
    }
  };
  std::vector<std::size_t> group;
  if (grid_.theta_o.front() == 0.0 && n_po > 1) {
    for (std::size_t a = 0; a < n_ti; ++a)
      for (std::size_t b = 0; b < n_pi; ++b) {
        group.clear();
        for (std::size_t d = 0; d < n_po; ++d) group.push_back(3 * grid_.index(a, b, 0, d));
        fill_group(group);
      }
  }
  if (grid_.theta_i.front() == 0.0 && n_pi > 1) {
    for (std::size_t c = 0; c < n_to; ++c)
      for (std::size_t d = 0; d < n_po; ++d) {
        group.clear();
        for (std::size_t b = 0; b < n_pi; ++b) group.push_back(3 * grid_.index(0, b, c, d));
        fill_group(group);
      }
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
    lower = static_cast<std::size_t>(std::upper_bound(axis.values.begin(), axis.values.end(), phi) -
                                     axis.values.begin());
    lower = lower == 0 ? 0 : lower - 1;
  }
  lower = std::min(lower, n - 2);
  const double span = axis.values[lower + 1] - axis.values[lower];
  out.lower = lower;
  out.upper = lower + 1;
  out.weight_upper = snap_weight(std::min(1.0, std::max(0.0, (phi - axis.values[lower]) / span)));
}

std::optional<Rgb> TableInterpolator::evaluate_angles(double theta_i, double phi_i, double theta_o,
                                                      double phi_o) const {
  // NaN or infinite angles have no bracket (and would make the index arithmetic undefined).
  if (!std::isfinite(theta_i) || !std::isfinite(phi_i) || !std::isfinite(theta_o) ||
      !std::isfinite(phi_o)) {
    return std::nullopt;
  }
  if (phi_i_.values.size() == 1) {
    // Isotropic by construction: rotate the query about the normal onto the measured plane.
    phi_o = phi_o - phi_i + phi_i_.values.front();
    phi_i = phi_i_.values.front();
  }
  Bracket b[4];
  if (!bracket_theta(theta_i_, theta_i, b[0])) return std::nullopt;
  if (options_.incidence == IncidenceRule::mirror && b[0].weight_upper > 0.0 && b[0].weight_upper < 1.0) {
    return evaluate_mirror(theta_i, phi_i, theta_o, phi_o, b[0]);
  }
  bracket_phi(phi_i_, wrap_fast(phi_i), b[1]);
  if (!bracket_theta(theta_o_, theta_o, b[2])) return std::nullopt;
  bracket_phi(phi_o_, wrap_fast(phi_o), b[3]);

  // Per axis the corners that carry weight: one when the weight is exactly 0 or 1 (a grid
  // node, whose missing neighbour must not matter), two otherwise.
  struct Corners {
    std::size_t offset[2];
    double weight[2];
    int count;
  };
  const std::size_t strides[4] = {stride_theta_i_, stride_phi_i_, stride_theta_o_, stride_phi_o_};
  Corners axes[4];
  for (int a = 0; a < 4; ++a) {
    const double w = b[a].weight_upper;
    Corners& corners = axes[a];
    if (w == 0.0) {
      corners = {{b[a].lower * strides[a], 0}, {1.0, 0.0}, 1};
    } else if (w == 1.0) {
      corners = {{b[a].upper * strides[a], 0}, {1.0, 0.0}, 1};
    } else {
      corners = {{b[a].lower * strides[a], b[a].upper * strides[a]}, {1.0 - w, w}, 2};
    }
  }
  double r = 0.0, g = 0.0, bl = 0.0;
  // For the lenient rules: the weight of the present corners and the heaviest present corner.
  double present_weight = 0.0;
  double best_weight = -1.0;
  const double* best = nullptr;
  const bool strict = options_.corners == CornerRule::strict;
  for (int i0 = 0; i0 < axes[0].count; ++i0) {
    for (int i1 = 0; i1 < axes[1].count; ++i1) {
      const std::size_t offset01 = axes[0].offset[i0] + axes[1].offset[i1];
      const double weight01 = axes[0].weight[i0] * axes[1].weight[i1];
      for (int i2 = 0; i2 < axes[2].count; ++i2) {
        const std::size_t offset012 = offset01 + axes[2].offset[i2];
        const double weight012 = weight01 * axes[2].weight[i2];
        for (int i3 = 0; i3 < axes[3].count; ++i3) {
          const double* node = values_.data() + offset012 + axes[3].offset[i3];
          const double weight = weight012 * axes[3].weight[i3];
          if (!strict) {
            if (std::isnan(node[0]) || weight <= 0.0) continue;
            present_weight += weight;
            if (weight > best_weight) {
              best_weight = weight;
              best = node;
            }
          }
          r += weight * node[0];
          g += weight * node[1];
          bl += weight * node[2];
        }
      }
    }
  }
  if (options_.corners == CornerRule::nearest) {
    if (!best) return std::nullopt;
    return Rgb{best[0], best[1], best[2]};
  }
  if (options_.corners == CornerRule::renormalize) {
    if (!(present_weight > 0.0)) return std::nullopt;
    return Rgb{r / present_weight, g / present_weight, bl / present_weight};
  }
  // A missing corner with non-zero weight made the sum NaN.
  if (std::isnan(r) || std::isnan(g) || std::isnan(bl)) return std::nullopt;
  return Rgb{r, g, bl};
}

std::optional<Rgb> TableInterpolator::evaluate_mirror(double theta_i, double phi_i, double theta_o,
                                                      double phi_o, const Bracket& bracket) const {
  // The axis normal to the plane of incidence, a = z x e1 with e1 = (cos phi_i, sin phi_i, 0):
  // turning by beta about it takes z towards e1, so k1 turned by +delta reaches theta_i + delta
  // and its mirror direction moves by -delta.
  const Vec3 axis{-std::sin(phi_i), std::cos(phi_i), 0.0};
  const Vec3 k2 = direction_from_spherical(theta_o, phi_o);
  const auto turned = [&](double beta) {  // Rodrigues' rotation about the unit axis
    const double c = std::cos(beta);
    return k2 * c + axis.cross(k2) * std::sin(beta) + axis * (axis.dot(k2) * (1.0 - c));
  };
  const std::size_t nodes[2] = {bracket.lower, bracket.upper};
  const double weights[2] = {1.0 - bracket.weight_upper, bracket.weight_upper};
  std::optional<Rgb> slice[2];
  for (int k = 0; k < 2; ++k) {
    const double theta_k = theta_i_.values[nodes[k]];
    const Vec3 k2_turned = turned(-(theta_k - theta_i));
    if (k2_turned.z <= 0.0) continue;
    slice[k] = evaluate_angles(theta_k, phi_i, theta_of(k2_turned), phi_of(k2_turned));
  }
  if (slice[0] && slice[1]) {
    // Geometric where both are positive: a peak's height grows with the incidence roughly
    // exponentially (1 / cos^2 theta_i and the Fresnel rise), which a linear blend overshoots.
    Rgb out{};
    for (int c = 0; c < 3; ++c) {
      const double a = (*slice[0])[c], b = (*slice[1])[c];
      out[c] = a > 0.0 && b > 0.0 ? std::exp(weights[0] * std::log(a) + weights[1] * std::log(b))
                                  : weights[0] * a + weights[1] * b;
    }
    return out;
  }
  // One slice has no data: strict leaves a hole, renormalize and nearest take the other one.
  if (options_.corners == CornerRule::strict) return std::nullopt;
  return slice[0] ? slice[0] : slice[1];
}

std::optional<Rgb> TableInterpolator::evaluate(const Vec3& k1, const Vec3& k2) const {
  // Below the horizon there is no reflection measurement.
  if (k1.z <= 0.0 || k2.z <= 0.0) return std::nullopt;
  return evaluate_angles(theta_of(k1), phi_of(k1), theta_of(k2), phi_of(k2));
}

}  // namespace brdfmap
