#include "fit/lobe_orientation.h"

#include <algorithm>
#include <cmath>

#include "fit/sample_preparation.h"

namespace brdfmap {

namespace {

// Isotropy `auto`: the anisotropic ellipse is kept when it leaves at most this fraction of the
// variance the best circle leaves unexplained (and the axes differ by more than 10%).
constexpr double kAnisotropyGain = 0.9;
constexpr double kIsotropicRatio = 1.1;

/// True when every observed sample has the same phi_i (a goniometer's single incidence plane):
/// such a table cannot tell an anisotropic lobe from an isotropic one.
bool single_incidence_azimuth(const std::vector<double>& phi_i) {
  for (double phi : phi_i) {
    if (std::fabs(std::remainder(phi - phi_i.front(), kTwoPi)) > 1e-6) return false;
  }
  return true;
}

/// Elliptical grid for the axes: 2 cells of zeta in [0, 1] per theta bin of the preset.
DistributionGrid elliptical_grid(const LobeAxes& axes, int theta_bins) {
  return make_elliptical_grid(2 * theta_bins, axes.phi0, axes.alpha_x, axes.alpha_y);
}

}  // namespace

double principal_axis(const ObservedDistribution& d) {
  const double peak = d.value.maxCoeff();
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  const Eigen::MatrixXd mass = d.mass();
  for (int i = 0; i < d.grid.a_count(); ++i) {
    for (int j = 0; j < d.grid.b_count(); ++j) {
      if (!(d.value(i, j) >= 0.05 * peak) || !(peak > 0.0)) continue;
      const double x = d.grid.a_nodes[i];
      const double y = d.grid.b_nodes[j];
      sxx += mass(i, j) * x * x;
      syy += mass(i, j) * y * y;
      sxy += mass(i, j) * x * y;
    }
  }
  if (sxx + syy <= 0.0) return 0.0;
  return 0.5 * std::atan2(2.0 * sxy, sxx - syy);
}

IsotropyDecision decide_isotropy(Isotropy isotropy, const LobeAxes& axes, bool by_construction,
                                 bool one_azimuth) {
  using Kind = IsotropyDecision::Kind;
  IsotropyDecision out;
  out.axis_ratio = std::max(axes.alpha_x, axes.alpha_y) / std::min(axes.alpha_x, axes.alpha_y);
  out.unexplained_anisotropic = axes.unexplained_anisotropic;
  out.unexplained_isotropic = axes.unexplained_isotropic;
  out.one_azimuth = one_azimuth;
  if (isotropy == Isotropy::isotropic) {
    out.kind = Kind::requested_isotropic;
  } else if (by_construction) {
    out.kind = Kind::isotropic_by_table;
  } else if (isotropy == Isotropy::anisotropic) {
    out.kind = Kind::requested_anisotropic;
  } else if (out.axis_ratio > kIsotropicRatio &&
             axes.unexplained_anisotropic <= kAnisotropyGain * axes.unexplained_isotropic) {
    out.kind = Kind::anisotropic_by_data;
  } else {
    out.kind = Kind::isotropic_by_data;
  }
  return out;
}

void orient_lobe(FitState& state, const std::vector<ObservedDistribution>& distributions) {
  const FitOptions& opt = state.opt;
  state.rotated = true;
  // Align the axes with the principal axes of the lobe (phi0), once.
  ObservedDistribution summed = distributions[0];
  for (int l = 1; l < state.lobe_count; ++l) summed.value += distributions[l].value;
  const double phi0 = principal_axis(summed);
  if (!state.elliptical) {
    state.grid = make_rotated_grid(opt.density_form, opt.theta_bins, opt.phi_bins, phi0);
    place_samples(state.grid, state.samples, &state.directions.h);
    return;
  }
  const std::vector<PreparedSample>& samples = state.samples;
  std::vector<Vec3> half_vectors(samples.size());
  std::vector<double> estimates(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    half_vectors[i] = samples[i].h;
    double sum = 0.0;
    for (int l = 0; l < state.lobe_count; ++l) sum += state.density_estimate(samples[i], l);
    estimates[i] = sum;
  }
  const bool one_azimuth =
      !state.incidence_azimuths.empty() && single_incidence_azimuth(state.incidence_azimuths);
  // A table declared isotropic, or isotropic by its layout (MERL), is fitted with a
  // circle under `auto`. One phi_i alone is not enough: the half vectors of one plane of
  // incidence still cover every azimuth, and an anisotropic lobe measured there shows
  // its ellipse (brushed metal on a goniometer layout: axis ratio 6.9 found; fitted as
  // a circle its held-out error went from 0.03 to 1.1), so the data decide.
  const auto declared = state.table.metadata.find("isotropy_declared");
  const bool by_construction =
      opt.isotropy == Isotropy::automatic && state.table.isotropic &&
      (!one_azimuth || (declared != state.table.metadata.end() && declared->second == "yes"));
  const bool try_anisotropic = opt.isotropy != Isotropy::isotropic && !by_construction;
  const LobeAxes axes =
      estimate_lobe_axes(half_vectors, estimates, phi0, try_anisotropic, &state.directions.h_folded);
  const IsotropyDecision decision = decide_isotropy(opt.isotropy, axes, by_construction, one_azimuth);
  // A circle is the isotropic part of the search just run (its scale does not depend on the
  // rest): not searched again.
  const LobeAxes chosen = decision.isotropic() ? circle_of(axes) : axes;
  state.isotropy = decision;
  state.diag.isotropic = decision.isotropic();
  state.grid = elliptical_grid(chosen, opt.theta_bins);
  place_samples(state.grid, state.samples, &state.directions.h);
}

}  // namespace brdfmap
