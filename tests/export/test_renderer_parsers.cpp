// The Mitsuba 3 and pbrt-v4 stand-in files read by checkers that follow those renderers'
// parsers: Mitsuba's XML rules (a root element with version, type and id only; parameter
// elements with exactly name and value; the plugin's parameter names and tags) and pbrt-v4's
// parameter lists ("TYPE NAME" [ values ], the material's parameter names and types, the
// value counts). The parameter sets are those the plugins read (Mitsuba's roughplastic,
// roughconductor and principled; pbrt-v4's CoatedDiffuseMaterial::Create and
// ConductorMaterial::Create): an unknown name is what their parsers report as unused.
#include <catch2/catch.hpp>

#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "export/renderer_material.h"

using namespace brdfmap;

namespace {

GgxApproximation stand_in(const Rgb& rho_d, const Rgb& r0, double alpha_x, double alpha_y) {
  GgxApproximation a;
  a.ggx.rho_d = rho_d;
  a.ggx.r0 = r0;
  a.ggx.alpha_x = alpha_x;
  a.ggx.alpha_y = alpha_y;
  a.isotropic = alpha_x == alpha_y;
  return a;
}

/// The stand-ins of the three material kinds: coated diffuse isotropic (roughplastic) and
/// anisotropic (principled), and a metal (roughconductor / conductor).
std::vector<GgxApproximation> kinds() {
  return {stand_in({0.4, 0.3, 0.2}, {0.04, 0.04, 0.04}, 0.2, 0.2),
          stand_in({0.4, 0.3, 0.2}, {0.04, 0.04, 0.04}, 0.3, 0.1),
          stand_in({0.0, 0.0, 0.0}, {0.95, 0.64, 0.54}, 0.3, 0.1)};
}

/// What a checker found wrong, one line each (empty: the file passes).
using Problems = std::vector<std::string>;

void expect(Problems& problems, bool ok, const std::string& what) {
  if (!ok) problems.push_back(what);
}

std::map<std::string, std::string> attributes(const std::string& tag) {
  std::map<std::string, std::string> out;
  static const std::regex attribute(R"re(([a-zA-Z_]+)="([^"]*)")re");
  for (auto it = std::sregex_iterator(tag.begin(), tag.end(), attribute); it != std::sregex_iterator(); ++it) {
    out.emplace((*it)[1].str(), (*it)[2].str());
  }
  return out;
}

/// The count of numbers in a value list (commas or spaces between them); 0 when something
/// else is in it.
std::size_t number_count(const std::string& text) {
  std::string spaced = text;
  for (char& c : spaced) if (c == ',') c = ' ';
  std::istringstream in(spaced);
  std::size_t count = 0;
  double v = 0.0;
  while (in >> v) ++count;
  return in.eof() ? count : 0;
}

/// Checks a Mitsuba 3 file; `type` receives the plugin type.
Problems check_mitsuba(const std::string& xml, std::string& type) {
  Problems problems;
  // Mitsuba's parameter names per plugin, and the tag each is given with here.
  const std::map<std::string, std::map<std::string, std::set<std::string>>> plugins = {
      {"roughplastic", {{"distribution", {"string"}}, {"alpha", {"float"}}, {"alpha_u", {"float"}},
                        {"alpha_v", {"float"}}, {"sample_visible", {"boolean"}}, {"int_ior", {"float", "string"}},
                        {"ext_ior", {"float", "string"}}, {"diffuse_reflectance", {"rgb", "float"}},
                        {"specular_reflectance", {"rgb", "float"}}, {"nonlinear", {"boolean"}}}},
      {"roughconductor", {{"distribution", {"string"}}, {"alpha", {"float"}}, {"alpha_u", {"float"}},
                          {"alpha_v", {"float"}}, {"sample_visible", {"boolean"}}, {"eta", {"rgb", "float"}},
                          {"k", {"rgb", "float"}}, {"material", {"string"}}, {"specular_reflectance", {"rgb", "float"}}}},
      {"principled", {{"base_color", {"rgb"}}, {"roughness", {"float"}}, {"anisotropic", {"float"}},
                      {"eta", {"float"}}, {"metallic", {"float"}}, {"specular", {"float"}},
                      {"spec_tint", {"float"}}, {"spec_trans", {"float"}}, {"sheen", {"float"}},
                      {"sheen_tint", {"float"}}, {"clearcoat", {"float"}}, {"clearcoat_gloss", {"float"}},
                      {"flatness", {"float"}}}},
  };
  static const std::regex comment(R"(<!--[\s\S]*?-->)");
  const std::string body = std::regex_replace(xml, comment, "");
  static const std::regex element(R"(<(/?)([a-z]+)([^>]*?)(/?)>)");
  int depth = 0, roots = 0;
  for (auto it = std::sregex_iterator(body.begin(), body.end(), element); it != std::sregex_iterator(); ++it) {
    const std::string tag = (*it)[2].str();
    const bool closing = (*it)[1].length() > 0, empty = (*it)[4].length() > 0;
    if (closing) {
      --depth;
      continue;
    }
    const auto attrs = attributes((*it)[3].str());
    const std::string where = "<" + tag + (*it)[3].str() + ">";
    if (depth == 0) {
      // The root: Mitsuba requires version and allows type, id and name only.
      ++roots;
      expect(problems, tag == "bsdf", where + ": the root is not a bsdf");
      expect(problems, attrs.count("version") == 1, where + ": missing version attribute in root element");
      for (const auto& [key, value] : attrs) {
        expect(problems, std::set<std::string>{"version", "type", "id", "name"}.count(key) == 1,
               where + ": unexpected attribute " + key);
      }
      type = attrs.count("type") ? attrs.at("type") : "";
      expect(problems, plugins.count(type) == 1, where + ": not a plugin this checker knows");
    } else if (plugins.count(type)) {
      // A parameter: exactly name and value, a name the plugin reads, the right tag.
      expect(problems, attrs.size() == 2 && attrs.count("name") && attrs.count("value"),
             where + ": a parameter has exactly name and value");
      const auto& parameters = plugins.at(type);
      const std::string name = attrs.count("name") ? attrs.at("name") : "";
      const std::string value = attrs.count("value") ? attrs.at("value") : "";
      if (!parameters.count(name)) {
        problems.push_back(where + ": " + type + " reads no parameter '" + name + "'");
      } else {
        expect(problems, parameters.at(name).count(tag) == 1, where + ": wrong tag for " + name);
      }
      if (tag == "float") expect(problems, number_count(value) == 1, where + ": not one number");
      if (tag == "rgb") expect(problems, number_count(value) == 3, where + ": not three numbers");
    }
    if (!empty) ++depth;
  }
  expect(problems, roots == 1, "one root element");
  expect(problems, depth == 0, "every element closed");
  return problems;
}

/// Checks a pbrt-v4 MakeNamedMaterial; `type` receives the material type.
Problems check_pbrt(const std::string& text, std::string& type) {
  Problems problems;
  const std::map<std::string, std::map<std::string, std::set<std::string>>> materials = {
      {"coateddiffuse", {{"reflectance", {"rgb", "spectrum"}}, {"uroughness", {"float"}},
                         {"vroughness", {"float"}}, {"roughness", {"float"}}, {"thickness", {"float"}},
                         {"g", {"float"}}, {"eta", {"float", "spectrum"}}, {"maxdepth", {"integer"}},
                         {"nsamples", {"integer"}}, {"albedo", {"rgb", "spectrum"}},
                         {"remaproughness", {"bool"}}, {"displacement", {"float"}}}},
      {"conductor", {{"reflectance", {"rgb", "spectrum"}}, {"eta", {"rgb", "spectrum"}},
                     {"k", {"rgb", "spectrum"}}, {"uroughness", {"float"}}, {"vroughness", {"float"}},
                     {"roughness", {"float"}}, {"remaproughness", {"bool"}}, {"displacement", {"float"}}}},
  };
  std::string body;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty() && line[0] == '#') continue;
    body += line + "\n";
  }
  static const std::regex named(R"re(^\s*MakeNamedMaterial\s+"brdfmap"\s*\n)re");
  expect(problems, std::regex_search(body, named), "no MakeNamedMaterial \"brdfmap\"");
  static const std::regex parameter(R"re("([a-z0-9]+)\s+([a-z_]+)"\s*\[([^\]]*)\])re");
  std::set<std::string> seen;
  for (auto it = std::sregex_iterator(body.begin(), body.end(), parameter); it != std::sregex_iterator(); ++it) {
    const std::string kind = (*it)[1].str(), name = (*it)[2].str(), values = (*it)[3].str();
    const std::string where = "\"" + kind + " " + name + "\" [" + values + "]";
    expect(problems, seen.insert(name).second, where + ": given twice");
    if (name == "type") {
      std::smatch quoted;
      std::regex_search(values, quoted, std::regex(R"re("([a-z]+)")re"));
      type = quoted.size() > 1 ? quoted[1].str() : "";
      expect(problems, kind == "string" && materials.count(type) == 1, where + ": unknown material");
      continue;
    }
    if (!materials.count(type)) {
      problems.push_back(where + ": before \"string type\"");
      continue;
    }
    const auto& parameters = materials.at(type);
    if (!parameters.count(name)) {
      problems.push_back(where + ": " + type + " reads no parameter '" + name + "'");
      continue;
    }
    expect(problems, parameters.at(name).count(kind) == 1, where + ": wrong type");
    if (kind == "float" || kind == "integer") expect(problems, number_count(values) == 1, where + ": not one number");
    if (kind == "rgb") expect(problems, number_count(values) == 3, where + ": not three numbers");
    if (kind == "bool") {
      expect(problems, std::regex_match(values, std::regex(R"(\s*(true|false)\s*)")), where + ": not a bool");
    }
    if (kind == "integer") {
      expect(problems, std::regex_match(values, std::regex(R"(\s*[0-9]+\s*)")), where + ": not an integer");
    }
  }
  return problems;
}

}  // namespace

TEST_CASE("the Mitsuba stand-ins follow Mitsuba 3's parser rules", "[export][renderers]") {
  std::set<std::string> types;
  for (const GgxApproximation& a : kinds()) {
    std::string type;
    const Problems problems = check_mitsuba(mitsuba_material(a, "fit.json"), type);
    std::string listed;
    for (const std::string& p : problems) listed += p + "; ";
    INFO(type << ": " << listed);
    CHECK(problems.empty());
    types.insert(type);
  }
  CHECK(types == std::set<std::string>{"roughplastic", "principled", "roughconductor"});
  // The checker can fail: a misspelt parameter and a root without version are refused.
  const std::string good = mitsuba_material(kinds()[0], "fit.json");
  std::string misspelt = good, unversioned = good, type;
  misspelt.replace(misspelt.find("int_ior"), 7, "intior");
  unversioned.replace(unversioned.find(" version=\"3.0.0\""), 16, "");
  CHECK(check_mitsuba(misspelt, type).size() == 1);
  CHECK(check_mitsuba(unversioned, type).size() == 1);
}

TEST_CASE("the pbrt stand-ins follow pbrt-v4's parameter lists", "[export][renderers]") {
  std::set<std::string> types;
  for (const GgxApproximation& a : kinds()) {
    std::string type;
    const Problems problems = check_pbrt(pbrt_material(a, "fit.json"), type);
    std::string listed;
    for (const std::string& p : problems) listed += p + "; ";
    INFO(type << ": " << listed);
    CHECK(problems.empty());
    types.insert(type);
  }
  CHECK(types == std::set<std::string>{"coateddiffuse", "conductor"});
  std::string wrong = pbrt_material(kinds()[0], "fit.json"), type;
  wrong.replace(wrong.find("\"integer maxdepth\""), 18, "\"float maxdepth\"");
  CHECK(check_pbrt(wrong, type).size() == 1);
}
