// bench_accuracy: the baselines and brdfmap side by side on the fixed suite (issue 6):
// per case and on average, observed- and missing-region error (METHOD.md section 5), fit time
// (median of repeated runs) and parameter count; brdfmap in each missing-data mode, each density
// form, each quality preset and with the paper's printed appendix update. States the accuracy
// goals as met or missed.
//
// Usage: bench_accuracy --fragments DIR --plots DIR [--quick]
// Writes DIR/accuracy.md and DIR/accuracy.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "baselines/ggx_baseline.h"
#include "baselines/interpolation_baseline.h"
#include "baselines/tabulated_ndf_baseline.h"
#include "common/bench_cli.h"
#include "common/bench_support.h"
#include "fit/fitter.h"
#include "suite/suite_runner.h"

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

struct MethodSpec {
  std::string name;
  bool baseline = false;
  bool preset = false;   ///< one of the draft/standard/high runs with default mode and form
  bool is_default = false;
  FitFunction fit;
};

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

std::string method_name(const FitOptions& o) {
  std::string name = format("brdfmap %s %s %s", to_string(o.quality), to_string(o.missing_mode),
                            to_string(o.density_form));
  if (o.printed_appendix_update) name += " printed-appendix";
  return name;
}

std::string cell(double v) { return std::isfinite(v) ? format("%.4f", v) : "—"; }

}  // namespace

int main(int argc, char** argv) {
  const BenchCli cli = parse_bench_cli(argc, argv);
  const std::vector<SuiteMaterial> materials = suite_materials();
  std::vector<SuiteCase> cases = suite_cases(materials);
  if (cli.quick) cases.resize(2);
  const std::vector<TruthValues> truths = suite_truths(cases);

  std::vector<MethodSpec> methods;
  std::vector<std::string> unavailable;
  if (interpolation_baseline_available()) {
    methods.push_back({"B1 interpolation, theta clamped", true, false, false,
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
  methods.push_back({"B2 tabulated NDF, no prior", true, false, false, [](const BrdfTable& table) {
                       FittedModel m;
                       TabulatedNdfModel model = fit_tabulated_ndf(table);
                       m.parameter_count = model.parameter_count();
                       m.brdf = std::make_shared<TabulatedNdfBrdf>(std::move(model));
                       return m;
                     }});
  methods.push_back({"B3 GGX+Lambert LM, log residual", true, false, false,
                     ggx_fit(GgxResidual::log_cosine)});
  if (cli.all_baselines) {
    methods.push_back({"B3b GGX+Lambert LM, cos residual", true, false, false,
                       ggx_fit(GgxResidual::cosine_weighted)});
  }

  const FitOptions defaults;
  for (Quality q : {Quality::draft, Quality::standard, Quality::high}) {
    FitOptions o = defaults;
    o.quality = q;
    methods.push_back({method_name(o), false, true, q == defaults.quality,
                       brdfmap_fit_function(o)});
  }
  for (MissingMode mode : {MissingMode::prior, MissingMode::em, MissingMode::both}) {
    for (DensityForm form :
         {DensityForm::separable, DensityForm::slope_space, DensityForm::projected_disk}) {
      FitOptions o = defaults;
      o.missing_mode = mode;
      o.density_form = form;
      if (mode == defaults.missing_mode && form == defaults.density_form) continue;  // a preset row
      methods.push_back({method_name(o), false, false, false, brdfmap_fit_function(o)});
    }
  }
  {
    FitOptions o = defaults;  // the paper's configuration, with and without its printed typo
    o.missing_mode = MissingMode::prior;
    o.density_form = DensityForm::separable;
    o.printed_appendix_update = true;
    methods.push_back({method_name(o), false, false, false, brdfmap_fit_function(o)});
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

  // CSV of everything.
  std::string csv = "method,case,observed_rel_rms,missing_rel_rms,observed_log_rms,missing_log_rms,"
                    "fit_seconds,runs,parameters,failed,note\n";
  for (const MethodResult& r : results) {
    for (const CaseResult& c : r.cases) {
      std::string note = c.note;
      std::replace(note.begin(), note.end(), ',', ';');
      csv += format("%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%zu,%ld,%d,%s\n", r.method.c_str(),
                    c.case_name.c_str(), c.score.observed_relative_rms,
                    c.score.missing_relative_rms, c.score.observed_log_rms,
                    c.score.missing_log_rms, c.fit_time.median(), c.fit_time.seconds.size(),
                    c.parameter_count, c.failed ? 1 : 0, note.c_str());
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
         "differences (log), METHOD.md section 5. Fit times are medians of 3 runs when the first "
         "is under 0.5 s, else single runs, on one thread; full per-case numbers in `accuracy.csv` next to this report.\n\n";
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

  // Goals.
  std::vector<const MethodResult*> baselines, presets;
  const MethodResult* default_preset = nullptr;
  for (std::size_t i = 0; i < methods.size(); ++i) {
    if (methods[i].baseline) baselines.push_back(&results[i]);
    if (methods[i].preset) presets.push_back(&results[i]);
    if (methods[i].is_default) default_preset = &results[i];
  }
  out += "### Accuracy goals\n\n";
  out += "Baselines compared against: every baseline row above.\n\n";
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
  out += "\n";
  write_text_file(cli.fragments + "/accuracy.md", out);
  std::printf("%s", out.c_str());
  return 0;
}
