#include "real/real_presets.h"

#include "fit/fit_option_table.h"
#include "math/errors.h"

namespace brdfmap::bench {

const std::vector<RealPreset>& real_presets() {
  static const std::vector<RealPreset> presets = [] {
    std::vector<RealPreset> out;
    out.push_back({"default", "FitOptions{} (what `brdfmap fit` does)", FitOptions{}});
    FitOptions bounded;
    bounded.amplitude = AmplitudeMode::bounded;
    out.push_back({"bounded", "amplitude bounded (F <= 1)", bounded});
    FitOptions draft;
    draft.quality = Quality::draft;
    out.push_back({"draft", "quality draft", draft});
    FitOptions high;
    high.quality = Quality::high;
    out.push_back({"high", "quality high", high});
    FitOptions mixture;
    mixture.profile = ProfileMode::mixture;
    out.push_back({"mixture", "profile mixture (the semi-parametric profile alone)", mixture});
    return out;
  }();
  return presets;
}

const RealPreset& find_real_preset(const std::string& name) {
  std::string names;
  for (const RealPreset& preset : real_presets()) {
    if (preset.name == name) return preset;
    names += (names.empty() ? "" : ", ") + preset.name;
  }
  throw InvalidArgument("unknown preset '" + name + "' (presets: " + names + ")");
}

void apply_fit_option(FitOptions& options, const std::string& key_equals_value) {
  const std::size_t equals = key_equals_value.find('=');
  const std::string key = key_equals_value.substr(0, equals);
  const FitOptionRow* row = find_fit_option(key);
  if (equals == std::string::npos || row == nullptr) {
    std::string keys;
    for (const FitOptionRow& r : fit_option_table())
      keys += (keys.empty() ? "" : ", ") + std::string(r.key);
    throw InvalidArgument("--fit-option wants KEY=VALUE with KEY one of: " + keys + " (got '" +
                          key_equals_value + "')");
  }
  row->set(options, key_equals_value.substr(equals + 1));
  options.validate();
}

}  // namespace brdfmap::bench
