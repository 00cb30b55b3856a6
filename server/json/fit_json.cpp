// fit.json reading and writing; FitOptions from string pairs.
#include "json/fit_json.h"

#include <cmath>
#include <optional>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "formats/number_text.h"
#include "fit/fit_option_table.h"
#include "math/conventions.h"
#include "math/errors.h"

namespace brdfmap {

namespace {

using nlohmann::json;

/// The option keys of fit_option_table(), nullptr-terminated (fit_option_keys()).
const char* const* option_keys() {
  static const std::vector<const char*> keys = [] {
    std::vector<const char*> out;
    for (const FitOptionRow& row : fit_option_table()) out.push_back(row.key);
    out.push_back(nullptr);
    return out;
  }();
  return keys.data();
}

std::string accepted_keys() {
  std::string list;
  for (const char* const* k = option_keys(); *k; ++k) {
    if (!list.empty()) list += ", ";
    list += *k;
  }
  return list;
}

[[noreturn]] void fail(const std::string& field, const std::string& expected) {
  throw FormatError("fit.json: field '" + field + "': expected " + expected);
}

const json& member(const json& object, const std::string& key, const std::string& path) {
  if (!object.is_object()) fail(path, "an object");
  auto it = object.find(key);
  if (it == object.end()) fail(path.empty() ? key : path + "." + key, "a value (field is missing)");
  return *it;
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

double get_number(const json& object, const std::string& key, const std::string& path) {
  const json& v = member(object, key, path);
  if (!v.is_number()) fail(join(path, key), "a number");
  const double value = v.get<double>();
  if (!std::isfinite(value)) fail(join(path, key), "a finite number");
  return value;
}

long long get_integer(const json& object, const std::string& key, const std::string& path) {
  const json& v = member(object, key, path);
  if (!v.is_number_integer()) fail(join(path, key), "an integer");
  return v.get<long long>();
}

std::string get_string(const json& object, const std::string& key, const std::string& path) {
  const json& v = member(object, key, path);
  if (!v.is_string()) fail(join(path, key), "a string");
  return v.get<std::string>();
}

bool get_bool(const json& object, const std::string& key, const std::string& path) {
  const json& v = member(object, key, path);
  if (!v.is_boolean()) fail(join(path, key), "true or false");
  return v.get<bool>();
}

std::vector<double> get_numbers(const json& object, const std::string& key,
                                const std::string& path) {
  const json& v = member(object, key, path);
  if (!v.is_array()) fail(join(path, key), "an array of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) {
      fail(join(path, key) + "[" + std::to_string(i) + "]", "a finite number");
    }
    out.push_back(v[i].get<double>());
  }
  return out;
}

Rgb get_rgb(const json& object, const std::string& key, const std::string& path) {
  const std::vector<double> values = get_numbers(object, key, path);
  if (values.size() != 3) fail(join(path, key), "an array of 3 numbers (r, g, b)");
  return {values[0], values[1], values[2]};
}

/// The value of an optional field (added in a later version of the layout), or `fallback`
/// when the field is absent. A present field must still have the right type.
double get_number_or(const json& object, const std::string& key, const std::string& path,
                     double fallback) {
  return object.contains(key) ? get_number(object, key, path) : fallback;
}

bool get_bool_or(const json& object, const std::string& key, const std::string& path,
                 bool fallback) {
  return object.contains(key) ? get_bool(object, key, path) : fallback;
}

std::size_t get_count(const json& object, const std::string& key, const std::string& path) {
  const long long value = get_integer(object, key, path);
  if (value < 0) fail(join(path, key), "an integer >= 0");
  return static_cast<std::size_t>(value);
}

/// An optional string field: `fallback` when absent (a present field must be a string).
std::string get_string_or(const json& object, const std::string& key, const std::string& path,
                          const std::string& fallback) {
  return object.contains(key) ? get_string(object, key, path) : fallback;
}

/// Reads the four bounds (degrees) of a theta_i x theta_o cell into any struct that has them
/// (ResidualRegion, LogRatioRegion, DownWeightedSamples).
template <typename Cell>
void read_cell_bounds(const json& object, const std::string& path, Cell& cell) {
  cell.theta_i_min_deg = get_number(object, "theta_i_min_deg", path);
  cell.theta_i_max_deg = get_number(object, "theta_i_max_deg", path);
  cell.theta_o_min_deg = get_number(object, "theta_o_min_deg", path);
  cell.theta_o_max_deg = get_number(object, "theta_o_max_deg", path);
}

/// A region's `share` of the total: a fraction in [0, 1] (1e-9 over 1 for rounding).
double get_share(const json& object, const std::string& path) {
  const double share = get_number(object, "share", path);
  if (share < 0.0 || share > 1.0 + 1e-9) fail(join(path, "share"), "a number in [0, 1]");
  return share;
}

constexpr const char* kChannelNames[] = {"r", "g", "b"};

json quality_to_json(const FitQuality& q) {
  json channels = json::object();
  for (int c = 0; c < 3; ++c) {
    channels[kChannelNames[c]] = json{{"rel_rms_cos", q.channels[c].rel_rms_cos},
                                      {"log_rms", q.channels[c].log_rms},
                                      {"log_ratio_rms", q.channels[c].log_ratio_rms}};
  }
  const ResidualRegion& w = q.worst_region;
  const LogRatioRegion& l = q.worst_log_region;
  return json{{"assessed", q.assessed},
              {"samples", q.samples},
              {"channels", channels},
              {"rel_rms_cos", q.rel_rms_cos},
              {"log_rms", q.log_rms},
              {"worst_region",
               {{"theta_i_min_deg", w.theta_i_min_deg},
                {"theta_i_max_deg", w.theta_i_max_deg},
                {"theta_o_min_deg", w.theta_o_min_deg},
                {"theta_o_max_deg", w.theta_o_max_deg},
                {"share", w.share},
                {"rel_rms_cos", w.rel_rms_cos},
                {"samples", w.samples}}},
              {"log_ratio_rms", q.log_ratio_rms},
              {"worst_log_region",
               {{"theta_i_min_deg", l.theta_i_min_deg},
                {"theta_i_max_deg", l.theta_i_max_deg},
                {"theta_o_min_deg", l.theta_o_min_deg},
                {"theta_o_max_deg", l.theta_o_max_deg},
                {"share", l.share},
                {"log_ratio_rms", l.log_ratio_rms},
                {"samples", l.samples}}},
              {"last_relative_change", q.last_relative_change},
              {"still_moving", q.still_moving}};
}

json noise_to_json(const NoiseDiagnostics& n) {
  return json{{"estimated", n.estimated},
              {"weighted", n.weighted},
              {"additive_sigma", n.additive_sigma},
              {"relative_sigma", n.relative_sigma}};
}

NoiseDiagnostics noise_from_json(const json& object, const std::string& path) {
  if (!object.is_object()) fail(path, "an object");
  NoiseDiagnostics n;
  n.estimated = get_bool(object, "estimated", path);
  n.weighted = get_bool(object, "weighted", path);
  n.additive_sigma = get_number(object, "additive_sigma", path);
  n.relative_sigma = get_number(object, "relative_sigma", path);
  if (n.additive_sigma < 0.0) fail(join(path, "additive_sigma"), "a number >= 0");
  if (n.relative_sigma < 0.0) fail(join(path, "relative_sigma"), "a number >= 0");
  if (n.weighted && !n.estimated) fail(join(path, "weighted"), "false when estimated is false");
  return n;
}

FitQuality quality_from_json(const json& object, const std::string& path) {
  if (!object.is_object()) fail(path, "an object");
  FitQuality q;
  q.assessed = get_bool(object, "assessed", path);
  q.samples = get_count(object, "samples", path);
  const json& channels = member(object, "channels", path);
  const std::string cpath = join(path, "channels");
  for (int c = 0; c < 3; ++c) {
    const json& channel = member(channels, kChannelNames[c], cpath);
    const std::string chpath = join(cpath, kChannelNames[c]);
    q.channels[c].rel_rms_cos = get_number(channel, "rel_rms_cos", chpath);
    q.channels[c].log_rms = get_number(channel, "log_rms", chpath);
    // Absent in documents written before the log ratio was reported.
    q.channels[c].log_ratio_rms = get_number_or(channel, "log_ratio_rms", chpath, 0.0);
  }
  q.rel_rms_cos = get_number(object, "rel_rms_cos", path);
  q.log_rms = get_number(object, "log_rms", path);
  const std::string wpath = join(path, "worst_region");
  const json& w = member(object, "worst_region", path);
  read_cell_bounds(w, wpath, q.worst_region);
  q.worst_region.share = get_share(w, wpath);
  q.worst_region.rel_rms_cos = get_number(w, "rel_rms_cos", wpath);
  q.worst_region.samples = get_count(w, "samples", wpath);
  q.log_ratio_rms = get_number_or(object, "log_ratio_rms", path, 0.0);
  if (object.contains("worst_log_region")) {
    const std::string lpath = join(path, "worst_log_region");
    const json& l = member(object, "worst_log_region", path);
    read_cell_bounds(l, lpath, q.worst_log_region);
    q.worst_log_region.share = get_share(l, lpath);
    q.worst_log_region.log_ratio_rms = get_number(l, "log_ratio_rms", lpath);
    q.worst_log_region.samples = get_count(l, "samples", lpath);
  }
  q.last_relative_change = get_number(object, "last_relative_change", path);
  q.still_moving = get_bool(object, "still_moving", path);
  return q;
}

const char* chart_name(SpotChart chart) { return chart == SpotChart::disk ? "disk" : "sphere"; }

SpotChart parse_chart(const json& object, const std::string& path) {
  if (!object.contains("chart")) return SpotChart::disk;  // written before the sphere chart
  const std::string name = get_string(object, "chart", path);
  if (name == "disk") return SpotChart::disk;
  if (name == "sphere") return SpotChart::sphere;
  fail(join(path, "chart"), "one of disk, sphere");
  return SpotChart::disk;
}

json response_trials_to_json(const std::vector<LogRatioStageReport::ResponseTrial>& trials) {
  json out = json::array();
  for (const auto& t : trials) {
    out.push_back({{"disk_sigma", t.disk_sigma}, {"holdout_log", t.holdout_log}, {"chart", chart_name(t.chart)}});
  }
  return out;
}

json distortion_trials_to_json(const std::vector<LogRatioStageReport::DistortionTrial>& trials) {
  json out = json::array();
  for (const auto& t : trials) out.push_back({{"distortion", t.distortion}, {"holdout_log", t.holdout_log}});
  return out;
}

/// The instrument's response of a document (identity when absent: documents written before it
/// existed, and fits that found none).
MeasuredResponse measured_response_from_json(const json& document) {
  MeasuredResponse response;
  if (!document.contains("measured_response")) return response;
  const json& r = member(document, "measured_response", "");
  if (!r.is_object()) fail("measured_response", "an object {disk_sigma, tilt_x, tilt_y}");
  response.disk_sigma = get_number(r, "disk_sigma", "measured_response");
  if (!(response.disk_sigma >= 0.0 && response.disk_sigma <= kMaxDiskSigma)) {
    fail("measured_response.disk_sigma", "a number in [0, 0.1] (projected-disk units)");
  }
  response.chart = parse_chart(r, "measured_response");
  // The tilt came with the spot; a document with only disk_sigma has none.
  for (const char* key : {"tilt_x", "tilt_y"}) {
    const double t = get_number_or(r, key, "measured_response", 0.0);
    if (!(std::abs(t) <= kMaxTilt)) fail(std::string("measured_response.") + key, "a number in [-0.02, 0.02]");
    (std::string(key) == "tilt_x" ? response.tilt_x : response.tilt_y) = t;
  }
  // The lens distortion came after the tilt; a document without it has none.
  response.distortion = get_number_or(r, "distortion", "measured_response", 0.0);
  if (!(std::abs(response.distortion) <= kMaxDistortion)) fail("measured_response.distortion", "a number in [-0.1, 0.1]");
  return response;
}

json log_ratio_to_json(const LogRatioStageReport& r) {
  const DownWeightedSamples& d = r.down_weighted;
  return json{{"ran", r.ran},
              {"taken", r.taken},
              {"reason", r.reason},
              {"current_holdout_log", r.current_holdout_log},
              {"candidate_holdout_log", r.candidate_holdout_log},
              {"lambert_holdout_log", r.lambert_holdout_log},
              {"coated_holdout_log", r.coated_holdout_log},
              {"shadowed_holdout_log", r.shadowed_holdout_log},
              {"profile_holdout_log", r.profile_holdout_log},
              {"body", to_string(r.body)},
              {"response_trials", response_trials_to_json(r.response_trials)},
              {"tilt_holdout_log", r.tilt_holdout_log},
              {"distortion_trials", distortion_trials_to_json(r.distortion_trials)},
              {"distortion_holdout_log", r.distortion_holdout_log},
              {"neutral_amplitude", r.neutral_amplitude},
              {"neutral_screen_log", r.neutral_screen_log},
              {"coloured_screen_log", r.coloured_screen_log},
              {"converged", r.converged},
              {"down_weighted",
               {{"values", d.values},
                {"compared", d.compared},
                {"per_channel", {{"r", d.per_channel[0]}, {"g", d.per_channel[1]}, {"b", d.per_channel[2]}}},
                {"threshold", d.threshold},
                {"theta_i_min_deg", d.theta_i_min_deg},
                {"theta_i_max_deg", d.theta_i_max_deg},
                {"theta_o_min_deg", d.theta_o_min_deg},
                {"theta_o_max_deg", d.theta_o_max_deg},
                {"in_region", d.in_region}}}};
}

/// Calls `read` on each object of the array object[key] (absent: none), with its path; a value
/// of another kind fails naming it and `shape` (the objects' members).
template <class Read>
void for_each_trial(const json& object, const char* key, const std::string& path, const char* shape, Read read) {
  if (!object.contains(key)) return;
  const json& trials = member(object, key, path);
  const std::string tpath = join(path, key);
  if (!trials.is_array()) fail(tpath, std::string("an array of ") + shape);
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const std::string ipath = tpath + "[" + std::to_string(i) + "]";
    if (!trials[i].is_object()) fail(ipath, std::string("an object ") + shape);
    read(trials[i], ipath);
  }
}

LogRatioStageReport log_ratio_from_json(const json& object, const std::string& path) {
  if (!object.is_object()) fail(path, "an object");
  LogRatioStageReport r;
  r.ran = get_bool(object, "ran", path);
  r.taken = get_bool(object, "taken", path);
  r.reason = get_string(object, "reason", path);
  r.current_holdout_log = get_number(object, "current_holdout_log", path);
  r.candidate_holdout_log = get_number(object, "candidate_holdout_log", path);
  r.lambert_holdout_log = get_number(object, "lambert_holdout_log", path);
  r.coated_holdout_log = get_number(object, "coated_holdout_log", path);
  r.profile_holdout_log = get_number_or(object, "profile_holdout_log", path, 0.0);
  r.shadowed_holdout_log = get_number_or(object, "shadowed_holdout_log", path, 0.0);
  const std::string body = get_string(object, "body", path);
  if (body != "lambert" && body != "coated" && body != "shadowed")
    fail(join(path, "body"), "one of lambert, coated, shadowed");
  r.body = parse_body_kind(body);
  r.converged = get_bool(object, "converged", path);
  r.tilt_holdout_log = get_number_or(object, "tilt_holdout_log", path, 0.0);
  r.distortion_holdout_log = get_number_or(object, "distortion_holdout_log", path, 0.0);
  // Documents written before the lens distortion have no trials.
  for_each_trial(object, "distortion_trials", path, "{distortion, holdout_log}",
                 [&](const json& trial, const std::string& ipath) {
                   r.distortion_trials.push_back(
                       {get_number(trial, "distortion", ipath), get_number(trial, "holdout_log", ipath)});
                 });
  // Documents written before the amplitude's colour was chosen: F(0) per channel.
  r.neutral_amplitude = object.contains("neutral_amplitude") ? get_bool(object, "neutral_amplitude", path) : false;
  r.neutral_screen_log = get_number_or(object, "neutral_screen_log", path, 0.0);
  r.coloured_screen_log = get_number_or(object, "coloured_screen_log", path, 0.0);
  // Documents written before the measured response have no trials.
  for_each_trial(object, "response_trials", path, "{disk_sigma, holdout_log}",
                 [&](const json& trial, const std::string& ipath) {
                   r.response_trials.push_back({get_number(trial, "disk_sigma", ipath),
                                                get_number(trial, "holdout_log", ipath), parse_chart(trial, ipath)});
                 });
  const std::string dpath = join(path, "down_weighted");
  const json& d = member(object, "down_weighted", path);
  r.down_weighted.values = get_count(d, "values", dpath);
  r.down_weighted.compared = get_count(d, "compared", dpath);
  const json& per = member(d, "per_channel", dpath);
  for (int c = 0; c < 3; ++c) r.down_weighted.per_channel[c] = get_count(per, kChannelNames[c], join(dpath, "per_channel"));
  r.down_weighted.threshold = get_number(d, "threshold", dpath);
  read_cell_bounds(d, dpath, r.down_weighted);
  r.down_weighted.in_region = get_count(d, "in_region", dpath);
  return r;
}

json verdict_to_json(const QualityVerdict& v) {
  return json{{"measured_floor", v.measured_floor},
              {"diffuse_lost", v.diffuse_lost},
              {"max_amplitude", v.max_amplitude},
              {"amplitude_above_one", v.amplitude_above_one},
              {"misses_rows", v.misses_rows},
              {"highlight_missed", v.highlight_missed},
              {"highlight_tinted", v.highlight_tinted},
              {"highlight",
               {{"samples", v.highlight.samples},
                {"median_log_ratio", v.highlight.median_log_ratio},
                {"channel_median_log_ratio", v.highlight.channel_median_log_ratio},
                {"channel_peak_width_deg", v.highlight.channel_peak_width_deg},
                {"rms_log_ratio", v.highlight.rms_log_ratio},
                {"threshold", v.highlight.threshold},
                {"theta_i_min_deg", v.highlight.theta_i_min_deg},
                {"theta_i_max_deg", v.highlight.theta_i_max_deg}}},
              {"dark",
               {{"samples", v.dark.samples},
                {"share", v.dark.share},
                {"log_ratio_rms_without", v.dark.log_ratio_rms_without},
                {"max_measured", v.dark.max_measured},
                {"predicted_min", v.dark.predicted_min},
                {"predicted_max", v.dark.predicted_max},
                {"theta_i_min_deg", v.dark.theta_i_min_deg},
                {"theta_i_max_deg", v.dark.theta_i_max_deg},
                {"theta_o_min_deg", v.dark.theta_o_min_deg},
                {"theta_o_max_deg", v.dark.theta_o_max_deg}}},
              {"line", v.line}};
}

QualityVerdict verdict_from_json(const json& object, const std::string& path) {
  if (!object.is_object()) fail(path, "an object");
  QualityVerdict v;
  v.measured_floor = get_rgb(object, "measured_floor", path);
  v.diffuse_lost = get_bool(object, "diffuse_lost", path);
  v.max_amplitude = get_number(object, "max_amplitude", path);
  v.amplitude_above_one = get_bool(object, "amplitude_above_one", path);
  v.misses_rows = get_bool(object, "misses_rows", path);
  // The highlight check was added later: older documents have neither field.
  v.highlight_missed = get_bool_or(object, "highlight_missed", path, false);
  // The highlight's colour, later still.
  v.highlight_tinted = get_bool_or(object, "highlight_tinted", path, false);
  if (object.contains("highlight")) {
    const std::string hpath = join(path, "highlight");
    const json& h = member(object, "highlight", path);
    v.highlight.samples = get_count(h, "samples", hpath);
    v.highlight.median_log_ratio = get_number(h, "median_log_ratio", hpath);
    if (h.contains("channel_median_log_ratio")) {
      v.highlight.channel_median_log_ratio = get_rgb(h, "channel_median_log_ratio", hpath);
    }
    if (h.contains("channel_peak_width_deg")) {
      v.highlight.channel_peak_width_deg = get_rgb(h, "channel_peak_width_deg", hpath);
    }
    v.highlight.rms_log_ratio = get_number(h, "rms_log_ratio", hpath);
    v.highlight.threshold = get_number(h, "threshold", hpath);
    v.highlight.theta_i_min_deg = get_number(h, "theta_i_min_deg", hpath);
    v.highlight.theta_i_max_deg = get_number(h, "theta_i_max_deg", hpath);
  }
  // The dark samples, later still.
  if (object.contains("dark")) {
    const std::string kpath = join(path, "dark");
    const json& k = member(object, "dark", path);
    DarkSamples& d = v.dark;
    d.samples = get_count(k, "samples", kpath);
    d.share = get_number(k, "share", kpath);
    if (!(d.share >= 0.0 && d.share <= 1.0)) fail(join(kpath, "share"), "a number in [0, 1]");
    d.log_ratio_rms_without = get_number(k, "log_ratio_rms_without", kpath);
    d.max_measured = get_number(k, "max_measured", kpath);
    d.predicted_min = get_number(k, "predicted_min", kpath);
    d.predicted_max = get_number(k, "predicted_max", kpath);
    d.theta_i_min_deg = get_number(k, "theta_i_min_deg", kpath);
    d.theta_i_max_deg = get_number(k, "theta_i_max_deg", kpath);
    d.theta_o_min_deg = get_number(k, "theta_o_min_deg", kpath);
    d.theta_o_max_deg = get_number(k, "theta_o_max_deg", kpath);
  }
  v.line = get_string(object, "line", path);
  return v;
}

json mixture_to_json(const MixtureParameters& m) {
  return json{{"weights", m.weights}, {"offset", m.offset}, {"spacing", m.spacing},
              {"period", m.period}};
}

MixtureParameters mixture_from_json(const json& object, const std::string& path) {
  MixtureParameters m;
  m.weights = get_numbers(object, "weights", path);
  if (m.weights.empty()) fail(join(path, "weights"), "a non-empty array");
  for (std::size_t i = 0; i < m.weights.size(); ++i) {
    if (m.weights[i] < 0.0) fail(join(path, "weights") + "[" + std::to_string(i) + "]", "a number >= 0");
  }
  m.offset = get_number(object, "offset", path);
  m.spacing = get_number(object, "spacing", path);
  if (m.spacing <= 0.0) fail(join(path, "spacing"), "a number > 0");
  m.period = get_number(object, "period", path);
  if (m.period < 0.0) fail(join(path, "period"), "a number >= 0");
  return m;
}

/// Wraps an option-parsing exception into a FormatError naming the JSON field.
template <typename F>
auto as_field(const std::string& field, F&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const InvalidArgument& e) {
    throw FormatError("fit.json: field '" + field + "': " + e.what());
  }
}

}  // namespace

const char* const* fit_option_keys() { return option_keys(); }

FitOptions fit_options_from_strings(const std::map<std::string, std::string>& values) {
  FitOptions o;
  for (const auto& [key, text] : values) {
    const FitOptionRow* row = find_fit_option(key);
    if (!row) throw InvalidArgument("unknown fit option '" + key + "' (accepted: " + accepted_keys() + ")");
    row->set(o, text);
  }
  o.validate();
  return o;
}

std::map<std::string, std::string> fit_options_to_strings(const FitOptions& o) {
  std::map<std::string, std::string> out;
  for (const FitOptionRow& row : fit_option_table()) out[row.key] = row.text(o);
  return out;
}

json fit_options_to_json(const FitOptions& o) {
  json out = json::object();
  for (const FitOptionRow& row : fit_option_table()) {
    const std::string text = row.text(o);
    switch (row.kind) {
      case FitOptionKind::text: out[row.key] = text; break;
      case FitOptionKind::integer: out[row.key] = std::stoll(text); break;
      case FitOptionKind::number: out[row.key] = std::stod(text); break;
      case FitOptionKind::boolean: out[row.key] = text == "true"; break;
    }
  }
  return out;
}

FitOptions fit_options_from_json(const json& object) {
  const std::string path = "options";
  if (!object.is_object()) fail(path, "an object");
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (!find_fit_option(it.key())) fail(path + "." + it.key(), "no such option (accepted: " + accepted_keys() + ")");
  }
  FitOptions o;
  for (const FitOptionRow& row : fit_option_table()) {
    const std::string field = path + "." + row.key;
    std::string text;
    if (!object.contains(row.key) && row.absent_in_older_documents) {
      text = *row.absent_in_older_documents;  // written before the option existed
    } else {
      switch (row.kind) {
        case FitOptionKind::text: text = get_string(object, row.key, path); break;
        case FitOptionKind::integer: text = std::to_string(get_integer(object, row.key, path)); break;
        case FitOptionKind::number: {
          std::ostringstream number;
          number.precision(17);
          number << get_number(object, row.key, path);
          text = number.str();
          break;
        }
        case FitOptionKind::boolean: text = get_bool(object, row.key, path) ? "true" : "false"; break;
      }
    }
    as_field(field, [&] {
      row.set(o, text);
      return 0;
    });
  }
  as_field(path, [&] {
    o.validate();
    return 0;
  });
  return o;
}

json fit_result_to_json(const FitResult& result) {
  json lobes = json::array();
  for (const DensityParameters& lobe : result.parameters.lobes) {
    lobes.push_back(json{{"form", to_string(lobe.form)},
                         {"rho_s", lobe.rho_s},
                         {"phi0", lobe.phi0},
                         {"alpha_x", lobe.alpha_x},
                         {"alpha_y", lobe.alpha_y},
                         {"profile", to_string(lobe.profile)},
                         {"profile_beta", lobe.profile_beta},
                         {"profile_nu", lobe.profile_nu},
                         {"u", mixture_to_json(lobe.u)},
                         {"v", mixture_to_json(lobe.v)}});
  }
  const FitDiagnostics& d = result.diagnostics;
  json timings = json::object();
  for (const auto& [stage, seconds] : d.timings_seconds) timings[stage] = seconds;
  return json{
      {"schema", kFitSchema},
      {"parameters",
       {{"rho_d", result.parameters.rho_d},
        {"fresnel_r0", result.parameters.fresnel_r0},
        {"fresnel_rise", result.parameters.fresnel_rise},
        {"fresnel_exponent", result.parameters.fresnel_exponent},
        {"body", {{"kind", to_string(result.parameters.body.kind)}, {"grazing", result.parameters.body.grazing}}},
        {"lobes", lobes}}},
      {"measured_response",
       {{"disk_sigma", result.parameters.response.disk_sigma},
        {"chart", chart_name(result.parameters.response.chart)},
        {"tilt_x", result.parameters.response.tilt_x},
        {"tilt_y", result.parameters.response.tilt_y},
        {"distortion", result.parameters.response.distortion}}},
      {"options", fit_options_to_json(result.options)},
      {"diagnostics",
       {{"status", to_string(d.status)},
        {"reason", d.reason},
        {"outer_iterations", d.outer_iterations},
        {"inner_iterations", d.inner_iterations},
        {"objective_trace", d.objective_trace},
        {"timings_seconds", timings},
        {"notes", d.notes},
        {"observed_samples", d.observed_samples},
        {"missing_samples", d.missing_samples},
        {"isotropic", d.isotropic},
        {"isotropy_reason", d.isotropy_reason},
        {"profile_reason", d.profile_reason},
        {"tail_reason", d.tail_reason},
        {"amplitude_reason", d.amplitude_reason},
        {"amplitude_exceeds_bound", d.amplitude_exceeds_bound},
        {"noise", noise_to_json(d.noise)},
        {"quality", quality_to_json(d.quality)},
        {"log_ratio", log_ratio_to_json(d.log_ratio)},
        {"verdict", verdict_to_json(d.verdict)}}}};
}

FitResult fit_result_from_json(const json& document) {
  if (!document.is_object()) fail("(document)", "a JSON object");
  const std::string schema = get_string(document, "schema", "");
  if (schema != kFitSchema) fail("schema", std::string("\"") + kFitSchema + "\", got \"" + schema + "\"");
  FitResult result;
  const json& parameters = member(document, "parameters", "");
  result.parameters.rho_d = get_rgb(parameters, "rho_d", "parameters");
  result.parameters.fresnel_r0 = get_rgb(parameters, "fresnel_r0", "parameters");
  // Documents written before the fitted amplitude hold R_s only: Schlick's form, rise 1 - R_s.
  if (parameters.contains("fresnel_rise")) {
    result.parameters.fresnel_rise = get_rgb(parameters, "fresnel_rise", "parameters");
  } else {
    result.parameters.set_schlick(result.parameters.fresnel_r0);
  }
  // Documents written before the linear rise have Schlick's exponent.
  if (parameters.contains("fresnel_exponent")) {
    const double n = get_number(parameters, "fresnel_exponent", "parameters");
    if (!(n >= kMinRiseExponent && n <= kMaxRiseExponent)) {
      fail("parameters.fresnel_exponent", "a number in [0.5, 10] (the rise (1 - k1.h)^n)");
    }
    result.parameters.fresnel_exponent = n;
  }
  // Documents written before the body reflection existed have Lambert's.
  if (parameters.contains("body")) {
    const json& body = member(parameters, "body", "parameters");
    if (!body.is_object()) fail("parameters.body", "an object {kind, grazing}");
    result.parameters.body.kind =
        as_field("parameters.body.kind", [&] { return parse_body_kind(get_string(body, "kind", "parameters.body")); });
    result.parameters.body.grazing = get_number(body, "grazing", "parameters.body");
    if (!(result.parameters.body.grazing >= 0.0 && result.parameters.body.grazing <= 1.0)) {
      fail("parameters.body.grazing", "a number in [0, 1]");
    }
  }
  result.parameters.response = measured_response_from_json(document);
  const json& lobes = member(parameters, "lobes", "parameters");
  if (!lobes.is_array() || (lobes.size() != 1 && lobes.size() != 3)) {
    fail("parameters.lobes", "an array of 1 or 3 lobes");
  }
  for (std::size_t i = 0; i < lobes.size(); ++i) {
    const std::string path = "parameters.lobes[" + std::to_string(i) + "]";
    if (!lobes[i].is_object()) fail(path, "an object");
    DensityParameters lobe;
    lobe.form = as_field(path + ".form", [&] { return parse_enum<DensityForm>(get_string(lobes[i], "form", path)); });
    lobe.rho_s = get_number(lobes[i], "rho_s", path);
    if (lobe.rho_s < 0.0) fail(path + ".rho_s", "a number >= 0");
    lobe.phi0 = get_number(lobes[i], "phi0", path);
    lobe.alpha_x = get_number_or(lobes[i], "alpha_x", path, 1.0);
    lobe.alpha_y = get_number_or(lobes[i], "alpha_y", path, 1.0);
    if (lobe.alpha_x <= 0.0) fail(path + ".alpha_x", "a number > 0");
    if (lobe.alpha_y <= 0.0) fail(path + ".alpha_y", "a number > 0");
    // Absent before the closed-form profile existed (every lobe was a mixture).
    if (lobes[i].contains("profile")) {
      lobe.profile = as_field(path + ".profile", [&] { return parse_enum<ProfileShape>(get_string(lobes[i], "profile", path)); });
    }
    lobe.profile_beta = get_number_or(lobes[i], "profile_beta", path, 1.0);
    lobe.profile_nu = get_number_or(lobes[i], "profile_nu", path, 1.0);
    if (!(lobe.profile_beta > 0.0)) fail(path + ".profile_beta", "a number > 0");
    if (!(lobe.profile_nu > 0.0)) fail(path + ".profile_nu", "a number > 0");
    lobe.u = mixture_from_json(member(lobes[i], "u", path), path + ".u");
    lobe.v = mixture_from_json(member(lobes[i], "v", path), path + ".v");
    result.parameters.lobes.push_back(lobe);
  }
  result.options = fit_options_from_json(member(document, "options", ""));
  const json& diag = member(document, "diagnostics", "");
  const std::string dpath = "diagnostics";
  const std::string status = get_string(diag, "status", dpath);
  if (status == "converged") result.diagnostics.status = FitStatus::converged;
  else if (status == "iteration_cap") result.diagnostics.status = FitStatus::iteration_cap;
  else if (status == "failed") result.diagnostics.status = FitStatus::failed;
  else fail(dpath + ".status", "one of converged, iteration_cap, failed");
  result.diagnostics.reason = get_string(diag, "reason", dpath);
  result.diagnostics.outer_iterations = static_cast<int>(get_integer(diag, "outer_iterations", dpath));
  result.diagnostics.inner_iterations = static_cast<int>(get_integer(diag, "inner_iterations", dpath));
  result.diagnostics.objective_trace = get_numbers(diag, "objective_trace", dpath);
  const json& timings = member(diag, "timings_seconds", dpath);
  if (!timings.is_object()) fail(dpath + ".timings_seconds", "an object of numbers");
  for (auto it = timings.begin(); it != timings.end(); ++it) {
    if (!it.value().is_number()) fail(dpath + ".timings_seconds." + it.key(), "a number");
    result.diagnostics.timings_seconds[it.key()] = it.value().get<double>();
  }
  const json& notes = member(diag, "notes", dpath);
  if (!notes.is_array()) fail(dpath + ".notes", "an array of strings");
  for (std::size_t i = 0; i < notes.size(); ++i) {
    if (!notes[i].is_string()) fail(dpath + ".notes[" + std::to_string(i) + "]", "a string");
    result.diagnostics.notes.push_back(notes[i].get<std::string>());
  }
  const long long observed = get_integer(diag, "observed_samples", dpath);
  const long long missing = get_integer(diag, "missing_samples", dpath);
  if (observed < 0) fail(dpath + ".observed_samples", "an integer >= 0");
  if (missing < 0) fail(dpath + ".missing_samples", "an integer >= 0");
  result.diagnostics.observed_samples = static_cast<std::size_t>(observed);
  result.diagnostics.missing_samples = static_cast<std::size_t>(missing);
  // Fields added after the first layout: absent in results stored by older versions.
  result.diagnostics.isotropic = get_bool_or(diag, "isotropic", dpath, false);
  result.diagnostics.isotropy_reason = get_string_or(diag, "isotropy_reason", dpath, "");
  result.diagnostics.profile_reason = get_string_or(diag, "profile_reason", dpath, "");
  result.diagnostics.tail_reason = get_string_or(diag, "tail_reason", dpath, "");
  result.diagnostics.amplitude_reason = get_string_or(diag, "amplitude_reason", dpath, "");
  result.diagnostics.amplitude_exceeds_bound =
      get_bool_or(diag, "amplitude_exceeds_bound", dpath, false);
  if (diag.contains("noise")) result.diagnostics.noise = noise_from_json(diag.at("noise"), dpath + ".noise");
  if (diag.contains("quality")) {
    result.diagnostics.quality = quality_from_json(diag.at("quality"), dpath + ".quality");
  }
  if (diag.contains("log_ratio")) {
    result.diagnostics.log_ratio = log_ratio_from_json(diag.at("log_ratio"), dpath + ".log_ratio");
    result.diagnostics.log_ratio.response = result.parameters.response;
  }
  if (diag.contains("verdict")) {
    result.diagnostics.verdict = verdict_from_json(diag.at("verdict"), dpath + ".verdict");
  }
  return result;
}

FitResult read_fit_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw FormatError(path + ": not valid JSON at byte " + std::to_string(e.byte) + "");
  }
  try {
    return fit_result_from_json(document);
  } catch (const FormatError& e) {
    throw FormatError(path + ": " + e.what());
  }
}

void write_fit_file(const FitResult& result, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
  out << fit_result_to_json(result).dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
}

}  // namespace brdfmap
