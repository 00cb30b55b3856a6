// Glue shared by `brdfmap render` and `brdfmap plot` (header only): reading a model source
// (fit.json or a table), parsing light specifications and the -o shorthand.
#pragma once

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/commands.h"
#include "fit/fit_result.h"
#include "formats/number_text.h"
#include "json/fit_json.h"
#include "json/front_end_defaults.h"
#include "json/light_spec.h"
#include "json/table_io.h"
#include "math/errors.h"
#include "render/scene_light.h"
#include "table/brdf_table.h"

namespace brdfmap::cli {

/// What a positional model argument held: a fit (fit.json) or a measured table.
struct ModelSource {
  std::optional<FitResult> fit;
  std::optional<BrdfTable> table;
};

/// Reads `path` as fit.json when it is a JSON object whose "schema" starts with "brdfmap.fit",
/// otherwise as a table in any format read_table_file detects.
inline ModelSource read_model_source(const std::string& path, const ReadOptions& table_options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the file");
  char first = 0;
  while (in.get(first) && std::isspace(static_cast<unsigned char>(first))) {
  }
  ModelSource source;
  if (first == '{') {
    in.seekg(0);
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    const nlohmann::json document = nlohmann::json::parse(text, nullptr, false);
    if (document.is_object() && document.contains("schema") && document["schema"].is_string() &&
        document["schema"].get<std::string>().rfind("brdfmap.fit", 0) == 0) {
      try {
        source.fit = fit_result_from_json(document);
      } catch (const FormatError& e) {
        throw FormatError(path + ": " + e.what());
      }
      return source;
    }
  }
  source.table = read_table_file(path, table_options);
  return source;
}

/// Splits "a,b,c" into numbers; UsageError naming `option` when an item is not a number.
inline std::vector<double> parse_number_list(const std::string& text, const std::string& option) {
  std::vector<double> numbers;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    const std::optional<double> value = parse_real(item);
    if (!value) {
      throw UsageError("option --" + option + ": '" + item + "' in '" + text + "' is not a number");
    }
    numbers.push_back(*value);
  }
  return numbers;
}

/// The light of option --`option` (json/light_spec.h); UsageError naming the option when the
/// text is malformed or out of range.
inline DirectionalLight parse_light(const std::string& text, const std::string& option,
                                    double solid_angle) {
  try {
    return parse_light_spec(text, solid_angle);
  } catch (const InvalidArgument& e) {
    throw UsageError("option --" + option + ": " + e.what());
  }
}

/// Rewrites the shorthand "-o FILE" to "--out FILE" so the shared parser accepts it.
inline Args expand_short_out(const Args& args) {
  Args expanded;
  for (const std::string& arg : args) expanded.push_back(arg == "-o" ? "--out" : arg);
  return expanded;
}

}  // namespace brdfmap::cli
