// The one table of fit options (fit_option_table.h).
#include "fit/fit_option_table.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "formats/number_text.h"
#include "math/conventions.h"
#include "math/errors.h"

namespace brdfmap {

namespace {

[[noreturn]] void bad_value(const std::string& key, const std::string& expected, const std::string& text) {
  throw InvalidArgument("fit option '" + key + "': expected " + expected + ", got '" + text + "'");
}

bool parse_bool(const std::string& key, const std::string& text) {
  if (text == "true" || text == "1" || text == "yes" || text == "on") return true;
  if (text == "false" || text == "0" || text == "no" || text == "off") return false;
  bad_value(key, "true or false", text);
}

double parse_number(const std::string& key, const std::string& text) {
  const std::optional<double> value = parse_real(text);
  if (!value) bad_value(key, "a number", text);
  return *value;
}

int parse_int(const std::string& key, const std::string& text) {
  const std::optional<int> value = parse_integer(text);
  if (!value) bad_value(key, "an integer", text);
  return *value;
}

/// The text of a number that parses back to exactly `value`: plain decimals where they are
/// short (0.0003, 1000: what a user types), otherwise the shortest form ("1e-30").
std::string number(double value) {
  if (std::isfinite(value) && (value == 0.0 || (std::fabs(value) >= 1e-6 && std::fabs(value) < 1e15))) {
    for (int decimals = 0; decimals <= 17; ++decimals) {
      char buffer[64];
      std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
      const std::optional<double> back = parse_real(buffer);
      if (back && *back == value) return buffer;
    }
  }
  return format_shortest(value);
}

/// A bound of a range in the option's own kind ("256", "0.05").
std::string bound(FitOptionKind kind, double value) {
  return kind == FitOptionKind::integer ? std::to_string(static_cast<long long>(value)) : number(value);
}

FitOptionRow integer_row(const char* key, const char* flag, const char* metavar, const char* help,
                         int FitOptions::*field, FitOptionRange range) {
  FitOptionRow row{key, flag, metavar, FitOptionKind::integer, help, {}, {}, range, std::nullopt, {}, {}, {}};
  row.set = [key, field](FitOptions& o, const std::string& t) { o.*field = parse_int(key, t); };
  row.text = [field](const FitOptions& o) { return std::to_string(o.*field); };
  row.value = [field](const FitOptions& o) { return static_cast<double>(o.*field); };
  return row;
}

FitOptionRow number_row(const char* key, const char* flag, const char* metavar, const char* help,
                        double FitOptions::*field, FitOptionRange range) {
  FitOptionRow row{key, flag, metavar, FitOptionKind::number, help, {}, {}, range, std::nullopt, {}, {}, {}};
  row.set = [key, field](FitOptions& o, const std::string& t) { o.*field = parse_number(key, t); };
  row.text = [field](const FitOptions& o) { return number(o.*field); };
  row.value = [field](const FitOptions& o) { return o.*field; };
  return row;
}

FitOptionRow boolean_row(const char* key, const char* flag, const char* help, bool FitOptions::*field) {
  FitOptionRow row{key, flag, "", FitOptionKind::boolean, help, {}, {}, std::nullopt, std::nullopt, {}, {}, {}};
  row.set = [key, field](FitOptions& o, const std::string& t) { o.*field = parse_bool(key, t); };
  row.text = [field](const FitOptions& o) { return std::string(o.*field ? "true" : "false"); };
  return row;
}

/// An enumerated option: its values are the names of its enumeration (EnumNames, fit_options.h).
template <class Enum>
FitOptionRow text_row(const char* key, const char* flag, const char* metavar, const char* help,
                      Enum FitOptions::*field, std::map<std::string, std::string> notes,
                      std::optional<std::string> absent = std::nullopt) {
  FitOptionRow row{key, flag, metavar, FitOptionKind::text, help, enum_names<Enum>(), std::move(notes),
                   std::nullopt, std::move(absent), {}, {}, {}};
  row.set = [key, field](FitOptions& o, const std::string& t) {
    const std::optional<Enum> value = find_enum<Enum>(t);
    if (!value) bad_value(key, "one of " + enum_name_list<Enum>(), t);
    o.*field = *value;
  };
  row.text = [field](const FitOptions& o) { return std::string(to_string(o.*field)); };
  return row;
}

/// The ranges: a preset option accepts 0 (= the quality preset's value) besides its range.
constexpr FitOptionRange preset_range(double minimum, double maximum) {
  FitOptionRange range;
  range.minimum = minimum;
  range.maximum = maximum;
  range.zero_is_preset = true;
  return range;
}

std::vector<FitOptionRow> make_table() {
  std::vector<FitOptionRow> rows;
  rows.push_back(text_row("quality", "quality", "Q", "preset of M, N, the grid of d and the iteration caps",
                          &FitOptions::quality, {}));
  rows.push_back(integer_row("M", "M", "M", "M, the components of u", &FitOptions::m_components,
                             preset_range(1, 256)));
  rows.push_back(integer_row("N", "N", "N", "N, the components of v", &FitOptions::n_components, preset_range(1, 256)));
  rows.push_back(text_row("missing", "missing", "MODE", "how cells of d without samples are treated",
                          &FitOptions::missing_mode,
                          {{"prior", "the paper's: zeros, the Dirichlet prior fills the hole"},
                           {"em", "EM for incomplete data"},
                           {"both", "EM and the prior together"}}));
  FitOptionRange prior_weight_range;
  prior_weight_range.maximum = 1000.0;
  rows.push_back(number_row("prior_weight", "prior-weight", "W",
                            "w_u, the Dirichlet prior's strength relative to the data's mass",
                            &FitOptions::prior_weight, prior_weight_range));
  rows.push_back(text_row("rs", "rs", "RANGE", "candidates of R_s, the Fresnel reflectance (amplitude schlick)",
                          &FitOptions::fresnel_range,
                          {{"auto", "both"}}));
  rows.push_back(text_row("density", "density", "FORM", "microfacet density form", &FitOptions::density_form,
                          {{"separable", "the paper's"}}));
  // Documents written before the free amplitude, the isotropy decision and the closed-form
  // profile existed hold what those versions fitted.
  rows.push_back(text_row("amplitude", "amplitude", "MODE", "amplitude F = a + b (1 - k1.h)^n per channel",
                          &FitOptions::amplitude,
                          {{"free", "a >= 0, a + b >= 0"},
                           {"bounded", "also a + b <= 1"},
                           {"schlick", "b = 1 - a, the paper's"}},
                          std::string("schlick")));
  rows.push_back(text_row("rise_exponent", "rise-exponent", "N", "exponent n of the amplitude's rise (1 - k1.h)^n",
                          &FitOptions::rise_exponent,
                          {{"auto", "1 where the closed form fits clearly better with it, else 5"},
                           {"5", "Schlick's"},
                           {"1", "linear"}},
                          std::string("5")));
  rows.push_back(text_row("isotropy", "isotropy", "MODE", "whether the density may differ between azimuths",
                          &FitOptions::isotropy,
                          {{"auto", "from the data"},
                           {"isotropic", "rotation invariant, elliptical form only"},
                           {"anisotropic", "axes always fitted"}},
                          std::string("anisotropic")));
  rows.push_back(text_row("profile", "profile", "MODE", "the elliptical form's radial profile", &FitOptions::profile,
                          {{"auto", "the closed form; the mixture only where it fits clearly better"},
                           {"student-t", "the closed form"},
                           {"mixture", "the semi-parametric one"}},
                          std::string("mixture")));
  rows.push_back(text_row("tail_index", "tail-index", "MODE", "the closed-form profile's tail index nu",
                          &FitOptions::tail_index,
                          {{"auto", "GGX, nu = 1, unless the free nu fits clearly better"},
                           {"ggx", "GGX whenever the refinement is admissible"},
                           {"free", "nu as the closed form fitted it"}},
                          std::string("free")));
  rows.push_back(text_row("noise_weighting", "noise-weighting", "MODE", "the GGX refinement's weights on noisy samples",
                          &FitOptions::noise_weighting,
                          {{"auto", "refit over each sample's noise variance, estimated from the residuals"},
                           {"off", "cos^2 theta_i alone"}},
                          std::string("off")));
  rows.push_back(text_row("log_ratio_stage", "log-ratio-stage", "LOSS",
                          "the robust log-ratio stage (GGX, F <= 1, a body reflection), kept when it "
                          "predicts held-out rows more than 10 % better, and in place of a current model "
                          "that breaks a bound (F above 1, rho_d under a quarter of the measured floor, an "
                          "anisotropic lobe on a one-phi_i table) always or within 1.1-1.5x of its "
                          "held-out error",
                          &FitOptions::log_ratio_stage,
                          {{"soft-l1", "soft-l1 loss on the log ratio"},
                           {"huber", "Huber's loss"},
                           {"cauchy", "Cauchy's loss"},
                           {"squared", "plain least squares"},
                           {"off", "the stage is not run"}},
                          std::string("off")));
  rows.push_back(text_row("body", "body", "KIND", "the log-ratio stage's body reflection",
                          &FitOptions::body,
                          {{"auto", "lambert, coated or shadowed, whichever predicts held-out samples better"},
                           {"lambert", "rho_d / pi"},
                           {"coated", "rho_d / pi weighted by a coat's Fresnel transmission at both ends"},
                           {"shadowed", "rho_d / pi (1 - s (1 - cos theta_i) (1 - cos theta_o)): falls where both are grazing"}},
                          std::string("lambert")));
  rows.push_back(text_row("rise", "rise", "MODE",
                          "the log-ratio stage's amplitude F = F(0) + rise (1 - k1.h)^5 across the channels",
                          &FitOptions::rise,
                          {{"auto", "neutral unless F(0) per channel (with a shared rise) predicts held-out rows more than 3 % better"},
                           {"neutral", "one F for every channel, a dielectric's uncoloured highlight"},
                           {"shared", "one rise for every channel, as a coat's or a dielectric's (F(0) stays per channel)"},
                           {"per-channel", "F(0) and the rise per channel"}},
                          std::string("per-channel")));
  rows.push_back(text_row("instrument_artifacts", "instrument-artifacts", "MODE",
                          "a wavelength column that stays lobe-bright towards grazing while the others "
                          "fall (a goniometer's artifact, found from the values of fine scans)",
                          &FitOptions::instrument_artifacts,
                          {{"exclude", "its samples are left out of the fit and a note says where"},
                           {"keep", "fitted like every sample"}},
                          std::string("keep")));
  rows.push_back(text_row("measured_response", "measured-response", "MODE",
                          "the instrument's response, fitted with the material and kept apart from it: the "
                          "sample's tilt, the spot its peak was read through and the lens's distortion",
                          &FitOptions::measured_response,
                          {{"auto", "the tilt; the spot where the file names an instrument whose spot is known "
                                    "(a lens-imaging Mini-Diff: on the projected disk, and its lens's distortion "
                                    "from its calibration; a gonioreflectometer: a cone)"},
                           {"on", "the tilt, the spot on both charts and a lens's distortion, whatever the instrument"},
                           {"off", "the values are read as the material's"}},
                          std::string("off")));
  rows.push_back(text_row("lens", "lens", "MODE",
                          "how a lens-imaging instrument's recorded outgoing directions are read (its lens's "
                          "radial distortion, part of the measured response)",
                          &FitOptions::lens,
                          {{"auto", "a Mini-Diff's through its lens's calibration unless its rows ask for another "
                                    "distortion; other instruments' as recorded"},
                           {"fit", "through the distortion the rows choose, from none, whatever the instrument"},
                           {"recorded", "as recorded"}},
                          std::string("recorded")));
  FitOptionRange period_range;
  period_range.maximum = 360.0;
  period_range.minimum_excluded = true;
  period_range.divides_maximum = true;
  FitOptionRow period = number_row("phi_period", "phi-period", "DEG",
                                   "azimuth period of the separable form in degrees (180: half-turn symmetric)",
                                   &FitOptions::phi_period, period_range);
  period.set = [](FitOptions& o, const std::string& t) {
    o.phi_period = degrees_to_radians(parse_number("phi_period", t));
  };
  period.text = [](const FitOptions& o) { return number(radians_to_degrees(o.phi_period)); };
  period.value = [](const FitOptions& o) { return radians_to_degrees(o.phi_period); };
  rows.push_back(std::move(period));
  rows.push_back(boolean_row("per_channel", "per-channel", "one lobe shape per channel instead of a shared one",
                             &FitOptions::per_channel_lobe));
  rows.push_back(boolean_row("printed_appendix_update", "printed-appendix",
                             "reproduce the paper's printed M-step (comparisons only)",
                             &FitOptions::printed_appendix_update));
  rows.push_back(integer_row("theta_bins", "theta-bins", "N", "first-axis resolution of d", &FitOptions::theta_bins,
                             preset_range(8, 2048)));
  rows.push_back(integer_row("phi_bins", "phi-bins", "N", "second-axis resolution of d", &FitOptions::phi_bins,
                             preset_range(8, 2048)));
  rows.push_back(integer_row("max_outer_iterations", "max-outer", "N", "outer iteration cap",
                             &FitOptions::max_outer_iterations, preset_range(1, 1000)));
  rows.push_back(integer_row("max_inner_iterations", "max-inner", "N", "inner EM iteration cap per outer iteration",
                             &FitOptions::max_inner_iterations, preset_range(1, 100000)));
  FitOptionRange tolerance_range = preset_range(0.0, 1.0);
  tolerance_range.minimum_excluded = true;
  tolerance_range.maximum_excluded = true;
  FitOptionRow tolerance = number_row("tolerance", "tolerance", "T",
                                      "relative change of the predictions that stops the outer loop",
                                      &FitOptions::tolerance, tolerance_range);
  rows.push_back(std::move(tolerance));
  return rows;
}

bool in_range(const FitOptionRange& range, double value) {
  if (range.zero_is_preset && value == 0.0) return true;
  if (!std::isfinite(value)) return false;
  if (range.minimum_excluded ? !(value > range.minimum) : !(value >= range.minimum)) return false;
  if (range.maximum_excluded ? !(value < range.maximum) : !(value <= range.maximum)) return false;
  if (range.divides_maximum) {
    // Why the tolerance: a period typed in degrees need not divide the turn to the last bit.
    const double turns = range.maximum / value;
    if (!(std::fabs(turns - std::round(turns)) < 1e-6)) return false;
  }
  return true;
}

std::string range_words(FitOptionKind kind, const FitOptionRange& range) {
  std::string words = kind == FitOptionKind::integer ? "an integer in " : "a number in ";
  words += (range.minimum_excluded ? "(" : "[") + bound(kind, range.minimum) + ", " + bound(kind, range.maximum) +
           (range.maximum_excluded ? ")" : "]");
  if (range.divides_maximum) words += " that is " + bound(kind, range.maximum) + " / k for a whole k";
  if (range.zero_is_preset) words += ", or 0 = the quality preset";
  return words;
}

}  // namespace

std::string FitOptionRow::default_text() const { return text(FitOptions{}); }

const std::vector<FitOptionRow>& fit_option_table() {
  static const std::vector<FitOptionRow> table = make_table();
  return table;
}

const FitOptionRow* find_fit_option(const std::string& key) {
  for (const FitOptionRow& row : fit_option_table()) {
    if (key == row.key) return &row;
  }
  return nullptr;
}

void check_fit_option_range(const FitOptionRow& row, const FitOptions& options) {
  if (!row.range || in_range(*row.range, row.value(options))) return;
  throw InvalidArgument(std::string("fit option '") + row.key + "': expected " + range_words(row.kind, *row.range) +
                        ", got " + row.text(options));
}

std::string fit_option_values(const FitOptionRow& row) {
  if (row.range) return range_words(row.kind, *row.range);
  if (row.kind == FitOptionKind::boolean) return "true or false";
  std::string words;
  for (const std::string& name : row.names) {
    words += (words.empty() ? "one of " : ", ") + name;
    const auto note = row.notes.find(name);
    if (note != row.notes.end()) words += " (" + note->second + ")";
  }
  return words;
}

std::string fit_option_default(const FitOptionRow& row) {
  const std::string text = row.default_text();
  if (!row.range || !row.range->zero_is_preset || text != "0") return text;
  // The presets' values, as resolve_quality_preset fills them in.
  std::string presets;
  for (const std::string& quality : enum_names<Quality>()) {
    FitOptions options;
    options.quality = parse_enum<Quality>(quality);
    presets += (presets.empty() ? "" : ", ") + quality + " " + row.text(resolve_quality_preset(options));
  }
  return "0 = the quality preset (" + presets + ")";
}

std::string fit_option_help(const FitOptionRow& row) {
  // A boolean is a switch on the command line (given alone = true): its values go unsaid.
  const std::string values = row.kind == FitOptionKind::boolean ? "" : ": " + fit_option_values(row);
  return std::string(row.help) + values + "; default " + fit_option_default(row);
}

}  // namespace brdfmap
