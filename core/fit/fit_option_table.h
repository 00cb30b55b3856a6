// The fit options as every front end spells them: one row per option with its key (HTTP query
// parameter and fit.json "options" key), its `brdfmap fit` flag, its kind, its accepted values
// (the enumeration's names, fit/fit_options.h, or a numeric range), its default (read from a
// default-constructed FitOptions, so the struct's initialiser is the only copy), a help line and
// the value older fit.json documents stand for. FitOptions::validate() checks the ranges of
// these rows; server/json (strings and fit.json), the CLI's flags and --help read the rest; the
// tests compare api/openapi.yaml's option schemas and docs/fitting.md's option table with the
// rows in full. An option is added here (plus the FitOptions field it sets).
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fit/fit_options.h"

namespace brdfmap {

/// How an option's value is written in JSON (its text form is the same for all front ends).
enum class FitOptionKind { text, integer, number, boolean };

/// The values an integer or number option accepts, in the unit of its text (degrees for
/// phi_period): from `minimum` to `maximum`, an end left out when it is excluded; 0 as well
/// when `zero_is_preset` (0 = the quality preset's value); and with `divides_maximum` only
/// maximum / k for a whole k (a period that divides a full turn).
struct FitOptionRange {
  double minimum = 0.0;
  double maximum = 0.0;
  bool minimum_excluded = false;
  bool maximum_excluded = false;
  bool zero_is_preset = false;
  bool divides_maximum = false;
};

struct FitOptionRow {
  const char* key;      ///< query parameter and fit.json options key, e.g. "max_outer_iterations"
  const char* flag;     ///< `brdfmap fit --flag`, e.g. "max-outer"
  const char* metavar;  ///< the flag's value in --help; "" for a switch (a boolean given alone)
  FitOptionKind kind;
  /// What the option sets, one line; its values and default are added from the row
  /// (fit_option_help), never written into it.
  const char* help;
  /// Text options: the accepted values (the printed names of the field's enumeration, in
  /// their documentation order).
  std::vector<std::string> names;
  /// Text options: a few words on a value, by name (shown after it in --help and the docs).
  std::map<std::string, std::string> notes;
  /// Integer and number options: the accepted values (FitOptions::validate checks them).
  std::optional<FitOptionRange> range;
  /// The value a fit.json written before the option existed stands for (its text); empty =
  /// the option has always been written and is required.
  std::optional<std::string> absent_in_older_documents;
  /// Sets the option from its text; throws InvalidArgument naming the key on a bad value.
  std::function<void(FitOptions&, const std::string&)> set;
  /// The option's text (the inverse of set; degrees for phi_period).
  std::function<std::string(const FitOptions&)> text;
  /// Integer and number options: the value in the unit of its text (what `range` bounds).
  std::function<double(const FitOptions&)> value;

  /// The default, as text: text() of a default-constructed FitOptions.
  std::string default_text() const;
};

/// Every fit option, in documentation order.
const std::vector<FitOptionRow>& fit_option_table();

/// The row of `key`, or nullptr.
const FitOptionRow* find_fit_option(const std::string& key);

/// Throws InvalidArgument "fit option 'KEY': expected RANGE, got VALUE" when the row has a
/// range and the option's value in `options` lies outside it.
void check_fit_option_range(const FitOptionRow& row, const FitOptions& options);

/// The accepted values in words: "one of free, bounded (a + b <= 1), schlick (...)" for a text
/// option (with the notes), "an integer in [1, 256], or 0 = the quality preset" for a range,
/// "true or false" for a boolean.
std::string fit_option_values(const FitOptionRow& row);

/// The default in words: its text, and for a preset option the presets' values, e.g.
/// "0 = the quality preset (draft 12, standard 16, high 24)".
std::string fit_option_default(const FitOptionRow& row);

/// The --help line: "HELP: VALUES; default DEFAULT" (a boolean, a switch there, without VALUES).
std::string fit_option_help(const FitOptionRow& row);

}  // namespace brdfmap
