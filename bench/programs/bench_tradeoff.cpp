// bench_tradeoff: what accuracy costs in time (issue 6). Sweeps the fit's time knobs one at a
// time around the `standard` preset -- (theta_h, phi_h) grid resolution, M = N, inner and outer
// iteration caps, the outer tolerance -- plus the three presets and two mixed settings, fits
// the whole suite with each, and plots mean error against mean fit time (log axes) with the
// Pareto front and the presets marked.
//
// Usage: bench_tradeoff --fragments DIR --plots DIR [--quick]
// Writes DIR/tradeoff.md, DIR/tradeoff.csv, plots/pareto_missing.png, plots/pareto_observed.png.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "common/bench_cli.h"
#include "common/bench_support.h"
#include "plot/scatter_plot.h"
#include "suite/suite_runner.h"

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

struct Setting {
  std::string knob;   ///< which knob this point varies ("preset" for the presets)
  std::string label;  ///< value of the knob
  FitOptions options;
  bool preset = false;
};

struct Point {
  const Setting* setting;
  MethodResult result;
  double seconds() const { return result.mean_fit_seconds; }
};

/// Indices of the points on the lower-left Pareto front of (time, error), sorted by time.
std::vector<std::size_t> pareto_front(const std::vector<double>& time,
                                      const std::vector<double>& error) {
  std::vector<std::size_t> order(time.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return time[a] < time[b] || (time[a] == time[b] && error[a] < error[b]);
  });
  std::vector<std::size_t> front;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i : order) {
    if (!std::isfinite(error[i])) continue;
    if (error[i] < best) {
      front.push_back(i);
      best = error[i];
    }
  }
  return front;
}

}  // namespace

int main(int argc, char** argv) {
  const BenchCli cli = parse_bench_cli(argc, argv);
  const std::vector<SuiteMaterial> materials = suite_materials();
  std::vector<SuiteCase> cases = suite_cases(materials);
  if (cli.quick) cases.resize(2);
  const std::vector<TruthValues> truths = suite_truths(cases);

  const FitOptions standard;  // the default preset, default mode and form
  std::vector<Setting> settings;
  for (Quality q : {Quality::draft, Quality::standard, Quality::high}) {
    FitOptions o = standard;
    o.quality = q;
    settings.push_back({"preset", to_string(q), o, true});
  }
  const std::vector<std::pair<int, int>> grids =
      cli.quick ? std::vector<std::pair<int, int>>{{24, 24}}
                : std::vector<std::pair<int, int>>{{24, 24}, {48, 36}, {128, 96}};
  for (auto [theta_bins, phi_bins] : grids) {
    FitOptions o = standard;
    o.theta_bins = theta_bins;
    o.phi_bins = phi_bins;
    settings.push_back({"grid", format("%dx%d", theta_bins, phi_bins), o});
  }
  for (int mn : cli.quick ? std::vector<int>{8} : std::vector<int>{8, 12, 24}) {
    FitOptions o = standard;
    o.m_components = mn;
    o.n_components = mn;
    settings.push_back({"M=N", std::to_string(mn), o});
  }
  for (int inner : cli.quick ? std::vector<int>{30} : std::vector<int>{15, 30, 400}) {
    FitOptions o = standard;
    o.max_inner_iterations = inner;
    settings.push_back({"inner cap", std::to_string(inner), o});
  }
  for (int outer : cli.quick ? std::vector<int>{1} : std::vector<int>{1, 2}) {
    FitOptions o = standard;
    o.max_outer_iterations = outer;
    settings.push_back({"outer cap", std::to_string(outer), o});
  }
  for (double tol : cli.quick ? std::vector<double>{1e-2} : std::vector<double>{1e-2, 1e-3}) {
    FitOptions o = standard;
    o.tolerance = tol;
    settings.push_back({"tolerance", format("%g", tol), o});
  }
  if (!cli.quick) {
    FitOptions cheap = standard;
    cheap.quality = Quality::draft;
    cheap.m_components = cheap.n_components = 8;
    cheap.max_outer_iterations = 2;
    settings.push_back({"mixed", "draft, M=N=8, outer 2", cheap});
    FitOptions rich = standard;
    rich.m_components = rich.n_components = 24;
    rich.theta_bins = 96;
    rich.phi_bins = 72;
    settings.push_back({"mixed", "standard, M=N=24, grid 96x72", rich});
  }

  RepeatPolicy policy;
  policy.repeats = cli.quick ? 1 : 3;
  policy.repeat_below_seconds = 0.25;
  std::vector<Point> points;
  for (const Setting& s : settings) {
    points.push_back({&s, run_method(s.knob + " " + s.label, brdfmap_fit_function(s.options),
                                     cases, truths, policy, [](const std::string& line) {
                                       std::fprintf(stderr, "%s\n", line.c_str());
                                     })});
  }

  std::string csv = "knob,value,preset,mean_fit_seconds,observed_rel_rms,missing_rel_rms,"
                    "observed_log_rms,missing_log_rms,failed_cases\n";
  MarkdownTable table({"knob", "value", "fit s", "observed rel", "missing rel", "observed log",
                       "missing log", "failed"});
  std::vector<double> time, missing, observed;
  for (const Point& p : points) {
    const bool ok = p.result.failed_cases < static_cast<int>(p.result.cases.size());
    const double nan = std::numeric_limits<double>::quiet_NaN();
    time.push_back(p.seconds());
    missing.push_back(ok ? p.result.mean_score.missing_relative_rms : nan);
    observed.push_back(ok ? p.result.mean_score.observed_relative_rms : nan);
    csv += format("%s,%s,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%d\n", csv_field(p.setting->knob).c_str(),
                  csv_field(p.setting->label).c_str(), p.setting->preset ? 1 : 0, p.seconds(),
                  p.result.mean_score.observed_relative_rms, p.result.mean_score.missing_relative_rms,
                  p.result.mean_score.observed_log_rms, p.result.mean_score.missing_log_rms,
                  p.result.failed_cases);
    auto cell = [&](double v) { return ok ? format("%.4f", v) : std::string("—"); };
    table.add_row({p.setting->knob, p.setting->label, ok ? format("%.3f", p.seconds()) : "—",
                   cell(p.result.mean_score.observed_relative_rms),
                   cell(p.result.mean_score.missing_relative_rms),
                   cell(p.result.mean_score.observed_log_rms),
                   cell(p.result.mean_score.missing_log_rms),
                   std::to_string(p.result.failed_cases)});
  }
  write_text_file(cli.fragments + "/tradeoff.csv", csv);

  std::string out = "## Accuracy-time trade-off\n\n";
  out += "Each row changes one knob of the default options (`standard` preset, default missing "
         "mode and density form) unless it is a preset or marked mixed; errors and fit times are "
         "means over the " + std::to_string(cases.size()) + " suite cases (fit times: per-case "
         "medians of up to 3 runs, one thread). Knobs not exposed by FitOptions and therefore not "
         "swept: the R_s candidate grid, the g-table resolution and quadrature order used inside "
         "the fit, float vs double.\n\n";
  out += table.str() + "\n";

  auto plot_front = [&](const std::vector<double>& error, const char* what, const char* file) {
    const std::vector<std::size_t> front = pareto_front(time, error);
    PlotSpec plot;
    plot.title = std::string("Fit time vs ") + what + " (mean over the suite)";
    plot.x_label = "mean fit time, s";
    plot.y_label = std::string("mean ") + what;
    PlotSeries all{"settings", {}, {}, palette_colour(0), false, 3, {}};
    PlotSeries front_series{"Pareto front", {}, {}, palette_colour(3), true, 2, {}};
    PlotSeries preset_series{"presets", {}, {}, palette_colour(2), false, 6, {}};
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!std::isfinite(error[i])) continue;
      all.x.push_back(time[i]);
      all.y.push_back(error[i]);
      if (points[i].setting->preset) {
        preset_series.x.push_back(time[i]);
        preset_series.y.push_back(error[i]);
        preset_series.labels.push_back(points[i].setting->label);
      }
    }
    for (std::size_t i : front) {
      front_series.x.push_back(time[i]);
      front_series.y.push_back(error[i]);
    }
    plot.series = {all, front_series, preset_series};
    write_plot_png(cli.plots + "/" + file, plot);
    std::string text = format("**%s.** Pareto front:", what);
    for (std::size_t i : front) {
      text += format(" %s %s (%.3f s, %.4f);", points[i].setting->knob.c_str(),
                     points[i].setting->label.c_str(), time[i], error[i]);
    }
    text += "\n\nPresets against the front (ratio of the preset's error to the best error of any "
            "setting that is no slower; 1.00 = on the front):\n\n";
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!points[i].setting->preset || !std::isfinite(error[i])) continue;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < points.size(); ++j) {
        if (time[j] <= time[i] && std::isfinite(error[j])) best = std::min(best, error[j]);
      }
      text += format("- `%s`: %.3f s, %.4f, ratio %.2f\n", points[i].setting->label.c_str(),
                     time[i], error[i], error[i] / best);
    }
    text += std::string("\n![") + what + "](plots/" + file + ")\n\n";
    return text;
  };
  out += plot_front(missing, "missing-region relative RMS", "pareto_missing.png");
  out += plot_front(observed, "observed-region relative RMS", "pareto_observed.png");
  write_text_file(cli.fragments + "/tradeoff.md", out);
  std::printf("%s", out.c_str());
  return 0;
}
