// Detecting a wavelength column that stays bright towards grazing (channel_artifact.h).
#include "table/channel_artifact.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "math/conventions.h"

namespace brdfmap {

namespace {

constexpr std::size_t kMinNodes = 8;          // observed nodes a scan needs
constexpr double kMaxStepDeg = 2.5;           // the largest theta_o step of a fine scan
constexpr double kPeakOverBody = 20.0;        // a scan through a lobe
constexpr double kRatioOverPeak = 2.5;        // the column's colour against the highlight's
constexpr double kBrightOverBody = 10.0;      // still a lobe's value
constexpr double kKeptOfPeak = 0.25;          // the bright channel stays
constexpr std::size_t kMinRun = 3;

using ScanKey = std::tuple<long long, long long, long long>;

long long rounded(double radians) { return std::llround(radians * 1e6); }

double mean_of(const Rgb& v) { return (v[0] + v[1] + v[2]) / 3.0; }

/// max / min over the channels, the minimum floored so that a channel at 0 stays finite.
double channel_ratio(const Rgb& v, double floor) {
  const double hi = std::max({v[0], v[1], v[2]});
  const double lo = std::max(std::min({v[0], v[1], v[2]}), floor);
  return hi / lo;
}

int brightest(const Rgb& v) {
  return v[0] >= v[1] && v[0] >= v[2] ? 0 : (v[1] >= v[2] ? 1 : 2);
}

int dimmest(const Rgb& v) {
  return v[0] <= v[1] && v[0] <= v[2] ? 0 : (v[1] <= v[2] ? 1 : 2);
}

bool finite_rgb(const Rgb& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

/// The run of divergent nodes of one scan (indices into `nodes`, sorted by theta_o) that reaches
/// its last node, or an empty range.
std::pair<std::size_t, std::size_t> divergent_run(const std::vector<std::pair<double, std::size_t>>& nodes,
                                                  const BrdfTable& table, double body) {
  const auto value = [&](std::size_t n) { return table.samples[nodes[n].second].value; };
  // The lobe's peak by its dimmest channel: a column that stays bright can outshine the peak
  // in the mean (on one paint 465 nm rises to the scan's end), never in the minimum.
  const auto dimmest_value = [&](std::size_t n) { const Rgb v = value(n); return std::min({v[0], v[1], v[2]}); };
  std::size_t peak = 0;
  for (std::size_t n = 1; n < nodes.size(); ++n) {
    if (dimmest_value(n) > dimmest_value(peak)) peak = n;
  }
  const Rgb at_peak = value(peak);
  if (!(mean_of(at_peak) >= kPeakOverBody * body)) return {0, 0};
  const double floor = 1e-6 * std::max({at_peak[0], at_peak[1], at_peak[2]});
  const double peak_ratio = channel_ratio(at_peak, floor);
  const auto divergent = [&](std::size_t n) {
    const Rgb v = value(n);
    const int c = brightest(v);
    return channel_ratio(v, floor) >= kRatioOverPeak * peak_ratio && v[c] >= kBrightOverBody * body &&
           v[c] >= kKeptOfPeak * at_peak[c];
  };
  std::size_t first = nodes.size();
  while (first > peak + 1 && divergent(first - 1)) --first;
  if (nodes.size() - first < kMinRun) return {0, 0};
  return {first, nodes.size()};
}

}  // namespace

ChannelArtifact detect_channel_artifact(const BrdfTable& table) {
  ChannelArtifact out;
  if (table.channel_count != 3) return out;
  // A grid whose theta_o nodes are all farther apart than a fine scan's step has no fine scan
  // (UTIA's 15 deg): said before any grouping, since every fit asks.
  if (table.grid && table.grid->theta_o.size() >= 2) {
    const std::vector<double>& theta_o = table.grid->theta_o;
    double smallest = theta_o[1] - theta_o[0];
    for (std::size_t k = 2; k < theta_o.size(); ++k) smallest = std::min(smallest, theta_o[k] - theta_o[k - 1]);
    if (smallest > degrees_to_radians(kMaxStepDeg) + 1e-9) return out;
  }
  // The body: the median of the channels' mean over the observed samples.
  std::vector<double> means;
  means.reserve(table.samples.size());
  std::map<ScanKey, std::vector<std::pair<double, std::size_t>>> scans;
  for (std::size_t i = 0; i < table.samples.size(); ++i) {
    const BrdfSample& s = table.samples[i];
    if (s.missing || !finite_rgb(s.value)) continue;
    means.push_back(mean_of(s.value));
    scans[{rounded(s.theta_i), rounded(s.phi_i), rounded(s.phi_o)}].emplace_back(s.theta_o, i);
  }
  if (means.empty()) return out;
  const auto middle = means.begin() + static_cast<std::ptrdiff_t>(means.size() / 2);
  std::nth_element(means.begin(), middle, means.end());
  const double body = *middle;
  if (!(body > 0.0)) return out;
  for (auto& [key, nodes] : scans) {
    if (nodes.size() < kMinNodes) continue;
    std::sort(nodes.begin(), nodes.end());
    bool fine = true;
    for (std::size_t n = 1; n < nodes.size() && fine; ++n) {
      fine = nodes[n].first - nodes[n - 1].first <= degrees_to_radians(kMaxStepDeg) + 1e-9;
    }
    if (!fine) continue;
    const auto [first, end] = divergent_run(nodes, table, body);
    if (first == end) continue;
    const BrdfSample& last = table.samples[nodes[end - 1].second];
    ChannelArtifactRun run;
    run.theta_i_deg = radians_to_degrees(last.theta_i);
    run.phi_i_deg = radians_to_degrees(last.phi_i);
    run.phi_o_deg = radians_to_degrees(last.phi_o);
    run.theta_o_from_deg = radians_to_degrees(nodes[first].first);
    run.theta_o_to_deg = radians_to_degrees(last.theta_o);
    run.channel = brightest(last.value);
    run.bright_value = last.value[run.channel];
    run.dim_value = last.value[dimmest(last.value)];
    out.runs.push_back(run);
    for (std::size_t n = first; n < end; ++n) out.samples.push_back(nodes[n].second);
  }
  std::sort(out.samples.begin(), out.samples.end());
  return out;
}

BrdfTable without_samples(const BrdfTable& table, const std::vector<std::size_t>& samples) {
  BrdfTable out = table;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i : samples) {
    out.samples[i].missing = true;
    out.samples[i].value = {nan, nan, nan};
  }
  return out;
}

std::string describe_longest_run(const ChannelArtifact& artifact) {
  if (artifact.runs.empty()) return {};
  const ChannelArtifactRun* longest = &artifact.runs.front();
  for (const ChannelArtifactRun& run : artifact.runs) {
    if (run.theta_o_to_deg - run.theta_o_from_deg > longest->theta_o_to_deg - longest->theta_o_from_deg) longest = &run;
  }
  static constexpr const char* kChannel[] = {"r", "g", "b"};
  std::ostringstream text;
  text.precision(3);
  text << "theta_i " << longest->theta_i_deg << ", phi_o " << longest->phi_o_deg << " deg, theta_o "
       << longest->theta_o_from_deg << "-" << longest->theta_o_to_deg << " deg: " << kChannel[longest->channel]
       << " at " << longest->bright_value << " 1/sr against " << longest->dim_value;
  return text.str();
}

}  // namespace brdfmap
