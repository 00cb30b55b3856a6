// The prose of FitDiagnostics' *_reason fields, rendered from the fit's typed decisions
// (fit_decisions.h) by one function per decision. Nothing reads a decision back from it.
#pragma once

#include <optional>
#include <string>

#include "fit/fit_decisions.h"
#include "fit/fit_options.h"

namespace brdfmap {

/// FitDiagnostics::isotropy_reason: `decision` of the elliptical form, or (empty) why the
/// other forms do not decide.
std::string isotropy_reason(const std::optional<IsotropyDecision>& decision, DensityForm form);

}  // namespace brdfmap
