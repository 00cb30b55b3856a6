// The fitter's decisions as data: which alternative each stage kept and the numbers it
// compared (FitDiagnostics::decisions). The prose of FitDiagnostics' *_reason fields is
// rendered from these by one function per decision (fit_reasons.h); no code reads a decision
// back out of its prose.
#pragma once

#include <limits>
#include <optional>
#include <string>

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
  double axis_ratio = 1.0;               ///< of the best ellipse, >= 1
  double unexplained_anisotropic = 0.0;  ///< variance the ellipse leaves (lobe_axes.h)
  double unexplained_isotropic = 0.0;    ///< variance the circle leaves
  bool one_azimuth = false;              ///< every sample has the same phi_i
  /// The log-ratio stage's lobe (isotropic by construction) was kept (log_ratio_stage.h).
  bool log_ratio_isotropic = false;

  bool isotropic() const { return kind != Kind::requested_anisotropic && kind != Kind::anisotropic_by_data; }
};

/// The elliptical form's profile (profile_selection.h).
struct ProfileDecision {
  enum class Kind {
    not_elliptical,        ///< the other forms have one profile
    requested_student_t,   ///< --profile student-t
    requested_mixture,     ///< --profile mixture
    mixture_no_signal,     ///< --profile mixture, no specular lobe
    closed_no_signal,      ///< auto: the closed form found no specular lobe
    closed_adequate,       ///< auto: the closed form within adequate_bound, the mixture not tried
    closed_over_mixture,   ///< auto: both tried, the closed form kept
    mixture_over_closed,   ///< auto: both tried (or the closed form failed), the mixture kept
  };
  Kind kind = Kind::not_elliptical;
  double closed_beta = 0.0, closed_nu = 0.0;  ///< the closed form's shape numbers
  double closed_rel_rms = 0.0;   ///< the closed form's observed relative RMS (fit_quality.h)
  double adequate_bound = 0.0;   ///< closed_adequate: the bound it met
  double mixture_rel_rms = 0.0;  ///< the mixture's after mixture_budget outer iterations
  double final_rel_rms = 0.0;    ///< mixture_over_closed: after the rest of its budget
  int mixture_budget = 0;
  double tolerance = 0.0;  ///< the selection rule's tolerance (candidate_selection.h)
  std::optional<std::string> closed_failure;  ///< why the closed form failed, when it did
};

/// How the GGX refinement tied the amplitude's rise across channels.
struct GgxTie {
  enum class Kind { schlick, shared, per_channel };
  Kind kind = Kind::schlick;
  double ratio = 1.0;  ///< shared: r of b_c = r (1 - a_c)
};

/// The noise-weighted refit of a kept GGX refinement (noise_refit_stage.h).
struct NoiseRefitDecision {
  enum class Kind {
    not_tried,       ///< noise weighting off, residuals at rounding, or no noise model
    no_admissible,   ///< the weighted refit gave no admissible amplitude
    refitted,        ///< the refit is the result
    kept_unweighted, ///< the refit's unweighted error was more than `tolerance` above
  };
  Kind kind = Kind::not_tried;
  double refitted_error = 0.0, unweighted_error = 0.0, tolerance = 0.0;
  double additive_sigma = 0.0, relative_sigma = 0.0;
};

/// The tail index of the closed-form profile (ggx_stage.h).
struct TailDecision {
  enum class Kind {
    none,               ///< no closed form was fitted
    requested_free,     ///< --tail-index free
    per_channel_lobes,  ///< GGX is tried for one lobe only
    schlick_grid,       ///< GGX is not tried with the Schlick R_s grid
    no_lobe,            ///< no specular lobe
    linear_rise,        ///< the linear rise was taken
    screened_out,       ///< GGX's error on the subset exceeded screen_factor times the free tail's
    no_admissible,      ///< the refinement gave no admissible amplitude
    compared,           ///< GGX and the free tail compared on all samples (ggx_kept says which won)
  };
  Kind kind = Kind::none;
  bool ggx_kept = false;
  bool ggx_requested = false;
  double ggx_error = 0.0, free_error = 0.0, free_nu = 0.0;
  double screen_factor = 0.0;
  GgxTie tie;
  /// ggx_kept with an outer loop that stopped at its cap: its last change (infinite after one
  /// iteration).
  std::optional<double> replaced_capped_change;
  NoiseRefitDecision noise;
};

/// Which rise exponent the amplitude has and why (amplitude_stage.h).
enum class RiseExponentChoice {
  requested,           ///< --rise-exponent 5 or 1
  mixture_schlick,     ///< only the closed form tries the linear rise
  per_channel_schlick, ///< one exponent per model: a lobe per channel keeps Schlick's
  linear_not_tried,    ///< the amplitude never dimmed towards grazing
  linear_better,       ///< the linear rise fitted clearly better
  schlick_kept,        ///< the linear rise was tried and did not fit clearly better
};

/// How the amplitude was fitted (amplitude_stage.h; the GGX refinement's, ggx_stage.h).
struct AmplitudeDecision {
  enum class Kind {
    none,              ///< not fitted yet
    schlick_grid,      ///< the paper's Schlick R_s grid
    free_per_channel,  ///< the mixture: a and b free per channel
    schlick_rise,      ///< closed form: b_c = 1 - a_c fitted as well as the free rises
    shared_rise,       ///< closed form: b_c = r (1 - a_c)
    free_over_shared,  ///< closed form: the free rises fitted clearly better
  };
  Kind kind = Kind::none;
  double rise_exponent = 5.0;
  RiseExponentChoice rise = RiseExponentChoice::requested;
  double tied_error = 0.0, free_error = 0.0, shared_ratio = 1.0;
  /// The kept GGX refinement's tie (the decision above is then the Student-t lobe's before it).
  std::optional<GgxTie> ggx;
  /// The log-ratio stage's amplitude (F <= 1 at every angle) was kept; the fields above describe
  /// the pipeline's amplitude before it.
  bool log_ratio_bounded = false;
  /// ... with one amplitude for every channel (fit/shared_rise.h: neutral).
  bool log_ratio_neutral = false;
};

/// Every decision of one fit.
struct FitDecisions {
  std::optional<IsotropyDecision> isotropy;  ///< elliptical form only
  ProfileDecision profile;
  TailDecision tail;
  AmplitudeDecision amplitude;
};

}  // namespace brdfmap
