// fit.json: the versioned JSON document of a finished fit (schema "brdfmap.fit/1", documented
// in docs/fitting.md), and FitOptions from string key/value pairs (CLI and HTTP query parameters).
#pragma once

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "fit/fit_options.h"
#include "fit/fit_result.h"

namespace brdfmap {

/// The schema identifier written to, and required in, every fit.json.
inline constexpr const char* kFitSchema = "brdfmap.fit/1";

/// The whole FitResult as a fit.json document (parameters, options, diagnostics).
nlohmann::json fit_result_to_json(const FitResult& result);

/// Parses a fit.json document. Strict: a missing field, a wrong type, a wrong schema or an
/// invalid value throws FormatError naming the field (e.g. "parameters.lobes[0].u.weights").
/// Fields added to the layout after its first version may be absent (documents stored by older
/// versions stay readable) and then take these values: parameters.fresnel_rise = 1 - fresnel_r0
/// (Schlick), lobes[].alpha_x / alpha_y = 1, options.amplitude = schlick, options.isotropy =
/// anisotropic (what those versions fitted), diagnostics.isotropic / amplitude_exceeds_bound =
/// false, isotropy_reason empty, quality not assessed. When present they are checked like the
/// others.
FitResult fit_result_from_json(const nlohmann::json& document);

/// Reads and parses a fit.json file. Throws std::runtime_error when it cannot be read and
/// FormatError (prefixed with the path) when it is not valid JSON or not a valid fit document.
FitResult read_fit_file(const std::string& path);

/// Writes fit_result_to_json(result) to `path` (pretty-printed). Throws std::runtime_error on
/// I/O failure.
void write_fit_file(const FitResult& result, const std::string& path);

/// FitOptions as the JSON object stored under "options" (keys as in fit_options_from_strings).
nlohmann::json fit_options_to_json(const FitOptions& options);
/// Inverse of fit_options_to_json; FormatError naming the field on wrong types/values;
/// unknown keys are rejected. A key added later that is absent (an older document) reads as
/// its row's absent_in_older_documents (fit/fit_option_table.h); every other key is required.
FitOptions fit_options_from_json(const nlohmann::json& object);

/// The option keys accepted by fit_options_from_strings, in documentation order.
const char* const* fit_option_keys();

/// FitOptions from string pairs: the keys and value texts of the option table
/// (fit/fit_option_table.h; phi_period in degrees, booleans true/false/1/0/yes/no/on/off).
/// Keys not given keep their defaults. Throws InvalidArgument naming an unknown key (and listing
/// the accepted ones) or a key whose value does not parse; the result is validated.
FitOptions fit_options_from_strings(const std::map<std::string, std::string>& values);

/// The inverse: every option as a string (phi_period in degrees).
std::map<std::string, std::string> fit_options_to_strings(const FitOptions& options);

}  // namespace brdfmap
