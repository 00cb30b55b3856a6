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
  const MethodResult brdfmap = run_method(
      "brdfmap standard", timed_on_cpu(brdfmap_fit_function(FitOptions{}), brdfmap_cpu), cases,
      truths, policy, progress);
  const MethodResult dj = run_method(
      format("dj_brdf tabular_anisotropic %d x %d", kElevationRes, kAzimuthalRes),
      timed_on_cpu(
          [](const BrdfTable& table) {
            FittedModel model;
            model.brdf = fit_dj_brdf_tabular(table, kElevationRes, kAzimuthalRes);
            model.parameter_count = 2L * kElevationRes * kAzimuthalRes;  // p22 and sigma tables
            return model;
          },
          dj_cpu),
      cases, truths, policy, progress);

  std::string out = "## dj_brdf as a peer\n\n";
  out += format(
      "dj_brdf (Dupuy; public domain, `dj_brdf.h` compiled from the checkout named by "
      "`BRDFMAP_DJ_BRDF`, float precision, its defaults) builds `tabular_anisotropic` at %d x %d "
      "from the table seen through its clamped interpolation (B1): a microfacet BRDF with "
      "tabulated p22 and sigma and a fitted Fresnel, no diffuse term. brdfmap fits the default "
      "preset (`standard`). Both run in this process, case after case; CPU seconds are the "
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
    const double b = median_of(brdfmap_cpu[&cases[i].table]);
    const double d = median_of(dj_cpu[&cases[i].table]);
    const double ratio = b > 0.0 ? d / b : 0.0;
    ratios.push_back(ratio);
    lowest_ratio = std::min(lowest_ratio, ratio);
    faster += ratio >= kSpeedGoal ? 1 : 0;
    const Score& sb = brdfmap.cases[i].score;
    const Score& sd = dj.cases[i].score;
    table.add_row({cases[i].name, format("%.3f", b), format("%.3f", d), format("%.2fx", ratio),
                   error_cell(sb.observed_relative_rms), error_cell(sb.missing_relative_rms),
                   error_cell(sd.observed_relative_rms), error_cell(sd.missing_relative_rms)});
  }
  table.add_row({"mean", "", "", format("median %.2fx", median_of(ratios)),
                 error_cell(brdfmap.mean_score.observed_relative_rms),
                 error_cell(brdfmap.mean_score.missing_relative_rms),
                 error_cell(dj.mean_score.observed_relative_rms),
                 error_cell(dj.mean_score.missing_relative_rms)});
  out += table.str() + "\n";
  const bool accurate = brdfmap.mean_score.observed_relative_rms < dj.mean_score.observed_relative_rms &&
                        brdfmap.mean_score.missing_relative_rms < dj.mean_score.missing_relative_rms;
  out += format("Goal (issue 29): brdfmap's fit >= %.0fx faster than dj_brdf %d x %d in CPU time "
                "on every suite table, in one run: %d of %zu (lowest %.2fx, median %.2fx), %s.\n\n",
                kSpeedGoal, kElevationRes, kAzimuthalRes, faster, cases.size(), lowest_ratio,
                median_of(ratios), goal_word(faster == static_cast<int>(cases.size())));
  out += format("brdfmap's mean relative RMS below dj_brdf's in both regions (observed %s vs %s, "
                "missing %s vs %s): %s.\n\n",
                error_cell(brdfmap.mean_score.observed_relative_rms).c_str(),
                error_cell(dj.mean_score.observed_relative_rms).c_str(),
                error_cell(brdfmap.mean_score.missing_relative_rms).c_str(),
                error_cell(dj.mean_score.missing_relative_rms).c_str(), accurate ? "yes" : "no");
  write_text_file(cli.fragments + "/djbrdf.md", out);
  std::printf("%s", out.c_str());
  return 0;
}
