#include "fit/fit_reasons.h"

#include <cmath>
#include <sstream>

#include "fit/closed_form_fit.h"

namespace brdfmap {

namespace {

std::string ggx_tie_text(const GgxTie& tie) {
  switch (tie.kind) {
    case GgxTie::Kind::schlick: return "Schlick's rise, b_c = 1 - a_c";
    case GgxTie::Kind::shared: return "shared rise, b_c = r (1 - a_c), r = " + std::to_string(tie.ratio);
    case GgxTie::Kind::per_channel: return "free rise per channel";
  }
  return std::string();
}

std::string noise_refit_text(const NoiseRefitDecision& d) {
  using Kind = NoiseRefitDecision::Kind;
  if (d.kind == Kind::not_tried) return std::string();
  std::ostringstream why;
  why << "; ";
  if (d.kind == Kind::no_admissible) {
    why << "not refitted (no admissible amplitude)";
  } else if (d.kind == Kind::refitted) {
    why << "refitted";
  } else {
    why << "not refitted (the noise-weighted fit's weighted squared error " << d.refitted_error << " is more than "
        << 100.0 * d.tolerance << " % above the unweighted " << d.unweighted_error << ")";
  }
  why << " with each sample's weight over its noise variance, estimated from the residuals as (" << d.additive_sigma
      << ")^2 + (" << d.relative_sigma << " f)^2";
  return why.str();
}

/// The rise exponent's part of the amplitude's reason.
std::string rise_exponent_text(RiseExponentChoice choice, double exponent) {
  std::ostringstream out;
  out << "; rise (1 - k.h)^" << exponent;
  switch (choice) {
    case RiseExponentChoice::requested: out << " (requested)"; break;
    case RiseExponentChoice::mixture_schlick:
      out << " (Schlick's; only the closed-form profile tries the linear rise)";
      break;
    case RiseExponentChoice::per_channel_schlick:
      out << " (Schlick's; one exponent per model, so a lobe per channel keeps it)";
      break;
    case RiseExponentChoice::linear_not_tried:
      out << " (Schlick's; the linear rise was not tried: the amplitude never dimmed towards grazing)";
      break;
    case RiseExponentChoice::linear_better:
      out << " (linear: it fitted the samples more than " << 100.0 * kLinearRiseTolerance
          << " % better than Schlick's fifth power)";
      break;
    case RiseExponentChoice::schlick_kept:
      out << " (Schlick's: the linear rise did not fit the samples more than " << 100.0 * kLinearRiseTolerance
          << " % better)";
      break;
  }
  return out.str();
}

}  // namespace

std::string isotropy_reason(const std::optional<IsotropyDecision>& decision, DensityForm form) {
  if (!decision) {
    if (form == DensityForm::elliptical) return std::string();
    return std::string("not decided: the ") + to_string(form) + " form has no isotropic member (use density elliptical)";
  }
  using Kind = IsotropyDecision::Kind;
  const IsotropyDecision& d = *decision;
  std::ostringstream why;
  switch (d.kind) {
    case Kind::requested_isotropic: why << "isotropic: requested"; break;
    case Kind::isotropic_by_table:
      why << "isotropic: the table is " << (d.one_azimuth ? "declared isotropic" : "isotropic by its layout (or declared)");
      break;
    case Kind::requested_anisotropic: why << "anisotropic: requested"; break;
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
  if (d.log_ratio_isotropic) why << "; the log-ratio stage's lobe, kept, is isotropic";
  return why.str();
}

std::string profile_reason(const ProfileDecision& d) {
  using Kind = ProfileDecision::Kind;
  std::ostringstream why;
  switch (d.kind) {
    case Kind::not_elliptical: break;
    case Kind::requested_student_t: why << "student-t: requested"; break;
    case Kind::requested_mixture: why << "mixture: requested"; break;
    case Kind::mixture_no_signal: why << "mixture: no specular signal"; break;
    case Kind::closed_no_signal: why << "student-t: no specular signal"; break;
    case Kind::closed_adequate:
      why << "student-t (beta " << d.closed_beta << ", nu " << d.closed_nu << "): observed relative RMS "
          << d.closed_rel_rms << " (within " << d.adequate_bound << ", the mixture was not tried)";
      break;
    case Kind::closed_over_mixture:
      why << "student-t (beta " << d.closed_beta << ", nu " << d.closed_nu << "): observed relative RMS "
          << d.closed_rel_rms << " against the mixture's " << d.mixture_rel_rms
          << " (the closed form is kept unless the mixture is more than " << 100.0 * d.tolerance << "% better)";
      break;
    case Kind::mixture_over_closed:
      why << "mixture: observed relative RMS " << d.final_rel_rms;
      if (d.final_rel_rms != d.mixture_rel_rms) {
        why << " (after " << d.mixture_budget << " outer iterations " << d.mixture_rel_rms << ")";
      }
      if (!d.closed_failure) {
        why << " against the closed form's " << d.closed_rel_rms;
      } else {
        why << " (the closed form failed: " << *d.closed_failure << ")";
      }
      break;
  }
  return why.str();
}

std::string tail_reason(const TailDecision& d) {
  using Kind = TailDecision::Kind;
  std::ostringstream why;
  switch (d.kind) {
    case Kind::none: break;
    case Kind::requested_free: why << "nu free: requested"; break;
    case Kind::per_channel_lobes: why << "nu free: GGX is tried for one lobe, not one per channel"; break;
    case Kind::schlick_grid: why << "nu free: GGX is not tried with the Schlick R_s grid"; break;
    case Kind::no_lobe: why << "nu free: no specular lobe"; break;
    case Kind::linear_rise: why << "nu free: the linear rise was taken (GGX is tried with Schlick's rise)"; break;
    case Kind::screened_out:
      why << "nu free: as GGX the weighted squared error on a subset of the samples is " << d.ggx_error
          << ", more than " << d.screen_factor << " times the " << d.free_error << " with nu = " << d.free_nu;
      break;
    case Kind::no_admissible:
      why << "nu free (" << d.free_nu << "): the GGX refinement gave no admissible amplitude";
      break;
    case Kind::compared:
      why << (d.ggx_kept ? "GGX (nu = 1)" : "nu free") << ": weighted squared error " << d.ggx_error
          << " as GGX against " << d.free_error << " with nu = " << d.free_nu
          << (d.ggx_requested ? " (GGX requested)" : "") << "; GGX amplitude: " << ggx_tie_text(d.tie);
      if (d.replaced_capped_change) {
        why << "; the outer loop before it stopped at its cap (";
        if (std::isfinite(*d.replaced_capped_change)) {
          why << "predictions still changing by " << *d.replaced_capped_change;
        } else {
          why << "a single outer iteration, no change measured";
        }
        why << "), the refinement replaces its result";
      }
      why << noise_refit_text(d.noise);
      break;
  }
  return why.str();
}

std::string amplitude_reason(const AmplitudeDecision& d) {
  using Kind = AmplitudeDecision::Kind;
  std::ostringstream why;
  switch (d.kind) {
    case Kind::none: break;
    case Kind::schlick_grid: why << "schlick"; break;
    case Kind::free_per_channel: why << "free rise per channel" << rise_exponent_text(d.rise, d.rise_exponent); break;
    case Kind::schlick_rise:
    case Kind::shared_rise:
      why << (d.kind == Kind::schlick_rise ? "Schlick's rise: b_c = 1 - a_c" : "shared rise: b_c = r (1 - a_c), r = ")
          << (d.kind == Kind::schlick_rise ? std::string() : std::to_string(d.shared_ratio))
          << "; weighted squared error " << d.tied_error << " against " << d.free_error
          << " with a free rise per channel" << rise_exponent_text(d.rise, d.rise_exponent);
      break;
    case Kind::free_over_shared:
      why << "free rise per channel: weighted squared error " << d.free_error << " against " << d.tied_error
          << " with a shared rise (ratio " << d.shared_ratio << ")" << rise_exponent_text(d.rise, d.rise_exponent);
      break;
  }
  const std::string pipeline =
      d.ggx ? ggx_tie_text(*d.ggx) + " (fitted with the GGX lobe; with the Student-t lobe before it: " + why.str() + ")"
            : why.str();
  if (!d.log_ratio_bounded) return pipeline;
  if (d.log_ratio_neutral) {
    return "bounded, one for every channel (a dielectric's uncoloured highlight; F <= 1 at every angle), fitted by "
           "the log-ratio stage; before it: " + pipeline;
  }
  return "bounded per channel (F <= 1 at every angle), fitted by the log-ratio stage; before it: " + pipeline;
}

}  // namespace brdfmap
