// The fit options as every front end spells them: one row per option with its key (HTTP query
// parameter and fit.json "options" key), its `brdfmap fit` flag, its kind, a one-line help text
// and how it is read from and written to text. fit_json.cpp (strings and JSON), the CLI's
// flags and --help, and the test against api/openapi.yaml and docs/ all read this table,
// so an option is added in one place (plus the FitOptions field it sets).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "fit/fit_options.h"

namespace brdfmap {

/// How an option's value is written in JSON (its text form is the same for all front ends).
enum class FitOptionKind { text, integer, number, boolean };

struct FitOptionRow {
  const char* key;      ///< query parameter and fit.json options key, e.g. "max_outer_iterations"
  const char* flag;     ///< `brdfmap fit --flag`, e.g. "max-outer"
  const char* metavar;  ///< the flag's value in --help; "" for a switch (a boolean given alone)
  FitOptionKind kind;
  const char* help;     ///< one line for --help, with the default
  /// Sets the option from its text; throws InvalidArgument naming the key on a bad value.
  std::function<void(FitOptions&, const std::string&)> set;
  /// The option's text (the inverse of set; degrees for phi_period).
  std::function<std::string(const FitOptions&)> text;
  /// The value a fit.json written before the option existed stands for (its text); empty =
  /// the option has always been written and is required.
  std::optional<std::string> absent_in_older_documents;
};

/// Every fit option, in documentation order.
const std::vector<FitOptionRow>& fit_option_table();

/// The row of `key`, or nullptr.
const FitOptionRow* find_fit_option(const std::string& key);

}  // namespace brdfmap
