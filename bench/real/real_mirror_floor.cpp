#include "real/real_mirror_floor.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

namespace brdfmap::bench {
namespace {

double tolerance_radians() { return degrees_to_radians(kMirrorToleranceDeg); }

Vec3 incidence_of(const BrdfSample& s) { return direction_from_spherical(s.theta_i, s.phi_i); }
Vec3 outgoing_of(const BrdfSample& s) { return direction_from_spherical(s.theta_o, s.phi_o); }

/// The measured rows bucketed by incidence direction and by the (x, y) of their outgoing
/// direction on a square grid of cell size tolerance: on the upper hemisphere (x, y) names the
/// direction, and two directions within the tolerance have (x, y) within it too, so a match lies
/// in the 3 x 3 cells around the target's (theta_s = 0 and the azimuth's wrap need no care).
class OutgoingIndex {
 public:
  OutgoingIndex(const BrdfTable& table, const std::vector<std::size_t>& measured)
      : table_(table), cos_tolerance_(std::cos(tolerance_radians())) {
    for (std::size_t r : measured) {
      const BrdfSample& s = table.samples[r];
      const std::optional<std::size_t> found = incidence_group(incidence_of(s));
      const std::size_t group = found ? *found : add_group(incidence_of(s));
      const Vec3 k = outgoing_of(s);
      cells_[{group, cell(k.x), cell(k.y)}].push_back(r);
    }
  }

  /// The row other than `row` nearest to `target` at the incidence of `row`, within the
  /// tolerance.
  std::optional<std::size_t> nearest(std::size_t row, const Vec3& target) const {
    const std::optional<std::size_t> group = incidence_group(incidence_of(table_.samples[row]));
    if (!group) return std::nullopt;
    std::optional<std::size_t> best;
    double best_cosine = cos_tolerance_;
    for (long long dx = -1; dx <= 1; ++dx) {
      for (long long dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find({*group, cell(target.x) + dx, cell(target.y) + dy});
        if (it == cells_.end()) continue;
        for (std::size_t candidate : it->second) {
          const double cosine = outgoing_of(table_.samples[candidate]).dot(target);
          if (candidate == row || cosine < best_cosine) continue;
          best_cosine = cosine;
          best = candidate;
        }
      }
    }
    return best;
  }

 private:
  long long cell(double coordinate) const {
    return static_cast<long long>(std::floor(coordinate / tolerance_radians()));
  }
  std::optional<std::size_t> incidence_group(const Vec3& k) const {
    for (std::size_t g = 0; g < incidences_.size(); ++g)
      if (incidences_[g].dot(k) >= cos_tolerance_) return g;
    return std::nullopt;
  }
  std::size_t add_group(const Vec3& k) {
    incidences_.push_back(k);
    return incidences_.size() - 1;
  }

  const BrdfTable& table_;
  double cos_tolerance_;
  std::vector<Vec3> incidences_;
  std::map<std::tuple<std::size_t, long long, long long>, std::vector<std::size_t>> cells_;
};

}  // namespace

bool single_incidence_azimuth(const BrdfTable& table, const std::vector<std::size_t>& rows) {
  std::optional<double> first;
  for (std::size_t r : rows) {
    const BrdfSample& s = table.samples[r];
    // Why: at normal incidence phi_i names no direction; a file writes any value there.
    if (s.theta_i <= tolerance_radians()) continue;
    if (!first) {
      first = s.phi_i;
      continue;
    }
    const double difference = wrap_angle(s.phi_i - *first);
    if (std::min(difference, kTwoPi - difference) > tolerance_radians()) return false;
  }
  return true;
}

std::vector<std::optional<std::size_t>> mirror_partners(const BrdfTable& table,
                                                        const std::vector<std::size_t>& rows,
                                                        const std::vector<std::size_t>& measured) {
  const OutgoingIndex index(table, measured);
  std::vector<std::optional<std::size_t>> out;
  out.reserve(rows.size());
  for (std::size_t r : rows) {
    const BrdfSample& s = table.samples[r];
    out.push_back(index.nearest(r, direction_from_spherical(s.theta_o, 2.0 * s.phi_i - s.phi_o)));
  }
  return out;
}

Rgb mirror_floor_value(const Rgb& measured, const Rgb& partner) {
  Rgb out;
  for (int c = 0; c < 3; ++c) {
    // Why clamped: the scores clamp the measurement at 0, so the floor is the best value for
    // the clamped pair; the result is then >= 0 too.
    const double m = std::max(measured[c], 0.0), m_partner = std::max(partner[c], 0.0);
    out[c] = std::max(std::sqrt((m + kLogOffset) * (m_partner + kLogOffset)) - kLogOffset, 0.0);
  }
  return out;
}

std::vector<std::optional<Rgb>> mirror_floor_predictions(const BrdfTable& table,
                                                         const std::vector<std::size_t>& rows,
                                                         const std::vector<std::size_t>& measured) {
  const std::vector<std::optional<std::size_t>> partners = mirror_partners(table, rows, measured);
  std::vector<std::optional<Rgb>> out;
  out.reserve(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (!partners[k]) {
      out.emplace_back();
      continue;
    }
    out.push_back(
        mirror_floor_value(table.samples[rows[k]].value, table.samples[*partners[k]].value));
  }
  return out;
}

std::optional<RealScore> mirror_floor_score(const BrdfTable& table,
                                            const std::vector<std::size_t>& rows,
                                            const std::vector<std::size_t>& measured) {
  if (!single_incidence_azimuth(table, measured)) return std::nullopt;
  ErrorSums sums;
  add_rows(table, rows, mirror_floor_predictions(table, rows, measured), sums);
  return sums.score();
}

}  // namespace brdfmap::bench
