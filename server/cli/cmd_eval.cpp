// brdfmap eval: evaluate a fit at the directions of a CSV file (degrees), write CSV to stdout.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/args.h"
#include "cli/commands.h"
#include "json/fit_json.h"
#include "math/errors.h"
#include "model/fitted_brdf.h"

namespace brdfmap::cli {
namespace {

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

/// Parses one data row: four comma-separated angles in degrees. FormatError names the line.
void parse_row(const std::string& path, int line, const std::string& text, double out[4]) {
  std::stringstream row(text);
  std::string cell;
  int count = 0;
  while (std::getline(row, cell, ',')) {
    const std::string value = trim(cell);
    if (count >= 4) break;
    char* end = nullptr;
    const double number = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(number)) {
      throw FormatError(path + ":" + std::to_string(line) + ": column " + std::to_string(count + 1) +
                        ": expected a number (degrees), got '" + value + "'");
    }
    out[count++] = number;
  }
  if (count != 4 || std::getline(row, cell, ',')) {
    throw FormatError(path + ":" + std::to_string(line) +
                      ": expected 4 values theta_i,phi_i,theta_o,phi_o");
  }
  for (int k : {0, 2}) {
    if (out[k] < 0.0 || out[k] > 90.0) {
      throw FormatError(path + ":" + std::to_string(line) + ": " + (k == 0 ? "theta_i" : "theta_o") +
                        " must be in [0, 90] degrees");
    }
  }
}

}  // namespace

int cmd_eval(const Args& args) {
  const std::vector<OptionSpec> specs = {};
  const ParsedArgs parsed = parse_args(args, specs);
  if (parsed.help) {
    std::cout << format_help("brdfmap eval FIT.json DIRECTIONS.csv",
                             "Evaluates the fitted BRDF at every row of DIRECTIONS.csv (header "
                             "theta_i,phi_i,theta_o,phi_o, degrees) and writes "
                             "theta_i,phi_i,theta_o,phi_o,r,g,b to stdout.",
                             specs);
    return kExitOk;
  }
  if (parsed.positional.size() != 2) throw UsageError("expected FIT.json and DIRECTIONS.csv (see --help)");
  const FitResult fit = read_fit_file(parsed.positional[0]);
  const FittedBrdf brdf(fit.parameters);
  const std::string path = parsed.positional[1];
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::string text;
  int line = 0;
  bool header = false;
  std::ostringstream out;
  out.precision(9);
  while (std::getline(in, text)) {
    ++line;
    const std::string trimmed = trim(text);
    if (trimmed.empty()) continue;
    if (!header) {
      std::string compact;
      for (char ch : trimmed) if (ch != ' ' && ch != '\t') compact += ch;
      if (compact != "theta_i,phi_i,theta_o,phi_o") {
        throw FormatError(path + ":" + std::to_string(line) +
                          ": expected the header theta_i,phi_i,theta_o,phi_o");
      }
      header = true;
      out << "theta_i,phi_i,theta_o,phi_o,r,g,b\n";
      continue;
    }
    double a[4];
    parse_row(path, line, trimmed, a);
    const Vec3 k1 = direction_from_spherical(degrees_to_radians(a[0]), degrees_to_radians(a[1]));
    const Vec3 k2 = direction_from_spherical(degrees_to_radians(a[2]), degrees_to_radians(a[3]));
    const Rgb f = brdf.evaluate(k1, k2).value_or(Rgb{0.0, 0.0, 0.0});
    out << a[0] << ',' << a[1] << ',' << a[2] << ',' << a[3] << ',' << f[0] << ',' << f[1] << ','
        << f[2] << '\n';
  }
  if (!header) throw FormatError(path + ": empty file (expected the header theta_i,phi_i,theta_o,phi_o)");
  std::cout << out.str();
  return kExitOk;
}

}  // namespace brdfmap::cli
