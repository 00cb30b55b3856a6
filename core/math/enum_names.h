// Names of enumerations, written once: an enumeration E gets a specialisation of EnumNames<E>
// listing every enumerator with its printed name (and any further accepted spelling), and
// to_string(E), parse_enum<E>() and enum_names<E>() are generated from that list. The fit
// options' names (fit/fit_options.h) are declared so; the option rows (fit/fit_option_table.h),
// the CLI, fit.json and the tests against api/openapi.yaml read them from there.
#pragma once

#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "math/errors.h"

namespace brdfmap {

/// One spelling of an enumerator. The first spelling of each enumerator in EnumNames<E>::entries
/// that is not an alias is its printed name; aliases are accepted by parse_enum only.
template <class Enum>
struct EnumName {
  Enum value;
  const char* name;
  bool alias = false;
};

/// Specialised once per named enumeration with
///   static constexpr const char* noun = "tail index";   // for error messages
///   static constexpr EnumName<Enum> entries[] = {...};  // every enumerator, documentation order
/// The primary template is empty: an enumeration without names has no to_string / parse_enum.
template <class Enum>
struct EnumNames {};

template <class Enum, class = void>
struct HasEnumNames : std::false_type {};
template <class Enum>
struct HasEnumNames<Enum, std::void_t<decltype(EnumNames<Enum>::entries)>> : std::true_type {};

/// The printed name of `value` ("?" for a value outside the enumeration).
template <class Enum, std::enable_if_t<HasEnumNames<Enum>::value, int> = 0>
const char* to_string(Enum value) {
  for (const EnumName<Enum>& entry : EnumNames<Enum>::entries) {
    if (!entry.alias && entry.value == value) return entry.name;
  }
  return "?";
}

/// The printed names, in documentation order (each enumerator once).
template <class Enum>
std::vector<std::string> enum_names() {
  std::vector<std::string> names;
  for (const EnumName<Enum>& entry : EnumNames<Enum>::entries) {
    if (!entry.alias) names.emplace_back(entry.name);
  }
  return names;
}

/// The printed names joined by ", " (for messages and help texts).
template <class Enum>
std::string enum_name_list() {
  std::string list;
  for (const std::string& name : enum_names<Enum>()) list += (list.empty() ? "" : ", ") + name;
  return list;
}

/// The enumerator spelled `text` (a printed name or an alias), or nothing.
template <class Enum>
std::optional<Enum> find_enum(const std::string& text) {
  for (const EnumName<Enum>& entry : EnumNames<Enum>::entries) {
    if (text == entry.name) return entry.value;
  }
  return std::nullopt;
}

/// The enumerator spelled `text`; InvalidArgument naming the noun and the accepted names.
template <class Enum>
Enum parse_enum(const std::string& text) {
  if (const std::optional<Enum> value = find_enum<Enum>(text)) return *value;
  throw InvalidArgument(std::string(EnumNames<Enum>::noun) + " '" + text + "': expected one of " +
                        enum_name_list<Enum>());
}

}  // namespace brdfmap
