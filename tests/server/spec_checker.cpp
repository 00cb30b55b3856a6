// SpecChecker: responses against api/openapi.yaml. Supports the schema keywords the spec
// uses: $ref, type, required, properties, additionalProperties, items, enum, nullable,
// minItems/maxItems, minimum/maximum with exclusiveMinimum/exclusiveMaximum.
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "service_harness.h"

namespace brdfmap::service_test {

SpecChecker::SpecChecker() {
  std::ifstream in(BRDFMAP_OPENAPI_JSON);
  if (!in) throw std::runtime_error(std::string("cannot read ") + BRDFMAP_OPENAPI_JSON);
  spec_ = nlohmann::json::parse(in);
}

const SpecChecker& SpecChecker::instance() {
  static const SpecChecker checker;
  return checker;
}

const nlohmann::json& SpecChecker::resolve(const nlohmann::json& schema) const {
  const nlohmann::json* node = &schema;
  while (node->is_object() && node->contains("$ref")) {
    const std::string ref = (*node)["$ref"];
    if (ref.compare(0, 2, "#/") != 0) throw std::runtime_error("unsupported $ref " + ref);
    node = &spec_.at(nlohmann::json::json_pointer(ref.substr(1)));
  }
  return *node;
}

void SpecChecker::check_schema(const nlohmann::json& schema_in, const nlohmann::json& value,
                               const std::string& where, std::vector<std::string>& errors) const {
  const nlohmann::json& schema = resolve(schema_in);
  if (value.is_null()) {
    if (!schema.value("nullable", false)) errors.push_back(where + ": null not allowed");
    return;
  }
  if (schema.contains("type")) {
    const std::string type = schema["type"];
    const bool ok = (type == "object" && value.is_object()) || (type == "array" && value.is_array()) ||
                    (type == "string" && value.is_string()) ||
                    (type == "integer" && value.is_number_integer()) ||
                    (type == "number" && value.is_number()) ||
                    (type == "boolean" && value.is_boolean());
    if (!ok) {
      errors.push_back(where + ": expected " + type + ", got " + value.type_name());
      return;
    }
  }
  if (schema.contains("enum")) {
    bool found = false;
    for (const auto& option : schema["enum"]) found = found || option == value;
    if (!found) errors.push_back(where + ": " + value.dump() + " is not in the enum");
  }
  if (value.is_number()) {
    // OpenAPI 3.0: exclusiveMinimum / exclusiveMaximum are flags on minimum / maximum.
    const double number = value.get<double>();
    if (schema.contains("minimum")) {
      const double minimum = schema["minimum"].get<double>();
      if (number < minimum || (schema.value("exclusiveMinimum", false) && number == minimum)) {
        errors.push_back(where + ": below the minimum");
      }
    }
    if (schema.contains("maximum")) {
      const double maximum = schema["maximum"].get<double>();
      if (number > maximum || (schema.value("exclusiveMaximum", false) && number == maximum)) {
        errors.push_back(where + ": above the maximum");
      }
    }
  }
  if (value.is_object()) {
    for (const auto& name : schema.value("required", nlohmann::json::array())) {
      if (!value.contains(name.get<std::string>())) {
        errors.push_back(where + ": required field '" + name.get<std::string>() + "' is missing");
      }
    }
    const auto properties = schema.value("properties", nlohmann::json::object());
    for (const auto& [name, item] : value.items()) {
      if (properties.contains(name)) {
        check_schema(properties[name], item, where + "." + name, errors);
      } else if (schema.contains("additionalProperties") &&
                 schema["additionalProperties"].is_object()) {
        check_schema(schema["additionalProperties"], item, where + "." + name, errors);
      } else if (schema.contains("additionalProperties") &&
                 schema["additionalProperties"] == false) {
        errors.push_back(where + ": unexpected field '" + name + "'");
      }
    }
  }
  if (value.is_array()) {
    if (schema.contains("minItems") && value.size() < schema["minItems"].get<std::size_t>()) {
      errors.push_back(where + ": fewer items than minItems");
    }
    if (schema.contains("maxItems") && value.size() > schema["maxItems"].get<std::size_t>()) {
      errors.push_back(where + ": more items than maxItems");
    }
    if (schema.contains("items")) {
      // Why only the first 50: reconstructed tables have thousands of rows of one shape.
      for (std::size_t i = 0; i < value.size() && i < 50; ++i) {
        check_schema(schema["items"], value[i], where + "[" + std::to_string(i) + "]", errors);
      }
    }
  }
}

std::vector<std::string> SpecChecker::check(const std::string& path_template,
                                            const std::string& method,
                                            const httplib::Result& result) const {
  std::vector<std::string> errors;
  if (!result) return {"no response (" + httplib::to_string(result.error()) + ")"};
  const std::string op_where = method + " " + path_template;
  const auto& paths = spec_.at("paths");
  if (!paths.contains(path_template)) return {op_where + ": path not in the spec"};
  std::string lower = method;
  for (auto& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const auto& item = paths[path_template];
  if (!item.contains(lower)) {
    // A 405 answer for a method the path does not have is the documented envelope.
    if (result->status != 405) errors.push_back(op_where + ": method not in the spec");
    return errors;
  }
  const auto& responses = item[lower].at("responses");
  const std::string status = std::to_string(result->status);
  nlohmann::json response;
  if (responses.contains(status)) {
    response = resolve(responses[status]);
  } else if (responses.contains("default")) {
    response = resolve(responses["default"]);
  } else {
    return {op_where + ": status " + status + " is not documented"};
  }
  if (!response.contains("content")) {
    if (!result->body.empty()) errors.push_back(op_where + " " + status + ": body where none is documented");
    return errors;
  }
  std::string type = result->get_header_value("Content-Type");
  if (const auto semicolon = type.find(';'); semicolon != std::string::npos) type.resize(semicolon);
  const auto& content = response["content"];
  if (!content.contains(type)) {
    errors.push_back(op_where + " " + status + ": media type '" + type + "' not documented");
    return errors;
  }
  if (type == "application/json" || type == "application/problem+json") {
    nlohmann::json body;
    try {
      body = nlohmann::json::parse(result->body);
    } catch (const std::exception& e) {
      errors.push_back(op_where + " " + status + ": body is not JSON: " + e.what());
      return errors;
    }
    if (content[type].contains("schema")) {
      check_schema(content[type]["schema"], body, op_where + " " + status + " body", errors);
    }
  }
  return errors;
}

}  // namespace brdfmap::service_test
