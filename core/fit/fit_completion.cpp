#include "fit/fit_completion.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "fit/quality_verdict.h"
#include "model/fitted_brdf.h"
#include "model/measured_response.h"

namespace brdfmap {

namespace {

// F may exceed 1 by this much before the fit reports the physical bound exceeded: a Schlick
// lobe (F(grazing) = 1 exactly) refitted from noisy samples lands a percent or two either side.
constexpr double kAmplitudeBoundTolerance = 0.05;

std::string format_r_s_note(int channel, double r_s, FresnelRange range) {
  static const char* names[] = {"r", "g", "b"};
  std::ostringstream out;
  out << "R_s of channel " << names[channel] << " = " << r_s << " lies outside the "
      << (range == FresnelRange::metal        ? "metal (0.5-0.9)"
          : range == FresnelRange::dielectric ? "dielectric (0.02-0.2)"
                                              : "metal and dielectric")
      << " range";
  if (r_s > 1.0) out << " (above 1: the data is brighter than a perfect mirror; a scaled table?)";
  return out.str();
}

/// Notes on the input (a horizon taper the reader cut), on the kept lobes (the resolution limit
/// of d) and on R_s under the Schlick grid.
void note_limits(FitState& state) {
  const FitParameters& params = state.model.params;
  FitDiagnostics& diag = state.diag;
  // What the reader left out of the table (formats/read_any_table.h): the fit never saw it.
  if (const auto taper = state.table.metadata.find("horizon_taper"); taper != state.table.metadata.end()) {
    diag.notes.push_back(taper->second);
  }
  for (std::size_t l = 0; l < params.lobes.size(); ++l) {
    const DensityParameters& lobe = params.lobes[l];
    if (!(lobe.rho_s > 0.0)) continue;
    if (lobe.form == DensityForm::elliptical && lobe.profile == ProfileShape::student_t) continue;
    // The floors of EM (see EmSettings) are active: the lobe is as narrow as the grid allows.
    if (lobe.u.spacing <= state.settings.min_a_spacing * (1.0 + 1e-9) ||
        (!state.elliptical && lobe.v.spacing <= state.settings.min_b_spacing * (1.0 + 1e-9))) {
      diag.notes.push_back("lobe " + std::to_string(l) +
                           " is at the resolution limit of d (a spacing equals half the finest "
                           "cell); raise the options theta_bins / phi_bins (--theta-bins / --phi-bins) for a sharper lobe");
    }
  }
  if (!state.schlick) return;
  for (int c = 0; c < 3; ++c) {
    const double r_s = params.fresnel_r0[c];
    const bool metal = r_s >= 0.5 - 1e-12 && r_s <= 0.9 + 1e-12;
    const bool dielectric = r_s >= 0.02 - 1e-12 && r_s <= 0.2 + 1e-12;
    const bool inside = state.opt.fresnel_range == FresnelRange::metal        ? metal
                        : state.opt.fresnel_range == FresnelRange::dielectric ? dielectric
                                                                              : metal || dielectric;
    if (!inside) diag.notes.push_back(format_r_s_note(c, r_s, state.opt.fresnel_range));
  }
}

}  // namespace

void check_amplitude_bound(const FitParameters& params, FitDiagnostics& diag) {
  if (diag.amplitude_exceeds_bound) return;
  for (int c = 0; c < 3; ++c) {
    // F reaches its maximum a + b at grazing (b >= 0) or a at normal incidence (b < 0).
    const double peak = params.fresnel_r0[c] + std::max(params.fresnel_rise[c], 0.0);
    if (peak > 1.0 + kAmplitudeBoundTolerance) diag.amplitude_exceeds_bound = true;
  }
  if (diag.amplitude_exceeds_bound) {
    diag.notes.push_back("the specular amplitude exceeds the physical bound (F above 1.05 for some "
                         "channel): the lobe reflects more than a perfect mirror's facets would; "
                         "the option amplitude bounded (--amplitude bounded) gives an energy-conserving fit");
  }
}

void note_response(const FitParameters& params, const MeasuredResponse& calibration, FitDiagnostics& diag) {
  const MeasuredResponse& r = params.response;
  if (r.identity()) return;
  std::ostringstream note;
  note.precision(3);
  note << "the instrument's response, fitted with the material and kept apart from it:";
  if (r.distorted()) {
    // Where the lens records the direction that is truly at 60 deg (r (1 - kappa r^4) = sin 60).
    const double truth = std::sin(degrees_to_radians(60.0));
    double recorded = truth;
    for (int k = 0; k < 50; ++k) recorded = truth / (1.0 - r.distortion * std::pow(recorded, 4.0));
    note << (r.distortion == calibration.distortion ? " the lens's radial distortion from the instrument's calibration, kappa "
                                                    : " the lens's radial distortion kappa ")
         << r.distortion << " (a direction at theta_o 60 deg recorded at "
         << radians_to_degrees(std::asin(std::min(recorded, 1.0))) << " deg)"
         << (r.tilted() || r.blurred() ? ";" : "");
  }
  if (r.tilted()) {
    const double tilt = std::asin(std::min(std::hypot(r.tilt_x, r.tilt_y), 1.0));
    note << " the sample's normal " << radians_to_degrees(tilt) << " deg off the instrument's axis towards phi "
         << radians_to_degrees(wrap_angle(std::atan2(r.tilt_y, r.tilt_x))) << " deg"
         << (r.blurred() ? ";" : "");
  }
  if (r.blurred()) {
    if (r.chart == SpotChart::disk) {
      note << " the peak read through a spot of sigma " << r.disk_sigma << " in the projected disk (about "
           << radians_to_degrees(r.disk_sigma) << " deg at normal incidence, " << radians_to_degrees(2.0 * r.disk_sigma)
           << " deg in theta at 60 deg: a lens-imaging instrument's)";
    } else {
      note << " the peak read through a cone of sigma " << radians_to_degrees(r.disk_sigma)
           << " deg about each outgoing direction (a goniometer detector's)";
    }
  }
  note << ". Renders, previews and exports show the material; `brdfmap eval --as-measured` writes what the "
          "instrument reads (the option measured_response off, --measured-response off, reads the values as "
          "the material's)";
  diag.notes.push_back(note.str());
}

void complete_fit(FitState& state, const std::optional<FitQuality>& quality) {
  FitDiagnostics& diag = state.diag;
  const FitCandidate& model = state.model;
  note_limits(state);
  check_amplitude_bound(model.params, diag);
  note_response(model.params, state.lens, diag);
  diag.timings_seconds["binning"] = state.times.binning;
  diag.timings_seconds["em"] = state.times.em;
  if (state.times.closed_form > 0.0) diag.timings_seconds["closed_form"] = state.times.closed_form;
  diag.timings_seconds["shadowing"] = state.times.shadowing;
  diag.timings_seconds["fresnel"] = state.times.fresnel;
  diag.outer_iterations = model.outer_iterations;
  diag.status = model.converged ? FitStatus::converged : FitStatus::iteration_cap;
  const double last_change = std::isfinite(model.last_change) ? model.last_change : 1.0;
  if (!model.converged) {
    std::ostringstream why;
    why << (diag.log_ratio.taken ? std::string("log-ratio stage's iteration limit")
            : model.ggx_taken    ? std::string("GGX refinement's iteration limit")
                                 : "outer iteration cap (" + std::to_string(state.opt.max_outer_iterations) + ")")
        << " reached with the predictions still changing by " << last_change << " (relative RMS; tolerance "
        << state.opt.tolerance << "); the result is usable";
    diag.reason = why.str();
  }
  const FitClock::time_point t = FitClock::now();
  diag.quality = quality ? *quality : assess_fit_quality(state.table, *as_measured(model.params));
  diag.quality.last_relative_change = last_change;
  diag.quality.still_moving = !model.converged;
  diag.verdict = judge_fit(state.table, model.params, diag.quality, state.measured_floor);
  diag.timings_seconds["quality"] = seconds_since(t);
}

}  // namespace brdfmap
