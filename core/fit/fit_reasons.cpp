#include "fit/fit_reasons.h"

#include <sstream>

namespace brdfmap {

std::string isotropy_reason(const std::optional<IsotropyDecision>& decision, DensityForm form) {
  if (!decision) {
    if (form == DensityForm::elliptical) return std::string();
    return std::string("not decided: the ") + to_string(form) + " form has no isotropic member (use density elliptical)";
  }
  using Kind = IsotropyDecision::Kind;
  const IsotropyDecision& d = *decision;
  std::ostringstream why;
  switch (d.kind) {
    case Kind::requested_isotropic:
      why << "isotropic: requested";
      break;
    case Kind::isotropic_by_table:
      why << "isotropic: the table is " << (d.one_azimuth ? "declared isotropic" : "isotropic by its layout (or declared)");
      break;
    case Kind::requested_anisotropic:
      why << "anisotropic: requested";
      break;
    case Kind::anisotropic_by_data:
      why << "anisotropic: an ellipse with axis ratio " << d.axis_ratio << " leaves " << d.unexplained_anisotropic
          << " of the lobe's variance unexplained, a circle " << d.unexplained_isotropic;
      if (d.one_azimuth) why << " (one phi_i: decided from the outgoing azimuths)";
      break;
    case Kind::isotropic_by_data:
      why << "isotropic: the best ellipse (axis ratio " << d.axis_ratio << ", unexplained variance "
          << d.unexplained_anisotropic << ") is not clearly better than a circle (" << d.unexplained_isotropic << ")";
      if (d.one_azimuth) why << " (one phi_i: decided from the outgoing azimuths)";
      break;
  }
  return why.str();
}

}  // namespace brdfmap
