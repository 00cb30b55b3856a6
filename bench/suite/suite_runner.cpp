#include "suite/suite_runner.h"

#include "fit/fitter.h"
#include "model/fitted_brdf.h"
#include "model/measured_response.h"

namespace brdfmap::bench {

std::vector<TruthValues> suite_truths(const std::vector<SuiteCase>& cases) {
  std::vector<TruthValues> out;
  for (const SuiteCase& c : cases) out.push_back(evaluate_truth(c.material->truth, kMissingThetaDeg));
  return out;
}

MethodResult run_method(const std::string& name, const FitFunction& fit,
                        const std::vector<SuiteCase>& cases,
                        const std::vector<TruthValues>& truths, const RepeatPolicy& policy,
                        const std::function<void(const std::string&)>& progress) {
  MethodResult result;
  result.method = name;
  int scored = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    CaseResult cr;
    cr.case_name = cases[i].name;
    FittedModel model;
    double start = now_seconds();
    try {
      model = fit(cases[i].table);
    } catch (const std::exception& e) {
      model.brdf.reset();
      model.note = e.what();
    }
    cr.fit_time.seconds.push_back(now_seconds() - start);
    if (model.brdf && cr.fit_time.seconds[0] < policy.repeat_below_seconds) {
      for (int r = 1; r < policy.repeats; ++r) {
        start = now_seconds();
        fit(cases[i].table);
        cr.fit_time.seconds.push_back(now_seconds() - start);
      }
    }
    cr.parameter_count = model.parameter_count;
    cr.note = model.note;
    if (!model.brdf) {
      cr.failed = true;
      ++result.failed_cases;
    } else {
      cr.score = score_model(*model.brdf, truths[i]);  // not timed
      result.mean_score.observed_relative_rms += cr.score.observed_relative_rms;
      result.mean_score.missing_relative_rms += cr.score.missing_relative_rms;
      result.mean_score.observed_log_rms += cr.score.observed_log_rms;
      result.mean_score.missing_log_rms += cr.score.missing_log_rms;
      result.mean_fit_seconds += cr.fit_time.median();
      result.mean_parameter_count += static_cast<double>(cr.parameter_count);
      ++scored;
    }
    if (progress) {
      progress(format("%-28s %-16s obs %.4f miss %.4f  log %.4f/%.4f  %.3fs (n=%zu) %s",
                      name.c_str(), cr.case_name.c_str(), cr.score.observed_relative_rms,
                      cr.score.missing_relative_rms, cr.score.observed_log_rms,
                      cr.score.missing_log_rms, cr.fit_time.median(), cr.fit_time.seconds.size(),
                      cr.failed ? ("FAILED: " + cr.note).c_str() : ""));
    }
    result.cases.push_back(std::move(cr));
  }
  if (scored > 0) {
    result.mean_score.observed_relative_rms /= scored;
    result.mean_score.missing_relative_rms /= scored;
    result.mean_score.observed_log_rms /= scored;
    result.mean_score.missing_log_rms /= scored;
    result.mean_fit_seconds /= scored;
    result.mean_parameter_count /= scored;
  }
  return result;
}

long brdfmap_parameter_count(const FitParameters& parameters) {
  long count = 6;
  for (const DensityParameters& lobe : parameters.lobes) {
    count += static_cast<long>(lobe.u.weights.size() + lobe.v.weights.size()) + 5;
    if (lobe.form != DensityForm::separable) count += 1;  // phi0 of the rotated forms
  }
  if (parameters.response.blurred()) count += 1;  // the spot's sigma
  if (parameters.response.tilted()) count += 2;   // the sample normal's x, y
  return count;
}

FitFunction brdfmap_fit_function(const FitOptions& options) {
  return [options](const BrdfTable& table) {
    FittedModel model;
    const FitResult fit = fit_brdf(table, options);
    if (fit.diagnostics.status == FitStatus::failed) {
      model.note = fit.diagnostics.reason;
      return model;
    }
    // Scored against measured values: the material as the instrument reads it.
    model.brdf = as_measured(fit.parameters);
    model.parameter_count = brdfmap_parameter_count(fit.parameters);
    if (fit.diagnostics.status == FitStatus::iteration_cap) model.note = "iteration cap";
    return model;
  };
}

}  // namespace brdfmap::bench
