// Detecting a goniometer's horizon taper (horizon_taper.h).
#include "table/horizon_taper.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "math/conventions.h"

namespace brdfmap {

namespace {

constexpr double kHorizonDeg = 88.0;         // a scan reaching this reaches the horizon
constexpr std::size_t kMinHighNodes = 6;     // nodes above 60 deg a scan needs
constexpr double kTaperedFraction = 0.10;    // last value below this fraction of the reference
constexpr std::size_t kMinScans = 10;
constexpr double kMinTaperedShare = 0.80;
constexpr double kRampWindowDeg = 10.0;      // nodes this far below the last one read the ramp
constexpr double kPlateauFromDeg = 15.0;     // nodes 15-18 deg below the last one: the plateau
constexpr double kPlateauToDeg = 18.0;

double median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

/// Scan key: the angles rounded to 1e-6 rad (grid and scan files repeat them exactly).
using ScanKey = std::tuple<long long, long long, long long>;

long long rounded(double radians) { return std::llround(radians * 1e6); }

}  // namespace

std::optional<HorizonTaper> detect_horizon_taper(const BrdfTable& table) {
  // Scans are a gridded table's (scan files are read as grids); a table without samples at the
  // horizon (UTIA's end at 75 deg) has none that qualify: both return before any grouping.
  if (!table.grid) return std::nullopt;
  const double horizon = degrees_to_radians(kHorizonDeg);
  std::size_t at_horizon = 0;
  for (const BrdfSample& s : table.samples) at_horizon += !s.missing && s.theta_o >= horizon ? 1 : 0;
  if (at_horizon < kMinScans) return std::nullopt;
  std::map<ScanKey, std::vector<std::pair<double, double>>> scans;  // theta_o (deg), value
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    double mean = 0.0;
    const int channels = std::max(1, std::min(table.channel_count, 3));
    for (int c = 0; c < channels; ++c) mean += s.value[c] / channels;
    if (!std::isfinite(mean)) continue;
    scans[{rounded(s.theta_i), rounded(s.phi_i), rounded(s.phi_o)}].emplace_back(radians_to_degrees(s.theta_o), mean);
  }
  HorizonTaper out;
  std::vector<double> starts;
  for (auto& [key, nodes] : scans) {
    std::sort(nodes.begin(), nodes.end());
    const double top = nodes.back().first;
    if (top < kHorizonDeg) continue;
    const auto high = std::count_if(nodes.begin(), nodes.end(), [](const auto& n) { return n.first > 60.0; });
    if (static_cast<std::size_t>(high) < kMinHighNodes) continue;
    std::vector<double> reference_values;
    for (const auto& [theta, value] : nodes) {
      if (theta >= 50.0 && theta <= 65.0) reference_values.push_back(value);
    }
    const double reference = median(reference_values);
    if (!(reference > 0.0)) continue;
    ++out.scans;
    if (!(nodes.back().second < kTaperedFraction * reference)) continue;
    ++out.tapered;
    // The ramp v = a (top - theta) through the nodes of the last kRampWindowDeg (least squares
    // through (top, 0)), and the plateau before it (the median over the nodes kPlateauFromDeg to
    // kPlateauToDeg below the last one, next to where a 15 deg ramp starts; a longer ramp is read
    // short): the ramp starts where it reaches the plateau.
    double vt = 0.0, tt = 0.0;
    std::vector<double> plateau;
    for (const auto& [theta, value] : nodes) {
      const double depth = top - theta;
      if (depth > 0.0 && depth < kRampWindowDeg) {
        vt += value * depth;
        tt += depth * depth;
      } else if (depth >= kPlateauFromDeg && depth <= kPlateauToDeg) {
        plateau.push_back(value);
      }
    }
    const double slope = tt > 0.0 ? vt / tt : 0.0;
    const double level = median(plateau);
    if (slope > 0.0 && level > 0.0) starts.push_back(top - level / slope);
  }
  if (out.scans < kMinScans || static_cast<double>(out.tapered) < kMinTaperedShare * static_cast<double>(out.scans) ||
      starts.empty()) {
    return std::nullopt;
  }
  const double start = median(starts);
  // The theta_o node nearest the ramp's start.
  double node = -1.0;
  for (const auto& [key, nodes] : scans) {
    for (const auto& n : nodes) {
      if (node < 0.0 || std::abs(n.first - start) < std::abs(node - start)) node = n.first;
    }
  }
  if (!(node > 0.0) || node >= kHorizonDeg) return std::nullopt;
  out.start_deg = node;
  return out;
}

}  // namespace brdfmap
