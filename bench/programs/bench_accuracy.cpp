// bench_accuracy: the baselines and brdfmap side by side on the fixed suite (issue 6):
// per case and on average, observed- and missing-region error (docs/method.md section 5), fit time
// (median of repeated runs) and parameter count; brdfmap in each quality preset, each
// missing-data mode and density form, each specular amplitude mode, the previous default and
// the paper's printed appendix update. States the accuracy goals of issues 6 and 10 as met or
// missed, computed from this run's results: the default preset against the best baseline
// (means and per case), its observed-region error per case, and the rotation invariance of the
// fits that report an isotropic density (plus an extra isotropic GGX input); lists the default
// preset's per-case diagnostics (isotropy, amplitude, status, fit quality).
//
// Usage: bench_accuracy --fragments DIR --plots DIR [--quick] [--all-baselines]
// Writes DIR/accuracy.md and DIR/accuracy.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "baselines/ggx_baseline.h"
#include "baselines/interpolation_baseline.h"
#include "baselines/tabulated_ndf_baseline.h"
#include "common/bench_cli.h"
#include "common/bench_support.h"
#include "fit/fitter.h"
#include "model/fitted_brdf.h"
#include "model/measured_response.h"
#include "suite/suite_runner.h"
#include "synth/analytic_brdfs.h"

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

struct MethodSpec {
  std::string name;
  std::string key;       ///< "b1", "b2", "b3", "b3b" for baselines, else empty
  bool baseline = false;
  bool preset = false;   ///< one of the draft/standard/high runs with the default options
  bool is_default = false;
  FitFunction fit;
};

/// Issue 10 compares against the best of these baselines.
const std::set<std::string> kIssue10Baselines{"b1", "b2", "b3"};
/// Issue 10 goal factors.
constexpr double kMeanFactor = 0.85;      ///< default mean <= 0.85 x best baseline mean
constexpr double kObservedBound = 0.05;   ///< default observed rel RMS on every case
constexpr double kMissingFactor = 1.5;    ///< default missing rel RMS <= 1.5 x best baseline
constexpr double kRotationSpreadBound = 0.01;
/// Rotations about the normal of the invariance check: r x 15.625 deg, r = 0..23 (a full turn
/// plus 15 deg, so that they fall at different offsets from the 7.5 deg phi nodes of
/// FittedBrdf's g table instead of always on them).
constexpr int kRotations = 24;
constexpr double kRotationStepDeg = 15.625;

FitFunction ggx_fit(GgxResidual residual) {
  return [residual](const BrdfTable& table) {
    GgxFitOptions options;
    options.residual = residual;
    const GgxFitResult r = fit_ggx_baseline(table, options);
    FittedModel m;
    m.brdf = std::make_shared<GgxBaselineBrdf>(r.parameters);
    m.parameter_count = kGgxBaselineParameterCount;
    return m;
  };
}

/// "brdfmap <quality> <missing mode> <density form> <amplitude mode>[ isotropy][ profile P]
/// [ printed-appendix]".
std::string method_name(const FitOptions& o) {
  std::string name = format("brdfmap %s %s %s %s", to_string(o.quality), to_string(o.missing_mode),
                            to_string(o.density_form), to_string(o.amplitude));
  if (o.isotropy != Isotropy::automatic) name += std::string(" ") + to_string(o.isotropy);
  if (o.profile != ProfileMode::automatic) name += std::string(" profile ") + to_string(o.profile);
  if (o.tail_index != TailIndex::automatic) name += std::string(" tail-index ") + to_string(o.tail_index);
  if (o.noise_weighting != NoiseWeighting::automatic) {
    name += std::string(" noise-weighting ") + to_string(o.noise_weighting);
  }
  if (o.printed_appendix_update) name += " printed-appendix";
  return name;
}

/// A brdfmap fit with everything the FitFunction drops (diagnostics, the FittedBrdf itself).
struct FitRecord {
  FitResult result;
  std::shared_ptr<const FittedBrdf> brdf;  ///< null when the fit failed
};
/// Records keyed by the address of the fitted table (the suite's tables do not move).
using FitLog = std::map<const BrdfTable*, FitRecord>;

/// brdfmap_fit_function(options) that also keeps the last fit of every table in `log`.
FitFunction recording_fit_function(const FitOptions& options, std::shared_ptr<FitLog> log) {
  return [options, log](const BrdfTable& table) {
    FittedModel model;
    FitRecord record;
    record.result = fit_brdf(table, options);
    const FitDiagnostics& d = record.result.diagnostics;
    if (d.status == FitStatus::failed) {
      model.note = d.reason;
    } else {
      record.brdf = std::make_shared<FittedBrdf>(record.result.parameters);
      // Scored against the table's values: the material as the instrument reads it.
      model.brdf = record.result.parameters.response.identity()
                       ? std::shared_ptr<const BrdfFunction>(record.brdf)
                       : std::make_shared<AsMeasuredBrdf>(record.brdf, record.result.parameters.response);
      model.parameter_count = brdfmap_parameter_count(record.result.parameters);
      if (d.status == FitStatus::iteration_cap) model.note = "iteration cap";
    }
    (*log)[&table] = std::move(record);
    return model;
  };
}

/// An error: 4 decimals, or 2 significant digits below 0.001 (B3 on a GGX truth is exact to
/// rounding and must not print as 0); "—" when not finite.
std::string cell(double v) {
  if (!std::isfinite(v)) return "—";
  if (v != 0.0 && std::abs(v) < 1e-3) return format("%.1e", v);
  return format("%.4f", v);
}

/// Worst relative spread (max - min) / max of f over rotations about the normal.
struct RotationSpread {
  double worst = 0.0;
  double theta_i_deg = 0.0, theta_o_deg = 0.0, delta_phi_deg = 0.0;
  int channel = 0;
  std::size_t configurations = 0;
};

/// Evaluates `model` at every (theta_i, theta_o, delta_phi) of a fixed set under kRotations
/// rotations about the normal (phi_i = r x kRotationStepDeg, phi_o = phi_i + delta_phi) and
/// returns the worst spread over configurations and channels.
RotationSpread rotation_spread(const BrdfFunction& model) {
  const double thetas_deg[] = {0.0, 10.0, 25.0, 40.0, 55.0, 70.0, 80.0, 87.0};
  const double deltas_deg[] = {0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0};
  RotationSpread out;
  for (double ti : thetas_deg) {
    for (double to : thetas_deg) {
      for (double dp : deltas_deg) {
        ++out.configurations;
        Rgb lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
               std::numeric_limits<double>::infinity()};
        Rgb hi{0.0, 0.0, 0.0};
        for (int r = 0; r < kRotations; ++r) {
          const double phi_i = degrees_to_radians(r * kRotationStepDeg);
          const double phi_o = phi_i + degrees_to_radians(dp);
          const auto f = model.evaluate(direction_from_spherical(degrees_to_radians(ti), phi_i),
                                        direction_from_spherical(degrees_to_radians(to), phi_o));
          for (int c = 0; c < 3; ++c) {
            const double v = f ? (*f)[c] : std::numeric_limits<double>::quiet_NaN();
            lo[c] = std::min(lo[c], v);
            hi[c] = std::max(hi[c], v);
            if (!std::isfinite(v)) hi[c] = std::numeric_limits<double>::infinity();
          }
        }
        for (int c = 0; c < 3; ++c) {
          double spread = 0.0;
          if (!std::isfinite(hi[c])) {
            spread = std::numeric_limits<double>::infinity();  // no value: not invariant
          } else if (hi[c] > 0.0) {
            spread = (hi[c] - lo[c]) / hi[c];
          }
          if (spread > out.worst) {
            out.worst = spread;
            out.theta_i_deg = ti;
            out.theta_o_deg = to;
            out.delta_phi_deg = dp;
            out.channel = c;
          }
        }
      }
    }
  }
  return out;
}

const char* channel_name(int c) { return c == 0 ? "r" : (c == 1 ? "g" : "b"); }

std::string rgb_text(const Rgb& v) { return format("%.3f, %.3f, %.3f", v[0], v[1], v[2]); }

}  // namespace

int main(int argc, char** argv) {
  const BenchCli cli = parse_bench_cli(argc, argv);
  const double start = now_seconds();
  const std::vector<SuiteMaterial> materials = suite_materials();
  std::vector<SuiteCase> cases = suite_cases(materials);
  if (cli.quick) cases.resize(2);
  const std::vector<TruthValues> truths = suite_truths(cases);

  std::vector<MethodSpec> methods;
  std::vector<std::string> unavailable;
  if (interpolation_baseline_available()) {
    methods.push_back({"B1 interpolation, theta clamped", "b1", true, false, false,
                       [](const BrdfTable& table) {
                         FittedModel m;
                         m.brdf = make_interpolation_baseline(table, &m.note);
                         m.parameter_count = static_cast<long>(table.observed_count()) * 3;
                         return m;
                       }});
  } else {
    std::string why;
    make_interpolation_baseline(BrdfTable{}, &why);
    unavailable.push_back("B1 (interpolation): " + why);
  }
  methods.push_back({"B2 tabulated NDF, no prior", "b2", true, false, false,
                     [](const BrdfTable& table) {
                       FittedModel m;
                       TabulatedNdfModel model = fit_tabulated_ndf(table);
                       m.parameter_count = model.parameter_count();
                       m.brdf = std::make_shared<TabulatedNdfBrdf>(std::move(model));
                       return m;
                     }});
  methods.push_back({"B3 GGX+Lambert LM, log residual", "b3", true, false, false,
                     ggx_fit(GgxResidual::log_cosine)});
  if (cli.all_baselines) {
    methods.push_back({"B3b GGX+Lambert LM, cos residual", "b3b", true, false, false,
                       ggx_fit(GgxResidual::cosine_weighted)});
  }

  // brdfmap rows. Every row keeps the default options (FitOptions{}) except what its name says;
  // a configuration is run once even when two groups below name it.
  const FitOptions defaults;
  auto default_log = std::make_shared<FitLog>();
  std::set<std::string> added;
  auto add_brdfmap = [&](const FitOptions& o, bool preset) {
    const std::string name = method_name(o);
    if (!added.insert(name).second) return;
    const bool is_default = preset && o.quality == defaults.quality;
    methods.push_back({name, "", false, preset, is_default,
                       is_default ? recording_fit_function(o, default_log)
                                  : brdfmap_fit_function(o)});
  };
  for (Quality q : {Quality::draft, Quality::standard, Quality::high}) {  // the presets
    FitOptions o = defaults;
    o.quality = q;
    add_brdfmap(o, true);
  }
  for (ProfileMode p : {ProfileMode::mixture, ProfileMode::student_t}) {  // the profiles alone
    FitOptions o = defaults;
    o.profile = p;
    add_brdfmap(o, false);
  }
  {
    FitOptions o = defaults;  // the closed form's own tail index, no GGX refinement
    o.tail_index = TailIndex::free;
    add_brdfmap(o, false);
    o = defaults;  // the GGX refinement without the noise weighting
    o.noise_weighting = NoiseWeighting::off;
    add_brdfmap(o, false);
  }
  for (AmplitudeMode a : {AmplitudeMode::schlick, AmplitudeMode::bounded}) {  // amplitude modes
    FitOptions o = defaults;
    o.amplitude = a;
    add_brdfmap(o, false);
  }
  {
    FitOptions o = defaults;  // the form of the previous default
    o.density_form = DensityForm::projected_disk;
    add_brdfmap(o, false);
    o = defaults;  // the paper's missing-data mode and density form
    o.missing_mode = MissingMode::prior;
    o.density_form = DensityForm::separable;
    add_brdfmap(o, false);
  }
  for (MissingMode mode : {MissingMode::prior, MissingMode::em, MissingMode::both}) {
    for (DensityForm form : {DensityForm::separable, DensityForm::slope_space,
                             DensityForm::projected_disk, DensityForm::elliptical}) {
      FitOptions o = defaults;
      o.missing_mode = mode;
      o.density_form = form;
      add_brdfmap(o, false);
    }
  }
  {
    FitOptions o = defaults;  // the previous default as it was: disk form, Schlick amplitude
    o.density_form = DensityForm::projected_disk;
    o.amplitude = AmplitudeMode::schlick;
    add_brdfmap(o, false);
    o = defaults;  // the paper's printed appendix update (its typo), separable form only
    o.missing_mode = MissingMode::prior;
    o.density_form = DensityForm::separable;
    o.printed_appendix_update = true;
    add_brdfmap(o, false);
  }

  RepeatPolicy policy;
  policy.repeat_below_seconds = 0.5;
  if (cli.quick) policy.repeats = 1;
  std::vector<MethodResult> results;
  for (const MethodSpec& m : methods) {
    results.push_back(run_method(m.name, m.fit, cases, truths, policy, [](const std::string& line) {
      std::fprintf(stderr, "%s\n", line.c_str());
    }));
  }

  // An isotropic GGX input outside the suite (rough gold-like metal, noisy), fitted with the
  // default options: does auto isotropy choose isotropic, and is the fit rotation invariant?
  GgxParameters extra_parameters;
  extra_parameters.alpha_x = 0.30;
  extra_parameters.alpha_y = 0.30;
  extra_parameters.r0 = {0.95, 0.78, 0.35};
  extra_parameters.rho_d = {0.03, 0.03, 0.03};
  const char* extra_description = "isotropic GGX alpha 0.30, r0 (0.95, 0.78, 0.35), rho_d 0.03";
  const SuiteMaterial extra_material{"iso-gold", extra_description,
                                     std::make_shared<AnisotropicGgx>(extra_parameters)};
  std::vector<SuiteCase> extra_cases(1);
  extra_cases[0].name = "iso-gold+noise";
  extra_cases[0].material = &extra_material;
  extra_cases[0].noisy = true;
  extra_cases[0].table = sample_case(*extra_material.truth, SynthGrid::utia(), true, 3001);
  auto extra_log = std::make_shared<FitLog>();
  RepeatPolicy once;
  once.repeats = 1;
  const MethodResult extra_result =
      run_method(method_name(defaults), recording_fit_function(defaults, extra_log), extra_cases,
                 suite_truths(extra_cases), once,
                 [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });

  // CSV of everything.
  std::string csv = "method,case,observed_rel_rms,missing_rel_rms,observed_log_rms,missing_log_rms,"
                    "fit_seconds,runs,parameters,failed,note\n";
  for (const MethodResult& r : results) {
    for (const CaseResult& c : r.cases) {
      csv += format("%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%zu,%ld,%d,%s\n",
                    csv_field(r.method).c_str(), csv_field(c.case_name).c_str(),
                    c.score.observed_relative_rms, c.score.missing_relative_rms,
                    c.score.observed_log_rms, c.score.missing_log_rms, c.fit_time.median(),
                    c.fit_time.seconds.size(), c.parameter_count, c.failed ? 1 : 0,
                    csv_field(c.note).c_str());
    }
  }
  write_text_file(cli.fragments + "/accuracy.csv", csv);

  std::string out = "## Accuracy: baselines and brdfmap on the suite\n\n";
  out += "Suite: 4 materials x {clean, noisy} at UTIA sampling (theta 0..75 deg step 15, phi step "
         "7.5 deg: 82,944 direction pairs x 3 channels); nothing above 75 deg is observed. Noise: "
         "2 % multiplicative + additive sigma 0.003 1/sr. Scored with core/fit/accuracy.h on "
         "theta 3, 9, ..., 87 deg and phi 7.5, 22.5, ..., 352.5 deg (129,600 pairs, none on a "
         "UTIA node); missing region = max(theta_i, theta_o) > 75 deg. Errors: "
         "relative RMS of cosine-weighted values (rel) and RMS of log(1 + f cos theta_i) "
         "differences (log), docs/method.md section 5. Fit times are medians of 3 runs when the first "
         "is under 0.5 s, else single runs, on one thread; full per-case numbers in `accuracy.csv` next to this report.\n\n";
  out += format("brdfmap rows are named `brdfmap <quality> <missing mode> <density form> "
                "<amplitude>` (and `profile P` when the elliptical profile is not `auto`: `mixture` "
                "the constrained mixture alone, `student-t` the closed form alone); each keeps the default options (`%s`, isotropy %s) except what its "
                "name says. Amplitude `free`: a_c, b_c by least squares in F_c = a_c + b_c "
                "(1 - k.h)^n with F_c >= 0 at every angle (a_c >= 0, a_c + b_c >= 0: b_c < 0 is "
                "a lobe that dims towards grazing), n = 5 (Schlick's rise) or, where the closed "
                "form fits the samples more than 5 %% better with it, 1 (the linear rise; "
                "`--rise-exponent auto`); `bounded`: the same with F_c <= 1 as well; "
                "`schlick`: the paper's b_c = 1 - a_c with a_c = R_s from the candidate grid. `standard em disk schlick` "
                "is the previous default; `printed-appendix` reproduces the paper's printed "
                "update (run for the separable form only).\n\n",
                method_name(defaults).c_str(), to_string(defaults.isotropy));
  for (const std::string& u : unavailable) out += "- Not measured: " + u + "\n";
  if (!unavailable.empty()) out += "\n";

  MarkdownTable mean({"method", "observed rel", "missing rel", "observed log", "missing log",
                      "fit s (mean of medians)", "parameters", "failed cases"});
  for (const MethodResult& r : results) {
    const bool all_failed = r.failed_cases == static_cast<int>(r.cases.size());
    const double nan = std::numeric_limits<double>::quiet_NaN();
    mean.add_row({r.method, cell(all_failed ? nan : r.mean_score.observed_relative_rms),
                  cell(all_failed ? nan : r.mean_score.missing_relative_rms),
                  cell(all_failed ? nan : r.mean_score.observed_log_rms),
                  cell(all_failed ? nan : r.mean_score.missing_log_rms),
                  all_failed ? "—" : format("%.3f", r.mean_fit_seconds),
                  all_failed ? "—" : format("%.0f", r.mean_parameter_count),
                  std::to_string(r.failed_cases)});
  }
  out += "### Mean over the " + std::to_string(cases.size()) + " cases\n\n" + mean.str() + "\n";

  auto per_case_table = [&](const char* title, double Score::*field) {
    std::vector<std::string> header{"method"};
    for (const SuiteCase& c : cases) header.push_back(c.name);
    MarkdownTable t(header);
    for (const MethodResult& r : results) {
      std::vector<std::string> row{r.method};
      for (const CaseResult& c : r.cases) {
        row.push_back(c.failed ? "fail" : cell(c.score.*field));
      }
      t.add_row(row);
    }
    out += std::string("### ") + title + "\n\n" + t.str() + "\n";
  };
  per_case_table("Missing region, relative RMS, per case", &Score::missing_relative_rms);
  per_case_table("Observed region, relative RMS, per case", &Score::observed_relative_rms);
  per_case_table("Missing region, log RMS, per case", &Score::missing_log_rms);

  std::vector<const MethodResult*> baselines, issue10_baselines, presets;
  const MethodResult* default_preset = nullptr;
  for (std::size_t i = 0; i < methods.size(); ++i) {
    if (methods[i].baseline) baselines.push_back(&results[i]);
    if (methods[i].baseline && kIssue10Baselines.count(methods[i].key) > 0) {
      issue10_baselines.push_back(&results[i]);
    }
    if (methods[i].preset) presets.push_back(&results[i]);
    if (methods[i].is_default) default_preset = &results[i];
  }

  // The default preset per case, with its diagnostics.
  std::vector<const FitRecord*> default_records(cases.size(), nullptr);
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const auto it = default_log->find(&cases[c].table);
    if (it != default_log->end()) default_records[c] = &it->second;
  }
  if (default_preset) {
    MarkdownTable t({"case", "observed rel", "missing rel", "observed log", "missing log",
                     "isotropic", "a = fresnel_r0 (r, g, b)", "b = fresnel_rise (r, g, b)",
                     "n = fresnel_exponent", "F > 1", "noise sigma_a, sigma_r (weighted)", "status",
                     "fit quality rel (observed samples)"});
    std::string reasons;
    for (std::size_t c = 0; c < cases.size(); ++c) {
      const CaseResult& cr = default_preset->cases[c];
      const FitRecord* rec = default_records[c];
      if (cr.failed || !rec) {
        t.add_row({cases[c].name, "fail", "fail", "fail", "fail", "—", "—", "—", "—", "—", "—",
                   rec ? to_string(rec->result.diagnostics.status) : "failed", "—"});
        reasons += format("- %s: failed: %s\n", cases[c].name.c_str(), cr.note.c_str());
        continue;
      }
      const FitDiagnostics& d = rec->result.diagnostics;
      const FitParameters& p = rec->result.parameters;
      std::string status = to_string(d.status);
      if (d.quality.still_moving) status += " (still moving)";
      t.add_row({cases[c].name, cell(cr.score.observed_relative_rms),
                 cell(cr.score.missing_relative_rms), cell(cr.score.observed_log_rms),
                 cell(cr.score.missing_log_rms), d.isotropic ? "yes" : "no",
                 rgb_text(p.fresnel_r0), rgb_text(p.fresnel_rise), format("%g", p.fresnel_exponent),
                 d.amplitude_exceeds_bound ? "yes" : "no",
                 d.noise.estimated ? format("%.4f, %.4f (%s)", d.noise.additive_sigma, d.noise.relative_sigma,
                                            d.noise.weighted ? "yes" : "no")
                                   : std::string("—"),
                 status,
                 d.quality.assessed ? cell(d.quality.rel_rms_cos) : "—"});
      reasons += format("- %s: %s\n", cases[c].name.c_str(), d.isotropy_reason.c_str());
    }
    out += format("### Default preset (`%s`) per case\n\n", default_preset->method.c_str());
    out += "Errors as above (scored on the dense directions against the truth). `isotropic`: "
           "diagnostics.isotropic (the fitted density is rotation invariant about the normal); "
           "a, b: the specular amplitude F_c = a_c + b_c (1 - k.h)^n per channel; `F > 1`: "
           "diagnostics.amplitude_exceeds_bound; noise: diagnostics.noise, the noise the GGX "
           "refinement estimated from its residuals and whether it refitted with those weights "
           "(— where not estimated: an exact fit, or no GGX lobe); fit quality: diagnostics.quality.rel_rms_cos, "
           "the relative RMS of cosine-weighted values on the observed samples the fit saw "
           "(noisy samples for the noisy cases).\n\n";
    out += t.str() + "\nIsotropy decisions (diagnostics.isotropy_reason):\n\n" + reasons + "\n";
  }

  // Goals.
  out += "### Accuracy goals\n\n";
  out += "Issue 6 goals: against every baseline row above. Issue 10 goals: against the best of "
         "B1, B2 and B3 (the lowest mean per region, or the lowest value per case).\n\n";
  for (double Score::*field : {&Score::missing_relative_rms, &Score::missing_log_rms}) {
    const char* label = field == &Score::missing_relative_rms ? "relative RMS" : "log RMS";
    int met_cases = 0;
    std::string misses;
    for (std::size_t c = 0; c < cases.size(); ++c) {
      double best_baseline = std::numeric_limits<double>::infinity();
      for (const MethodResult* b : baselines) {
        if (!b->cases[c].failed) best_baseline = std::min(best_baseline, b->cases[c].score.*field);
      }
      double best_preset = std::numeric_limits<double>::infinity();
      for (const MethodResult* p : presets) {
        if (!p->cases[c].failed) best_preset = std::min(best_preset, p->cases[c].score.*field);
      }
      if (best_preset < best_baseline) {
        ++met_cases;
      } else {
        misses += format(" %s (best preset %s vs best baseline %s);", cases[c].name.c_str(),
                         cell(best_preset).c_str(), cell(best_baseline).c_str());
      }
    }
    out += format("- Missing-region %s below every baseline on every case in at least one preset: "
                  "%d of %zu cases, %s.%s\n",
                  label, met_cases, cases.size(), goal_word(met_cases == static_cast<int>(cases.size())),
                  misses.empty() ? "" : (" Missed on:" + misses).c_str());
  }
  if (default_preset && default_preset->failed_cases == 0) {
    for (double Score::*field : {&Score::missing_relative_rms, &Score::observed_relative_rms}) {
      const char* label = field == &Score::missing_relative_rms ? "missing-region" : "observed-region";
      bool all_below = true;
      std::string detail;
      for (const MethodResult* b : baselines) {
        if (b->failed_cases > 0) continue;
        const bool below = default_preset->mean_score.*field < b->mean_score.*field;
        all_below = all_below && below;
        detail += format(" %s %s;", b->method.c_str(), cell(b->mean_score.*field).c_str());
      }
      out += format("- Default preset (`%s`) mean %s relative RMS %s below every baseline's "
                    "mean: %s (baselines:%s)\n",
                    default_preset->method.c_str(), label,
                    cell(default_preset->mean_score.*field).c_str(), goal_word(all_below),
                    detail.c_str());
    }
  } else {
    out += "- Default preset: not measured (its fit failed).\n";
  }

  // Issue 10 goal 1: mean relative RMS <= 0.85 x the best baseline's mean, per region.
  const std::string default_name = default_preset ? default_preset->method : method_name(defaults);
  for (double Score::*field : {&Score::observed_relative_rms, &Score::missing_relative_rms}) {
    const char* region = field == &Score::observed_relative_rms ? "observed" : "missing";
    const MethodResult* best = nullptr;
    std::string detail;
    for (const MethodResult* b : issue10_baselines) {
      if (b->failed_cases > 0) {
        detail += format(" %s failed on %d cases (left out);", b->method.c_str(), b->failed_cases);
        continue;
      }
      detail += format(" %s %s;", b->method.c_str(), cell(b->mean_score.*field).c_str());
      if (!best || b->mean_score.*field < best->mean_score.*field) best = b;
    }
    if (!default_preset || default_preset->failed_cases > 0 || !best) {
      out += format("- Goal (issue 10): default preset (`%s`) mean %s-region relative RMS <= "
                    "%.2f x the best baseline's mean: **not measured** (%s)\n",
                    default_name.c_str(), region, kMeanFactor,
                    !best ? "no baseline fitted every case" : "the default fit failed on a case");
      continue;
    }
    const double own = default_preset->mean_score.*field;
    const double bound = kMeanFactor * best->mean_score.*field;
    out += format("- Goal (issue 10): default preset (`%s`) mean %s-region relative RMS %s <= "
                  "%.2f x the best baseline's mean (%s: %s; bound %s; ratio %.3g): %s "
                  "(baseline means:%s)\n",
                  default_name.c_str(), region, cell(own).c_str(), kMeanFactor,
                  best->method.c_str(), cell(best->mean_score.*field).c_str(), cell(bound).c_str(),
                  best->mean_score.*field > 0.0 ? own / best->mean_score.*field
                                                : std::numeric_limits<double>::infinity(),
                  goal_word(own <= bound), detail.c_str());
  }

  // Issue 10 goal 2: observed-region relative RMS <= 0.05 on every case.
  if (default_preset) {
    int met = 0;
    std::string misses;
    for (std::size_t c = 0; c < cases.size(); ++c) {
      const CaseResult& cr = default_preset->cases[c];
      if (!cr.failed && cr.score.observed_relative_rms <= kObservedBound) {
        ++met;
      } else {
        misses += format(" %s %s;", cases[c].name.c_str(),
                         cr.failed ? "fit failed" : cell(cr.score.observed_relative_rms).c_str());
      }
    }
    out += format("- Goal (issue 10): default preset observed-region relative RMS <= %.2f on "
                  "every case, %d of %zu: %s%s\n",
                  kObservedBound, met, cases.size(), goal_word(met == static_cast<int>(cases.size())),
                  misses.empty() ? "" : (" Missed on:" + misses).c_str());

    // Issue 10 goal 3: missing-region relative RMS <= 1.5 x the best baseline's on each case.
    met = 0;
    misses.clear();
    for (std::size_t c = 0; c < cases.size(); ++c) {
      const MethodResult* best = nullptr;
      for (const MethodResult* b : issue10_baselines) {
        if (b->cases[c].failed) continue;
        if (!best || b->cases[c].score.missing_relative_rms <
                         best->cases[c].score.missing_relative_rms) {
          best = b;
        }
      }
      const CaseResult& cr = default_preset->cases[c];
      if (!best) {
        ++met;  // nothing to compare with on this case
        continue;
      }
      const double reference = best->cases[c].score.missing_relative_rms;
      if (!cr.failed && cr.score.missing_relative_rms <= kMissingFactor * reference) {
        ++met;
      } else if (cr.failed) {
        misses += format(" %s fit failed;", cases[c].name.c_str());
      } else {
        misses += format(" %s %s vs %s: %s (x%.3g);", cases[c].name.c_str(),
                         cell(cr.score.missing_relative_rms).c_str(), best->method.c_str(),
                         cell(reference).c_str(),
                         reference > 0.0 ? cr.score.missing_relative_rms / reference
                                         : std::numeric_limits<double>::infinity());
      }
    }
    out += format("- Goal (issue 10): default preset missing-region relative RMS at most %.1fx "
                  "the best baseline's on every case, %d of %zu: %s%s\n",
                  kMissingFactor, met, cases.size(), goal_word(met == static_cast<int>(cases.size())),
                  misses.empty() ? "" : (" Missed on:" + misses).c_str());
  }

  // Issue 13: the default (standard) fit against B2, which does the same work (a tabulated NDF
  // from the same UTIA-sized tables); both timed in this run, on the same cases.
  {
    const MethodResult* b2 = nullptr;
    for (std::size_t i = 0; i < methods.size(); ++i) {
      if (methods[i].key == "b2") b2 = &results[i];
    }
    if (b2 && default_preset && b2->failed_cases == 0 && default_preset->failed_cases == 0 &&
        default_preset->mean_fit_seconds > 0.0) {
      constexpr double kFitSpeedFactor = 4.0;
      const double ratio = b2->mean_fit_seconds / default_preset->mean_fit_seconds;
      int met = 0;
      double slowest = std::numeric_limits<double>::infinity();
      for (std::size_t c = 0; c < cases.size(); ++c) {
        const double own = default_preset->cases[c].fit_time.median();
        const double other = b2->cases[c].fit_time.median();
        const double case_ratio = own > 0.0 ? other / own : 0.0;
        slowest = std::min(slowest, case_ratio);
        if (case_ratio >= kFitSpeedFactor) ++met;
      }
      out += format("- Goal (issue 13): fit time >= %.0fx faster than B2 (mean of per-case medians, "
                    "this run): default %.3f s, B2 %.3f s, %.2fx: %s (per case %d of %zu, lowest "
                    "%.2fx)\n",
                    kFitSpeedFactor, default_preset->mean_fit_seconds, b2->mean_fit_seconds, ratio,
                    goal_word(ratio >= kFitSpeedFactor), met, cases.size(), slowest);
    } else {
      out += "- Goal (issue 13): fit time >= 4x faster than B2: not measured (a fit failed or a "
             "row is missing).\n";
    }
  }

  // Issue 10 goal 4: rotation invariance of isotropic fits. Checked on every suite case whose
  // default fit reports an isotropic density, on every suite case with an isotropic truth (one
  // whose own spread under the same rotations is below kIsotropicTruthSpread) whatever its fit
  // reports, and on the extra isotropic input.
  {
    constexpr double kIsotropicTruthSpread = 1e-9;
    struct Checked {
      std::string name;
      bool isotropic_truth = false;
      const FitRecord* record = nullptr;
    };
    std::vector<Checked> checked;
    std::map<const SuiteMaterial*, bool> truth_isotropic;
    for (std::size_t c = 0; c < cases.size(); ++c) {
      const SuiteMaterial* material = cases[c].material;
      if (truth_isotropic.count(material) == 0) {
        truth_isotropic[material] = rotation_spread(*material->truth).worst < kIsotropicTruthSpread;
      }
      const FitRecord* rec = default_records[c];
      const bool iso_truth = truth_isotropic[material];
      if (iso_truth || (rec && rec->result.diagnostics.isotropic)) {
        checked.push_back({cases[c].name, iso_truth, rec});
      }
    }
    {
      const auto it = extra_log->find(&extra_cases[0].table);
      checked.push_back({extra_cases[0].name,
                         rotation_spread(*extra_material.truth).worst < kIsotropicTruthSpread,
                         it == extra_log->end() ? nullptr : &it->second});
    }
    std::string per_fit, choices;
    int iso_truths = 0, chose_isotropic = 0, measured = 0;
    bool all_fitted = true;
    RotationSpread worst;
    std::string worst_name;
    for (const Checked& k : checked) {
      const bool ok = k.record && k.record->brdf;
      if (k.isotropic_truth) {
        ++iso_truths;
        if (ok && k.record->result.diagnostics.isotropic) ++chose_isotropic;
        choices += format(" %s %s;", k.name.c_str(),
                          !ok ? "fit failed"
                              : (k.record->result.diagnostics.isotropic ? "isotropic"
                                                                        : "anisotropic"));
      }
      if (!ok) {
        all_fitted = false;
        per_fit += format(" %s fit failed;", k.name.c_str());
        continue;
      }
      const RotationSpread s = rotation_spread(*k.record->brdf);
      ++measured;
      per_fit += format(" %s (%s) %.2g %%;", k.name.c_str(),
                        k.record->result.diagnostics.isotropic ? "isotropic" : "anisotropic",
                        100.0 * s.worst);
      if (measured == 1 || s.worst > worst.worst) {
        worst = s;
        worst_name = k.name;
      }
    }
    out += format("- Auto isotropy (default options) on the isotropic inputs (suite cases whose "
                  "truth is rotation invariant, and iso-gold+noise: %s, UTIA sampling, suite "
                  "noise): chose isotropic on %d of %d:%s",
                  extra_description, chose_isotropic, iso_truths, choices.c_str());
    if (!extra_result.cases.empty() && !extra_result.cases[0].failed) {
      const Score& s = extra_result.cases[0].score;
      out += format(" (iso-gold+noise scores: observed rel %s, missing rel %s)",
                    cell(s.observed_relative_rms).c_str(), cell(s.missing_relative_rms).c_str());
    }
    out += "\n";
    if (measured == 0) {
      out += "- Goal (issue 10): isotropic inputs, relative spread of f under rotation about the "
             "normal <= 1 %: **not measured** (no fit to check)\n";
    } else {
      const bool met = all_fitted && worst.worst <= kRotationSpreadBound;
      out += format("- Goal (issue 10): isotropic inputs, relative spread (max - min) / max of f "
                    "under %d rotations about the normal (r x %.4g deg) at %zu (theta_i, "
                    "theta_o, delta_phi) configurations <= %.0f %%: worst %.2g %% (%s, theta_i "
                    "%.0f, theta_o %.0f, delta_phi %.0f deg, channel %s) over %d fits:%s %s\n",
                    kRotations, kRotationStepDeg, worst.configurations,
                    100.0 * kRotationSpreadBound, 100.0 * worst.worst, worst_name.c_str(),
                    worst.theta_i_deg, worst.theta_o_deg, worst.delta_phi_deg,
                    channel_name(worst.channel), measured, per_fit.c_str(), goal_word(met));
    }
  }
  out += format("\nRun time of this section: %.0f s.\n\n", now_seconds() - start);
  write_text_file(cli.fragments + "/accuracy.md", out);
  std::printf("%s", out.c_str());
  return 0;
}
