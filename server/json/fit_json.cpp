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
#include "math/conventions.h"
#include "math/errors.h"

namespace brdfmap {

namespace {

using nlohmann::json;

constexpr const char* kOptionKeys[] = {"quality",
                                       "M",
                                       "N",
                                       "missing",
                                       "prior_weight",
                                       "rs",
                                       "density",
                                       "amplitude",
                                       "isotropy",
                                       "profile",
                                       "phi_period",
                                       "per_channel",
                                       "printed_appendix_update",
                                       "theta_bins",
                                       "phi_bins",
                                       "max_outer_iterations",
                                       "max_inner_iterations",
                                       "tolerance",
                                       nullptr};

std::string accepted_keys() {
  std::string list;
  for (const char* const* k = kOptionKeys; *k; ++k) {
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

constexpr const char* kChannelNames[] = {"r", "g", "b"};

json quality_to_json(const FitQuality& q) {
  json channels = json::object();
  for (int c = 0; c < 3; ++c) {
    channels[kChannelNames[c]] = json{{"rel_rms_cos", q.channels[c].rel_rms_cos},
                                      {"log_rms", q.channels[c].log_rms}};
  }
  const ResidualRegion& w = q.worst_region;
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
              {"last_relative_change", q.last_relative_change},
              {"still_moving", q.still_moving}};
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
  }
  q.rel_rms_cos = get_number(object, "rel_rms_cos", path);
  q.log_rms = get_number(object, "log_rms", path);
  const std::string wpath = join(path, "worst_region");
  const json& w = member(object, "worst_region", path);
  q.worst_region.theta_i_min_deg = get_number(w, "theta_i_min_deg", wpath);
  q.worst_region.theta_i_max_deg = get_number(w, "theta_i_max_deg", wpath);
  q.worst_region.theta_o_min_deg = get_number(w, "theta_o_min_deg", wpath);
  q.worst_region.theta_o_max_deg = get_number(w, "theta_o_max_deg", wpath);
  q.worst_region.share = get_number(w, "share", wpath);
  if (q.worst_region.share < 0.0 || q.worst_region.share > 1.0 + 1e-9) {
    fail(join(wpath, "share"), "a number in [0, 1]");
  }
  q.worst_region.rel_rms_cos = get_number(w, "rel_rms_cos", wpath);
  q.worst_region.samples = get_count(w, "samples", wpath);
  q.last_relative_change = get_number(object, "last_relative_change", path);
  q.still_moving = get_bool(object, "still_moving", path);
  return q;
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

bool parse_bool_text(const std::string& key, const std::string& text) {
  if (text == "true" || text == "1" || text == "yes" || text == "on") return true;
  if (text == "false" || text == "0" || text == "no" || text == "off") return false;
  throw InvalidArgument("fit option '" + key + "': expected true or false, got '" + text + "'");
}

double parse_double_text(const std::string& key, const std::string& text) {
  const std::optional<double> value = parse_real(text);
  if (!value) {
    throw InvalidArgument("fit option '" + key + "': expected a number, got '" + text + "'");
  }
  return *value;
}

int parse_int_text(const std::string& key, const std::string& text) {
  const std::optional<int> value = parse_integer(text);
  if (!value) {
    throw InvalidArgument("fit option '" + key + "': expected an integer, got '" + text + "'");
  }
  return *value;
}

std::string number_text(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

}  // namespace

const char* const* fit_option_keys() { return kOptionKeys; }

FitOptions fit_options_from_strings(const std::map<std::string, std::string>& values) {
  FitOptions o;
  for (const auto& [key, text] : values) {
    if (key == "quality") o.quality = parse_quality(text);
    else if (key == "M") o.m_components = parse_int_text(key, text);
    else if (key == "N") o.n_components = parse_int_text(key, text);
    else if (key == "missing") o.missing_mode = parse_missing_mode(text);
    else if (key == "prior_weight") o.prior_weight = parse_double_text(key, text);
    else if (key == "rs") o.fresnel_range = parse_fresnel_range(text);
    else if (key == "density") o.density_form = parse_density_form(text);
    else if (key == "amplitude") o.amplitude = parse_amplitude_mode(text);
    else if (key == "isotropy") o.isotropy = parse_isotropy(text);
    else if (key == "profile") o.profile = parse_profile_mode(text);
    else if (key == "phi_period") o.phi_period = degrees_to_radians(parse_double_text(key, text));
    else if (key == "per_channel") o.per_channel_lobe = parse_bool_text(key, text);
    else if (key == "printed_appendix_update") o.printed_appendix_update = parse_bool_text(key, text);
    else if (key == "theta_bins") o.theta_bins = parse_int_text(key, text);
    else if (key == "phi_bins") o.phi_bins = parse_int_text(key, text);
    else if (key == "max_outer_iterations") o.max_outer_iterations = parse_int_text(key, text);
    else if (key == "max_inner_iterations") o.max_inner_iterations = parse_int_text(key, text);
    else if (key == "tolerance") o.tolerance = parse_double_text(key, text);
    else throw InvalidArgument("unknown fit option '" + key + "' (accepted: " + accepted_keys() + ")");
  }
  o.validate();
  return o;
}

std::map<std::string, std::string> fit_options_to_strings(const FitOptions& o) {
  return {{"quality", to_string(o.quality)},
          {"M", std::to_string(o.m_components)},
          {"N", std::to_string(o.n_components)},
          {"missing", to_string(o.missing_mode)},
          {"prior_weight", number_text(o.prior_weight)},
          {"rs", to_string(o.fresnel_range)},
          {"density", to_string(o.density_form)},
          {"amplitude", to_string(o.amplitude)},
          {"isotropy", to_string(o.isotropy)},
          {"profile", to_string(o.profile)},
          {"phi_period", number_text(radians_to_degrees(o.phi_period))},
          {"per_channel", o.per_channel_lobe ? "true" : "false"},
          {"printed_appendix_update", o.printed_appendix_update ? "true" : "false"},
          {"theta_bins", std::to_string(o.theta_bins)},
          {"phi_bins", std::to_string(o.phi_bins)},
          {"max_outer_iterations", std::to_string(o.max_outer_iterations)},
          {"max_inner_iterations", std::to_string(o.max_inner_iterations)},
          {"tolerance", number_text(o.tolerance)}};
}

json fit_options_to_json(const FitOptions& o) {
  return json{{"quality", to_string(o.quality)},
              {"M", o.m_components},
              {"N", o.n_components},
              {"missing", to_string(o.missing_mode)},
              {"prior_weight", o.prior_weight},
              {"rs", to_string(o.fresnel_range)},
              {"density", to_string(o.density_form)},
              {"amplitude", to_string(o.amplitude)},
              {"isotropy", to_string(o.isotropy)},
              {"profile", to_string(o.profile)},
              {"phi_period", radians_to_degrees(o.phi_period)},
              {"per_channel", o.per_channel_lobe},
              {"printed_appendix_update", o.printed_appendix_update},
              {"theta_bins", o.theta_bins},
              {"phi_bins", o.phi_bins},
              {"max_outer_iterations", o.max_outer_iterations},
              {"max_inner_iterations", o.max_inner_iterations},
              {"tolerance", o.tolerance}};
}

FitOptions fit_options_from_json(const json& object) {
  const std::string path = "options";
  if (!object.is_object()) fail(path, "an object");
  for (auto it = object.begin(); it != object.end(); ++it) {
    bool known = false;
    for (const char* const* k = kOptionKeys; *k; ++k) known = known || it.key() == *k;
    if (!known) fail(path + "." + it.key(), "no such option (accepted: " + accepted_keys() + ")");
  }
  FitOptions o;
  o.quality = as_field(path + ".quality", [&] { return parse_quality(get_string(object, "quality", path)); });
  o.m_components = static_cast<int>(get_integer(object, "M", path));
  o.n_components = static_cast<int>(get_integer(object, "N", path));
  o.missing_mode = as_field(path + ".missing", [&] { return parse_missing_mode(get_string(object, "missing", path)); });
  o.prior_weight = get_number(object, "prior_weight", path);
  o.fresnel_range = as_field(path + ".rs", [&] { return parse_fresnel_range(get_string(object, "rs", path)); });
  o.density_form = as_field(path + ".density", [&] { return parse_density_form(get_string(object, "density", path)); });
  // Absent from documents written before the amplitude and isotropy options existed: those
  // versions fitted Schlick's amplitude and always fitted the density's azimuthal shape.
  o.amplitude = object.contains("amplitude")
                    ? as_field(path + ".amplitude", [&] { return parse_amplitude_mode(get_string(object, "amplitude", path)); })
                    : AmplitudeMode::schlick;
  o.isotropy = object.contains("isotropy")
                   ? as_field(path + ".isotropy", [&] { return parse_isotropy(get_string(object, "isotropy", path)); })
                   : Isotropy::anisotropic;
  // Absent before the closed-form profile existed: those versions fitted the mixture.
  o.profile = object.contains("profile")
                  ? as_field(path + ".profile", [&] { return parse_profile_mode(get_string(object, "profile", path)); })
                  : ProfileMode::mixture;
  o.phi_period = degrees_to_radians(get_number(object, "phi_period", path));
  o.per_channel_lobe = get_bool(object, "per_channel", path);
  o.printed_appendix_update = get_bool(object, "printed_appendix_update", path);
  o.theta_bins = static_cast<int>(get_integer(object, "theta_bins", path));
  o.phi_bins = static_cast<int>(get_integer(object, "phi_bins", path));
  o.max_outer_iterations = static_cast<int>(get_integer(object, "max_outer_iterations", path));
  o.max_inner_iterations = static_cast<int>(get_integer(object, "max_inner_iterations", path));
  o.tolerance = get_number(object, "tolerance", path);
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
        {"lobes", lobes}}},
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
        {"amplitude_reason", d.amplitude_reason},
        {"amplitude_exceeds_bound", d.amplitude_exceeds_bound},
        {"quality", quality_to_json(d.quality)}}}};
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
  const json& lobes = member(parameters, "lobes", "parameters");
  if (!lobes.is_array() || (lobes.size() != 1 && lobes.size() != 3)) {
    fail("parameters.lobes", "an array of 1 or 3 lobes");
  }
  for (std::size_t i = 0; i < lobes.size(); ++i) {
    const std::string path = "parameters.lobes[" + std::to_string(i) + "]";
    if (!lobes[i].is_object()) fail(path, "an object");
    DensityParameters lobe;
    lobe.form = as_field(path + ".form", [&] { return parse_density_form(get_string(lobes[i], "form", path)); });
    lobe.rho_s = get_number(lobes[i], "rho_s", path);
    if (lobe.rho_s < 0.0) fail(path + ".rho_s", "a number >= 0");
    lobe.phi0 = get_number(lobes[i], "phi0", path);
    lobe.alpha_x = get_number_or(lobes[i], "alpha_x", path, 1.0);
    lobe.alpha_y = get_number_or(lobes[i], "alpha_y", path, 1.0);
    if (lobe.alpha_x <= 0.0) fail(path + ".alpha_x", "a number > 0");
    if (lobe.alpha_y <= 0.0) fail(path + ".alpha_y", "a number > 0");
    // Absent before the closed-form profile existed (every lobe was a mixture).
    if (lobes[i].contains("profile")) {
      lobe.profile = as_field(path + ".profile", [&] { return parse_profile_shape(get_string(lobes[i], "profile", path)); });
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
  if (diag.contains("isotropy_reason")) {
    result.diagnostics.isotropy_reason = get_string(diag, "isotropy_reason", dpath);
  }
  if (diag.contains("profile_reason")) {
    result.diagnostics.profile_reason = get_string(diag, "profile_reason", dpath);
  }
  if (diag.contains("amplitude_reason")) {
    result.diagnostics.amplitude_reason = get_string(diag, "amplitude_reason", dpath);
  }
  result.diagnostics.amplitude_exceeds_bound =
      get_bool_or(diag, "amplitude_exceeds_bound", dpath, false);
  if (diag.contains("quality")) {
    result.diagnostics.quality = quality_from_json(diag.at("quality"), dpath + ".quality");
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
