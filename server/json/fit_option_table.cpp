// The one table of fit options (fit_option_table.h).
#include "json/fit_option_table.h"

#include <sstream>

#include "formats/number_text.h"
#include "math/conventions.h"
#include "math/errors.h"

namespace brdfmap {

namespace {

bool parse_bool(const std::string& key, const std::string& text) {
  if (text == "true" || text == "1" || text == "yes" || text == "on") return true;
  if (text == "false" || text == "0" || text == "no" || text == "off") return false;
  throw InvalidArgument("fit option '" + key + "': expected true or false, got '" + text + "'");
}

double parse_number(const std::string& key, const std::string& text) {
  const std::optional<double> value = parse_real(text);
  if (!value) throw InvalidArgument("fit option '" + key + "': expected a number, got '" + text + "'");
  return *value;
}

int parse_int(const std::string& key, const std::string& text) {
  const std::optional<int> value = parse_integer(text);
  if (!value) throw InvalidArgument("fit option '" + key + "': expected an integer, got '" + text + "'");
  return *value;
}

/// Round-trip text of a double (17 significant digits).
std::string number(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

template <class Field>
FitOptionRow integer_row(const char* key, const char* flag, const char* metavar, const char* help, Field field) {
  return {key, flag, metavar, FitOptionKind::integer, help,
          [key, field](FitOptions& o, const std::string& t) { o.*field = parse_int(key, t); },
          [field](const FitOptions& o) { return std::to_string(o.*field); }, std::nullopt};
}

template <class Field>
FitOptionRow number_row(const char* key, const char* flag, const char* metavar, const char* help, Field field) {
  return {key, flag, metavar, FitOptionKind::number, help,
          [key, field](FitOptions& o, const std::string& t) { o.*field = parse_number(key, t); },
          [field](const FitOptions& o) { return number(o.*field); }, std::nullopt};
}

template <class Field>
FitOptionRow boolean_row(const char* key, const char* flag, const char* help, Field field) {
  return {key, flag, "", FitOptionKind::boolean, help,
          [key, field](FitOptions& o, const std::string& t) { o.*field = parse_bool(key, t); },
          [field](const FitOptions& o) { return std::string(o.*field ? "true" : "false"); }, std::nullopt};
}

/// An enumerated option: parse / to_string of its enum (fit_options.h).
template <class Field, class Parse>
FitOptionRow text_row(const char* key, const char* flag, const char* metavar, const char* help, Field field,
                      Parse parse, std::optional<std::string> absent = std::nullopt) {
  return {key, flag, metavar, FitOptionKind::text, help,
          [field, parse](FitOptions& o, const std::string& t) { o.*field = parse(t); },
          [field](const FitOptions& o) { return std::string(to_string(o.*field)); }, std::move(absent)};
}

std::vector<FitOptionRow> make_table() {
  std::vector<FitOptionRow> rows;
  rows.push_back(text_row("quality", "quality", "Q", "preset: draft, standard (default), high",
                          &FitOptions::quality, parse_quality));
  rows.push_back(integer_row("M", "M", "M", "components of u (default: quality preset; standard 16)",
                             &FitOptions::m_components));
  rows.push_back(integer_row("N", "N", "N", "components of v (default: quality preset; standard 16)",
                             &FitOptions::n_components));
  rows.push_back(text_row("missing", "missing", "MODE", "missing data: em (default), prior, both",
                          &FitOptions::missing_mode, parse_missing_mode));
  rows.push_back(number_row("prior_weight", "prior-weight", "W",
                            "Dirichlet prior strength relative to the data mass (default 0.05)",
                            &FitOptions::prior_weight));
  rows.push_back(text_row("rs", "rs", "RANGE", "R_s candidates: auto (default), metal, dielectric",
                          &FitOptions::fresnel_range, parse_fresnel_range));
  rows.push_back(text_row("density", "density", "FORM",
                          "density form: elliptical (default), disk, separable (the paper's), slope",
                          &FitOptions::density_form, parse_density_form));
  // Documents written before the free amplitude, the isotropy decision and the closed-form
  // profile existed hold what those versions fitted.
  rows.push_back(text_row("amplitude", "amplitude", "MODE",
                          "amplitude F = a + b (1 - k1.h)^n per channel: free (default), bounded "
                          "(a + b <= 1), schlick (b = 1 - a, the paper's)",
                          &FitOptions::amplitude, parse_amplitude_mode, std::string("schlick")));
  rows.push_back(text_row("rise_exponent", "rise-exponent", "N",
                          "exponent n of the amplitude's rise (1 - k1.h)^n: auto (default; 1 where the "
                          "closed form fits clearly better with it, else 5), 5 (Schlick's), 1 (linear)",
                          &FitOptions::rise_exponent, parse_rise_exponent, std::string("5")));
  rows.push_back(text_row("isotropy", "isotropy", "MODE",
                          "density symmetry: auto (default; from the data), isotropic, anisotropic",
                          &FitOptions::isotropy, parse_isotropy, std::string("anisotropic")));
  rows.push_back(text_row("profile", "profile", "MODE",
                          "elliptical profile: auto (default; the closed form, the mixture only where "
                          "it fits clearly better), student-t (closed form), mixture (the semi-parametric one)",
                          &FitOptions::profile, parse_profile_mode, std::string("mixture")));
  rows.push_back(text_row("tail_index", "tail-index", "MODE",
                          "closed-form tail index nu: auto (default; GGX, nu = 1, unless the free nu fits "
                          "more than 2 % better), ggx, free",
                          &FitOptions::tail_index, parse_tail_index, std::string("free")));
  rows.push_back(text_row("noise_weighting", "noise-weighting", "MODE",
                          "GGX refinement on noisy samples: auto (default; refit with each sample's weight "
                          "over its noise variance, estimated from the residuals), off",
                          &FitOptions::noise_weighting, parse_noise_weighting, std::string("off")));
  rows.push_back(text_row("log_ratio_stage", "log-ratio-stage", "LOSS",
                          "robust log-ratio stage (GGX, F <= 1, a body reflection; kept when it predicts "
                          "held-out rows better): soft-l1 (default), huber, cauchy, squared, off",
                          &FitOptions::log_ratio_stage, parse_log_ratio_stage, std::string("off")));
  rows.push_back(text_row("body", "body", "KIND",
                          "body reflection of the log-ratio stage: auto (default; lambert or coated, by "
                          "held-out rows), lambert, coated",
                          &FitOptions::body, parse_body_choice, std::string("lambert")));
  rows.push_back({"phi_period", "phi-period", "DEG", FitOptionKind::number,
                  "azimuth period of the separable form: 360 (default) or 180, ...",
                  [](FitOptions& o, const std::string& t) {
                    o.phi_period = degrees_to_radians(parse_number("phi_period", t));
                  },
                  [](const FitOptions& o) { return number(radians_to_degrees(o.phi_period)); }, std::nullopt});
  rows.push_back(boolean_row("per_channel", "per-channel", "one lobe shape per channel (default: shared lobe)",
                             &FitOptions::per_channel_lobe));
  rows.push_back(boolean_row("printed_appendix_update", "printed-appendix",
                             "reproduce the paper's printed M-step (comparisons only)",
                             &FitOptions::printed_appendix_update));
  rows.push_back(integer_row("theta_bins", "theta-bins", "N", "first-axis resolution of d (default: preset)",
                             &FitOptions::theta_bins));
  rows.push_back(integer_row("phi_bins", "phi-bins", "N", "second-axis resolution of d (default: preset)",
                             &FitOptions::phi_bins));
  rows.push_back(integer_row("max_outer_iterations", "max-outer", "N", "outer iteration cap (default: preset)",
                             &FitOptions::max_outer_iterations));
  rows.push_back(integer_row("max_inner_iterations", "max-inner", "N",
                             "inner EM iteration cap (default: preset)", &FitOptions::max_inner_iterations));
  rows.push_back(number_row("tolerance", "tolerance", "T", "outer relative-change tolerance (default: preset)",
                            &FitOptions::tolerance));
  return rows;
}

}  // namespace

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

}  // namespace brdfmap
