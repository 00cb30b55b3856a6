// bench_djbrdf: brdfmap against dj_brdf's tabular_anisotropic (baselines/dj_brdf_peer.h) on
// the suite's 8 tables, both fitted in this run, one after the other per case: CPU time of each
// fit (the process's user + system time around the call: brdfmap's fit may use threads, so wall
// time alone would flatter it), the ratio, and the accuracy of both on the suite's dense
// directions (scoring.h: observed and missing region, relative and log RMS).
// Built only when bench/CMakeLists.txt was configured with BRDFMAP_DJ_BRDF (a dj_brdf checkout).
// Usage: bench_djbrdf [--fragments DIR] [--plots DIR] [--quick]; writes DIR/djbrdf.md.
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "baselines/dj_brdf_peer.h"
#include "common/bench_cli.h"
#include "common/bench_support.h"
#include "fit/fit_options.h"
#include "suite/material_suite.h"
#include "suite/suite_runner.h"

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

constexpr int kElevationRes = 32;
constexpr int kAzimuthalRes = 64;
constexpr double kSpeedGoal = 4.0;  ///< issue 29: brdfmap >= 4x faster than dj_brdf 32 x 64

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// CPU seconds of every call of a fit, per table.
using CpuLog = std::map<const BrdfTable*, std::vector<double>>;

FitFunction timed_on_cpu(FitFunction fit, CpuLog& log) {
  return [fit = std::move(fit), &log](const BrdfTable& table) {
    const double start = process_cpu_seconds();
    FittedModel model = fit(table);
    log[&table].push_back(process_cpu_seconds() - start);
    return model;
  };
}

std::string error_cell(double v) { return v != 0.0 && v < 1e-3 ? format("%.1e", v) : format("%.4f", v); }

/// The arithmetic means of the cases' errors over those that did not fail (as run_method's).
Score mean_score_of(const std::vector<CaseResult>& results) {
  Score mean;
  int scored = 0;
  for (const CaseResult& r : results) {
    if (r.failed) continue;
    mean.observed_relative_rms += r.score.observed_relative_rms;
    mean.missing_relative_rms += r.score.missing_relative_rms;
    mean.observed_log_rms += r.score.observed_log_rms;
    mean.missing_log_rms += r.score.missing_log_rms;
    ++scored;
  }
  if (scored > 0) {
    mean.observed_relative_rms /= scored;
    mean.missing_relative_rms /= scored;
    mean.observed_log_rms /= scored;
    mean.missing_log_rms /= scored;
  }
  return mean;
}

}  // namespace

int main(int argc, char** argv) {
  const BenchCli cli = parse_bench_cli(argc, argv);
  const std::vector<SuiteMaterial> materials = suite_materials();
  const std::vector<SuiteCase> cases = suite_cases(materials);
  const std::vector<TruthValues> truths = suite_truths(cases);
  // Each fit is timed 3 times (1 in a quick run), the median kept, as bench_accuracy does.
  const RepeatPolicy policy{cli.quick ? 1 : 3, 1e9};
  CpuLog brdfmap_cpu, dj_cpu;
  auto progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  const FitFunction brdfmap_fit = timed_on_cpu(brdfmap_fit_function(FitOptions{}), brdfmap_cpu);
  const FitFunction dj_fit = timed_on_cpu(
      [](const BrdfTable& table) {
        FittedModel model;
        model.brdf = fit_dj_brdf_tabular(table, kElevationRes, kAzimuthalRes);
        model.parameter_count = 2L * kElevationRes * kAzimuthalRes;  // p22 and sigma tables
        return model;
      },
      dj_cpu);
  // Case after case, both methods on each before the next (a change of the machine's load during
  // the run then weighs on both sides of a ratio alike), the first method alternating.
  std::vector<CaseResult> brdfmap_cases, dj_cases;
  std::vector<double> brdfmap_seconds, dj_seconds;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::vector<SuiteCase> one{cases[i]};
    const std::vector<TruthValues> truth{truths[i]};
    const auto run_brdfmap = [&] {
      brdfmap_cases.push_back(run_method("brdfmap standard", brdfmap_fit, one, truth, policy, progress).cases[0]);
      brdfmap_seconds.push_back(median_of(brdfmap_cpu[&one[0].table]));
    };
    const auto run_dj = [&] {
      dj_cases.push_back(run_method(format("dj_brdf tabular_anisotropic %d x %d", kElevationRes, kAzimuthalRes),
                                    dj_fit, one, truth, policy, progress)
                             .cases[0]);
      dj_seconds.push_back(median_of(dj_cpu[&one[0].table]));
    };
    if (i % 2 == 0) {
      run_brdfmap();
      run_dj();
    } else {
      run_dj();
      run_brdfmap();
    }
  }
  const Score brdfmap_mean = mean_score_of(brdfmap_cases);
  const Score dj_mean = mean_score_of(dj_cases);

  std::string out = "## dj_brdf as a peer\n\n";
  out += format(
      "dj_brdf (Dupuy; public domain, `dj_brdf.h` compiled from the checkout named by "
      "`BRDFMAP_DJ_BRDF`, float precision, its defaults) builds `tabular_anisotropic` at %d x %d "
      "from the table seen through its clamped interpolation (B1): a microfacet BRDF with "
      "tabulated p22 and sigma and a fitted Fresnel, no diffuse term. brdfmap fits the default "
      "preset (`standard`). Both run in this process, case after case (both on a case before the "
      "next, the first of the two alternating); CPU seconds are the "
      "process's user + system time around each fit call (median of %d), the ratio is dj_brdf's "
      "over brdfmap's. Errors are the suite's (relative RMS over the observed and the missing "
      "region of the dense directions).\n\n",
      kElevationRes, kAzimuthalRes, policy.repeats);
  MarkdownTable table({"case", "brdfmap cpu, s", "dj_brdf cpu, s", "dj_brdf / brdfmap",
                       "brdfmap observed", "brdfmap missing", "dj_brdf observed",
                       "dj_brdf missing"});
  int faster = 0;
  double lowest_ratio = 1e300;
  std::vector<double> ratios;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const double b = brdfmap_seconds[i];
    const double d = dj_seconds[i];
    const double ratio = b > 0.0 ? d / b : 0.0;
    ratios.push_back(ratio);
    lowest_ratio = std::min(lowest_ratio, ratio);
    faster += ratio >= kSpeedGoal ? 1 : 0;
    const Score& sb = brdfmap_cases[i].score;
    const Score& sd = dj_cases[i].score;
    table.add_row({cases[i].name, format("%.3f", b), format("%.3f", d), format("%.2fx", ratio),
                   error_cell(sb.observed_relative_rms), error_cell(sb.missing_relative_rms),
                   error_cell(sd.observed_relative_rms), error_cell(sd.missing_relative_rms)});
  }
  table.add_row({"mean", "", "", format("median %.2fx", median_of(ratios)),
                 error_cell(brdfmap_mean.observed_relative_rms),
                 error_cell(brdfmap_mean.missing_relative_rms),
                 error_cell(dj_mean.observed_relative_rms),
                 error_cell(dj_mean.missing_relative_rms)});
  out += table.str() + "\n";
  const bool accurate = brdfmap_mean.observed_relative_rms < dj_mean.observed_relative_rms &&
                        brdfmap_mean.missing_relative_rms < dj_mean.missing_relative_rms;
  out += format("Goal (issue 29): brdfmap's fit >= %.0fx faster than dj_brdf %d x %d in CPU time "
                "on every suite table, in one run: %d of %zu (lowest %.2fx, median %.2fx), %s.\n\n",
                kSpeedGoal, kElevationRes, kAzimuthalRes, faster, cases.size(), lowest_ratio,
                median_of(ratios), goal_word(faster == static_cast<int>(cases.size())));
  out += format("brdfmap's mean relative RMS below dj_brdf's in both regions (observed %s vs %s, "
                "missing %s vs %s): %s.\n\n",
                error_cell(brdfmap_mean.observed_relative_rms).c_str(),
                error_cell(dj_mean.observed_relative_rms).c_str(),
                error_cell(brdfmap_mean.missing_relative_rms).c_str(),
                error_cell(dj_mean.missing_relative_rms).c_str(), accurate ? "yes" : "no");
  write_text_file(cli.fragments + "/djbrdf.md", out);
  std::printf("%s", out.c_str());
  return 0;
}
