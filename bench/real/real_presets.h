// The fit options the real-data section runs brdfmap with: named presets, plus KEY=VALUE
// settings on top of them read through the option table every front end uses
// (core/fit/fit_option_table.h), so any option can be tried without recompiling.
#pragma once

#include <string>
#include <vector>

#include "fit/fit_options.h"

namespace brdfmap::bench {

struct RealPreset {
  std::string name;         ///< "default", "bounded", ...
  std::string description;  ///< what it changes from FitOptions{}
  FitOptions options;
};

/// Every preset: default (FitOptions{}), bounded (amplitude bounded), draft and high (quality
/// presets), mixture (the semi-parametric profile alone).
const std::vector<RealPreset>& real_presets();

/// The preset named `name`; throws InvalidArgument listing the names.
const RealPreset& find_real_preset(const std::string& name);

/// Applies "key=value" (a key of fit_option_table(), e.g. amplitude=bounded) to `options`;
/// throws InvalidArgument naming the key or listing the keys.
void apply_fit_option(FitOptions& options, const std::string& key_equals_value);

}  // namespace brdfmap::bench
