// The prose of FitDiagnostics' *_reason fields, rendered from the fit's typed decisions
// (fit_decisions.h) by one function per decision. Nothing reads a decision back from it.
#pragma once

#include <optional>
#include <string>

#include "fit/fit_decisions.h"
#include "fit/fit_options.h"

namespace brdfmap {

/// FitDiagnostics::isotropy_reason: `decision` of the elliptical form, or (none) why the
/// other forms do not decide.
std::string isotropy_reason(const std::optional<IsotropyDecision>& decision, DensityForm form);
/// FitDiagnostics::profile_reason (empty for the forms other than elliptical).
std::string profile_reason(const ProfileDecision& decision);
/// FitDiagnostics::tail_reason (empty when no closed form was fitted).
std::string tail_reason(const TailDecision& decision);
/// FitDiagnostics::amplitude_reason (empty before the amplitude is fitted).
std::string amplitude_reason(const AmplitudeDecision& decision);

}  // namespace brdfmap
