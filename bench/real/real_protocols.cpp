#include "real/real_protocols.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <tuple>
#include <utility>

#include "math/errors.h"

namespace brdfmap::bench {
namespace {

/// Angle comparisons on file values (radians written with 6-15 digits).
constexpr double kEps = 1e-6;
constexpr double kMiniDiffThetaMaxDeg = 75.0;
constexpr int kFolds = 5;

bool above_deg(double radians, double degrees) {
  return radians > degrees_to_radians(degrees) + kEps;
}

/// An angle as an integer key in hundredths of a degree.
long long key_of(double radians) { return std::llround(radians_to_degrees(radians) * 100.0); }

/// Incidence of a scattered row in whole degrees (the Cornell files print 6 digits).
long long incidence_deg(const BrdfSample& s) { return std::llround(radians_to_degrees(s.theta_i)); }

/// The measured rows of a Mini-Diff grid by (theta_i, theta_s, phi_s); theta_s = 0 is one
/// direction whatever its azimuth, so its key has phi_s 0.
class GridLookup {
 public:
  GridLookup(const BrdfTable& table, const std::vector<std::size_t>& rows) : table_(table) {
    for (std::size_t r : rows) {
      const BrdfSample& s = table.samples[r];
      index_[key(s.theta_i, s.theta_o, s.phi_o)] = r;
    }
  }
  std::optional<Rgb> value(double theta_i, double theta_o, double phi_o) const {
    const auto it = index_.find(key(theta_i, theta_o, phi_o));
    if (it == index_.end()) return std::nullopt;
    return table_.samples[it->second].value;
  }

 private:
  using Key = std::tuple<long long, long long, long long>;
  static Key key(double theta_i, double theta_o, double phi_o) {
    const long long t = key_of(theta_o);
    return {key_of(theta_i), t, t == 0 ? 0 : key_of(wrap_angle(phi_o))};
  }
  const BrdfTable& table_;
  std::map<Key, std::size_t> index_;
};

/// The outgoing direction of a row with its azimuth taken relative to phi_i.
Vec3 relative_outgoing(const BrdfSample& s) {
  return direction_from_spherical(s.theta_o, s.phi_o - s.phi_i);
}

/// Training rows of a scattered table grouped by incidence (whole degrees).
using IncidenceGroups = std::map<long long, std::vector<std::size_t>>;

IncidenceGroups group_by_incidence(const BrdfTable& table, const std::vector<std::size_t>& rows) {
  IncidenceGroups out;
  for (std::size_t r : rows) out[incidence_deg(table.samples[r])].push_back(r);
  return out;
}

/// The value of the row of `candidates` whose outgoing direction (relative to phi_i) is nearest
/// to that of `row`.
std::optional<Rgb> nearest_outgoing(const BrdfTable& table,
                                    const std::vector<std::size_t>& candidates,
                                    const BrdfSample& row) {
  const Vec3 target = relative_outgoing(row);
  double best = -std::numeric_limits<double>::infinity();
  std::optional<Rgb> out;
  for (std::size_t c : candidates) {
    const double cosine = relative_outgoing(table.samples[c]).dot(target);
    if (cosine > best) {
      best = cosine;
      out = table.samples[c].value;
    }
  }
  return out;
}

RealFold mini_diff_fold(const std::string& key, const BrdfTable& table,
                        const std::vector<std::size_t>& kept) {
  const GridLookup measured(table, kept);
  RealFold fold;
  for (std::size_t r : kept) {
    const BrdfSample& s = table.samples[r];
    bool held = false;
    std::optional<Rgb> baseline;
    if (key == "a" && above_deg(s.theta_o, 60.0)) {
      held = true;
      baseline = measured.value(s.theta_i, degrees_to_radians(60.0), s.phi_o);
    } else if (key == "b" && above_deg(s.theta_i, 40.0)) {
      held = true;
      baseline = measured.value(degrees_to_radians(40.0), s.theta_o, s.phi_o);
    } else if (key == "c" && s.theta_o > kEps && s.phi_o >= degrees_to_radians(50.0) - kEps &&
               s.phi_o <= degrees_to_radians(130.0) + kEps) {
      held = true;
      const auto low = measured.value(s.theta_i, s.theta_o, degrees_to_radians(40.0));
      const auto high = measured.value(s.theta_i, s.theta_o, degrees_to_radians(140.0));
      if (low && high) {
        const double w = (radians_to_degrees(s.phi_o) - 40.0) / 100.0;
        Rgb v;
        for (int c = 0; c < 3; ++c) v[c] = (1.0 - w) * (*low)[c] + w * (*high)[c];
        baseline = v;
      }
    }
    if (held) {
      fold.held.push_back(r);
      fold.baseline.push_back(baseline);
    } else {
      fold.training.push_back(r);
    }
  }
  return fold;
}

/// Mean of the nearest outgoing samples at the incidences next below and above the row's
/// among the training groups (one of them alone at the ends).
std::optional<Rgb> neighbouring_incidences(const BrdfTable& table, const IncidenceGroups& groups,
                                           const BrdfSample& row) {
  const long long incidence = incidence_deg(row);
  const auto upper = groups.upper_bound(incidence);
  std::vector<std::optional<Rgb>> found;
  if (upper != groups.begin())
    found.push_back(nearest_outgoing(table, std::prev(upper)->second, row));
  if (upper != groups.end()) found.push_back(nearest_outgoing(table, upper->second, row));
  Rgb sum{0.0, 0.0, 0.0};
  int count = 0;
  for (const auto& v : found) {
    if (!v) continue;
    for (int c = 0; c < 3; ++c) sum[c] += (*v)[c];
    ++count;
  }
  if (count == 0) return std::nullopt;
  for (double& v : sum) v /= count;
  return sum;
}

/// The incidence and interior folds of a scattered table.
RealFold cornell_fold(const std::string& key, const BrdfTable& table,
                      const std::vector<std::size_t>& kept) {
  RealFold fold;
  for (std::size_t r : kept) {
    const long long incidence = incidence_deg(table.samples[r]);
    const bool held = key == "inc" ? incidence > 60 : (incidence == 30 || incidence == 50);
    (held ? fold.held : fold.training).push_back(r);
  }
  const IncidenceGroups groups = group_by_incidence(table, fold.training);
  for (std::size_t r : fold.held) {
    const BrdfSample& s = table.samples[r];
    if (key == "inc") {
      const auto it = groups.find(60);
      fold.baseline.push_back(it == groups.end() ? std::nullopt
                                                 : nearest_outgoing(table, it->second, s));
    } else {
      fold.baseline.push_back(neighbouring_incidences(table, groups, s));
    }
  }
  return fold;
}

/// The distinct incidences (whole degrees) of `rows`, increasing.
std::vector<long long> incidences_of(const BrdfTable& table, const std::vector<std::size_t>& rows) {
  std::vector<long long> out;
  for (const auto& [incidence, group] : group_by_incidence(table, rows)) out.push_back(incidence);
  return out;
}

/// The held-out incidences of an RGL protocol among the measured ones: "rgl-int" the slice
/// nearest 40 deg, "rgl-inc" the slices above max(second-largest, 60 deg).
std::vector<long long> rgl_held_incidences(const std::string& key,
                                           const std::vector<long long>& incidences) {
  if (incidences.size() < 3) {
    throw InvalidArgument("the RGL protocols need at least 3 measured theta_i slices, the file has " +
                          std::to_string(incidences.size()));
  }
  if (key == "rgl-int") {
    long long best = incidences[0];
    for (long long i : incidences)
      if (std::llabs(i - 40) < std::llabs(best - 40)) best = i;
    return {best};
  }
  const long long threshold = std::max(incidences[incidences.size() - 2], 60LL);
  std::vector<long long> out;
  for (long long i : incidences)
    if (i > threshold) out.push_back(i);
  return out;
}

/// The interior and incidence folds of an RGL file: whole theta_i slices hidden; the baseline
/// is the mean of the nearest outgoing samples at the neighbouring training incidences (the one
/// below alone above the last training slice).
RealFold rgl_fold(const std::string& key, const BrdfTable& table,
                  const std::vector<std::size_t>& kept) {
  const std::vector<long long> hidden = rgl_held_incidences(key, incidences_of(table, kept));
  RealFold fold;
  for (std::size_t r : kept) {
    const long long incidence = incidence_deg(table.samples[r]);
    const bool held = std::find(hidden.begin(), hidden.end(), incidence) != hidden.end();
    (held ? fold.held : fold.training).push_back(r);
  }
  const IncidenceGroups groups = group_by_incidence(table, fold.training);
  for (std::size_t r : fold.held)
    fold.baseline.push_back(neighbouring_incidences(table, groups, table.samples[r]));
  return fold;
}

/// Five folds over the shuffled rows; a Fisher-Yates shuffle on std::mt19937_64 (whose output
/// the standard fixes) so the folds are the same with every standard library.
std::vector<RealFold> cross_validation_folds(const BrdfTable& table,
                                             const std::vector<std::size_t>& kept,
                                             std::uint64_t seed) {
  std::vector<std::size_t> order = kept;
  std::mt19937_64 random(seed);
  for (std::size_t i = order.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(random() % i);
    std::swap(order[i - 1], order[j]);
  }
  std::vector<RealFold> folds(kFolds);
  for (std::size_t p = 0; p < order.size(); ++p) {
    for (int k = 0; k < kFolds; ++k) {
      (static_cast<int>(p % kFolds) == k ? folds[k].held : folds[k].training).push_back(order[p]);
    }
  }
  for (RealFold& fold : folds) {
    const IncidenceGroups groups = group_by_incidence(table, fold.training);
    for (std::size_t r : fold.held) {
      const auto it = groups.find(incidence_deg(table.samples[r]));
      fold.baseline.push_back(it == groups.end()
                                  ? std::nullopt
                                  : nearest_outgoing(table, it->second, table.samples[r]));
    }
  }
  return folds;
}

}  // namespace

const std::vector<RealProtocol>& real_protocols() {
  static const std::vector<RealProtocol> protocols{
      {"a", "elevation", "fit theta_s <= 60 deg, predict 60 < theta_s <= 75 deg", "clamp at 60",
       Instrument::mini_diff},
      {"b", "incidence", "fit theta_i <= 40 deg, predict theta_i = 60 deg", "nearest theta_i",
       Instrument::mini_diff},
      {"c", "azimuth gap", "hide 50 <= phi_s <= 130 deg (theta_s > 0), fit the rest",
       "linear in phi", Instrument::mini_diff},
      {"full", "all rows", "fit every row with theta_s <= 75 deg", "", Instrument::mini_diff},
      {"inc", "incidence", "fit theta_i <= 60 deg, predict 70 and 80 deg", "nearest at 60",
       Instrument::cornell},
      {"int", "interior", "hide theta_i 30 and 50 deg", "nearest at neighbours",
       Instrument::cornell},
      {"cv", "5-fold CV", "5 folds over the rows (seeded shuffle)", "nearest at same theta_i",
       Instrument::cornell},
      {"full", "all rows", "fit every row", "", Instrument::cornell},
      {"rgl-int", "interior", "hide the theta_i slice nearest 40 deg", "nearest at neighbours",
       Instrument::rgl},
      {"rgl-inc", "incidence",
       "hide the theta_i slices above the second-largest measured theta_i (and above 60 deg)",
       "nearest at the highest kept", Instrument::rgl},
      {"full", "all rows", "fit every measured row", "", Instrument::rgl},
  };
  return protocols;
}

std::vector<std::size_t> kept_rows(const BrdfTable& table, Instrument instrument) {
  std::vector<std::size_t> out;
  for (std::size_t r = 0; r < table.samples.size(); ++r) {
    const BrdfSample& s = table.samples[r];
    if (s.missing) continue;
    bool finite = true;
    for (double v : s.value) finite = finite && std::isfinite(v);
    if (!finite) continue;
    // Why: above 75 deg the Mini-Diff's software tapers its values to 0, which no BRDF does.
    if (instrument == Instrument::mini_diff && above_deg(s.theta_o, kMiniDiffThetaMaxDeg)) continue;
    out.push_back(r);
  }
  return out;
}

std::vector<RealFold> split_protocol(const RealProtocol& protocol, const BrdfTable& table,
                                     const std::vector<std::size_t>& kept, std::uint64_t seed) {
  if (protocol.key == "full") {
    RealFold fold;
    fold.training = kept;
    return {fold};
  }
  if (protocol.instrument == Instrument::mini_diff) {
    if (protocol.key != "a" && protocol.key != "b" && protocol.key != "c") {
      throw InvalidArgument("unknown Mini-Diff protocol '" + protocol.key + "'");
    }
    return {mini_diff_fold(protocol.key, table, kept)};
  }
  if (protocol.instrument == Instrument::rgl) {
    if (protocol.key != "rgl-int" && protocol.key != "rgl-inc") {
      throw InvalidArgument("unknown RGL protocol '" + protocol.key + "'");
    }
    return {rgl_fold(protocol.key, table, kept)};
  }
  if (protocol.key == "cv") return cross_validation_folds(table, kept, seed);
  if (protocol.key != "inc" && protocol.key != "int") {
    throw InvalidArgument("unknown Cornell protocol '" + protocol.key + "'");
  }
  return {cornell_fold(protocol.key, table, kept)};
}

BrdfTable training_table(const BrdfTable& table, const std::vector<std::size_t>& training) {
  BrdfTable out = table;
  std::vector<char> keep(table.samples.size(), 0);
  for (std::size_t r : training) keep[r] = 1;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t r = 0; r < out.samples.size(); ++r) {
    if (keep[r]) continue;
    out.samples[r].missing = true;
    out.samples[r].value = {nan, nan, nan};
  }
  return out;
}

}  // namespace brdfmap::bench
