// The fitter's decisions as data: which alternative each stage kept and the numbers it
// compared. The prose of FitDiagnostics' *_reason fields is rendered from these
// (fit_reasons.h); no code reads a decision back out of its prose.
#pragma once

namespace brdfmap {

/// Isotropy of the elliptical form (the isotropy stage, lobe_orientation.h).
struct IsotropyDecision {
  enum class Kind {
    requested_isotropic,    ///< --isotropy isotropic
    isotropic_by_table,     ///< the table is declared isotropic or isotropic by its layout
    requested_anisotropic,  ///< --isotropy anisotropic
    anisotropic_by_data,    ///< the ellipse explains clearly more than the circle
    isotropic_by_data,      ///< the ellipse is not clearly better than a circle
  };
  Kind kind = Kind::isotropic_by_data;
  double axis_ratio = 1.0;             ///< of the best ellipse, >= 1
  double unexplained_anisotropic = 0.0;  ///< variance the ellipse leaves (lobe_axes.h)
  double unexplained_isotropic = 0.0;    ///< variance the circle leaves
  bool one_azimuth = false;  ///< every sample has the same phi_i

  bool isotropic() const {
    return kind != Kind::requested_anisotropic && kind != Kind::anisotropic_by_data;
  }
};

}  // namespace brdfmap
