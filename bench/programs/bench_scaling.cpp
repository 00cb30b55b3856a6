// bench_scaling: how the cost grows (issue 6).
//   * EM iteration time vs M * N, separable (O(G (M + N))) against the direct O(G M N)
//     reference of the same update, with the fitted growth exponents; goal (issue 3):
//     separable >= 20x direct at M = N = 24.
//   * EM iteration time vs grid cells G at M = N = 16.
//   * Fit time and peak memory vs sample count, from UTIA size (82,944 direction pairs,
//     248,832 values) to MERL size (1,458,000 pairs), each fit in a child process pinned to one
//     core so ru_maxrss is that fit's own peak.
//   * UTIA-sized `standard` fit on one core (goal, issue 3: < 1 s), per suite material.
//
// Usage: bench_scaling --fragments DIR --plots DIR [--quick]
//        bench_scaling --child-fit PAIRS        (internal: one fit, prints key=value lines)
//        bench_scaling --child-utia REPEATS     (internal: UTIA fits per material)
// Writes DIR/scaling.md, plots/em_scaling.png, plots/fit_scaling.png.
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/bench_cli.h"
#include "common/bench_support.h"
#include "fit/em_fitter.h"
#include "fit/fitter.h"
#include "fit/observed_distribution.h"
#include "plot/scatter_plot.h"
#include "suite/material_suite.h"

extern char** environ;

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

/// Seconds a child may run before it is stopped (SIGALRM), so a slow fit cannot stall the run.
constexpr unsigned kChildTimeLimitSeconds = 180;

void pin_to_one_core() {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(0, &set);
  sched_setaffinity(0, sizeof set, &set);  // best effort: timing stays valid without it
}

/// A synthetic cell-mass matrix with a lobe near the pole that varies with phi.
Eigen::MatrixXd lobe_masses(const DistributionGrid& grid) {
  Eigen::MatrixXd mass(grid.a_count(), grid.b_count());
  for (int i = 0; i < grid.a_count(); ++i) {
    for (int j = 0; j < grid.b_count(); ++j) {
      const double theta = grid.a_nodes[i], phi = grid.b_nodes[j];
      const double width = 0.15 + 0.1 * std::cos(2.0 * phi);
      mass(i, j) = std::exp(-0.5 * theta * theta / (width * width)) * grid.a_widths[i] *
                   grid.b_widths[j] * (theta >= 0.0 ? 1.0 : 0.0) + 1e-6;
    }
  }
  return mass / mass.sum();
}

/// Median seconds of one EM iteration (repeated until ~0.3 s or `max_repeats`).
double time_em_iteration(const DistributionGrid& grid, const Eigen::MatrixXd& mass, int mn,
                         bool direct, int max_repeats) {
  const EmState start = initial_em_state(grid, mass, mn, mn);
  std::vector<double> times;
  double total = 0.0;
  while (static_cast<int>(times.size()) < max_repeats && (times.size() < 3 || total < 0.3)) {
    const double t0 = now_seconds();
    const EmState next = direct ? em_iteration_direct(grid, mass, start, 0.05, false)
                                : em_iteration(grid, mass, start, 0.05, false);
    const double dt = now_seconds() - t0;
    // Why: keep the result observable so the iteration cannot be optimised away.
    if (!std::isfinite(next.rho_s)) std::fprintf(stderr, "non-finite rho_s\n");
    times.push_back(dt);
    total += dt;
  }
  return median_of(times);
}

/// Random direction pairs with theta <= 75 deg (uniform in cos theta and phi), fixed seed.
SynthGrid scattered_pairs(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double cos_min = std::cos(degrees_to_radians(kMissingThetaDeg));
  std::vector<DirectionPair> pairs(count);
  for (DirectionPair& p : pairs) {
    p.theta_i = std::acos(1.0 - unit(rng) * (1.0 - cos_min));
    p.phi_i = kTwoPi * unit(rng);
    p.theta_o = std::acos(1.0 - unit(rng) * (1.0 - cos_min));
    p.phi_o = kTwoPi * unit(rng);
  }
  return SynthGrid::scattered(std::move(pairs));
}

double self_peak_bytes() { return peak_rss_bytes(); }

int child_fit(std::size_t pairs) {
  pin_to_one_core();
  alarm(kChildTimeLimitSeconds);
  const std::vector<SuiteMaterial> materials = suite_materials();
  const BrdfTable table = sample_case(*materials[1].truth, scattered_pairs(pairs, 77), false, 78);
  std::printf("table_rss=%.0f\n", self_peak_bytes());
  const double t0 = now_seconds();
  const FitResult fit = fit_brdf(table, FitOptions{});
  std::printf("fit_seconds=%.6f\nstatus=%s\npeak_rss=%.0f\n", now_seconds() - t0,
              to_string(fit.diagnostics.status), self_peak_bytes());
  return 0;
}

int child_utia(int repeats) {
  pin_to_one_core();
  alarm(kChildTimeLimitSeconds * 2);
  const std::vector<SuiteMaterial> materials = suite_materials();
  std::uint64_t seed = 500;
  for (const SuiteMaterial& m : materials) {
    const BrdfTable table = sample_case(*m.truth, SynthGrid::utia(), false, seed++);
    std::vector<double> times;
    std::string status;
    for (int r = 0; r < repeats; ++r) {
      const double t0 = now_seconds();
      const FitResult fit = fit_brdf(table, FitOptions{});
      times.push_back(now_seconds() - t0);
      status = to_string(fit.diagnostics.status);
    }
    std::printf("%s=%.6f %zu %s\n", m.name.c_str(), median_of(times), times.size(), status.c_str());
    std::fflush(stdout);
  }
  return 0;
}

/// Runs this program with `args` in a child; returns its stdout and fills the child's rusage.
std::string run_child(const std::vector<std::string>& args, rusage& usage, int& status) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return "";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  std::vector<char*> argv;
  std::string self = "/proc/self/exe";
  argv.push_back(self.data());
  std::vector<std::string> copy = args;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  std::string output;
  if (rc == 0) {
    char buffer[4096];
    ssize_t n;
    while ((n = read(pipe_fds[0], buffer, sizeof buffer)) > 0) output.append(buffer, n);
    wait4(pid, &status, 0, &usage);
  }
  close(pipe_fds[0]);
  return output;
}

std::map<std::string, std::string> parse_key_values(const std::string& text) {
  std::map<std::string, std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) out[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--child-fit") == 0) {
    return child_fit(std::stoul(argv[2]));
  }
  if (argc == 3 && std::strcmp(argv[1], "--child-utia") == 0) {
    return child_utia(std::stoi(argv[2]));
  }
  const BenchCli cli = parse_bench_cli(argc, argv);
  std::string out = "## Scaling\n\n";

  // --- EM iteration vs M * N -------------------------------------------------------------
  const DistributionGrid grid = make_separable_grid(72, 64, kTwoPi);  // the standard grid
  const Eigen::MatrixXd mass = lobe_masses(grid);
  const std::vector<int> sizes = cli.quick ? std::vector<int>{4, 8, 24}
                                           : std::vector<int>{4, 8, 12, 16, 24, 32};
  MarkdownTable em_table({"M = N", "M * N", "separable s/iteration", "direct s/iteration",
                          "direct / separable"});
  PlotSeries sep{"separable", {}, {}, palette_colour(0), true, 3, {}};
  PlotSeries dir{"direct", {}, {}, palette_colour(3), true, 3, {}};
  double ratio_24 = 0.0;
  for (int mn : sizes) {
    const double t_sep = time_em_iteration(grid, mass, mn, false, cli.quick ? 3 : 50);
    const double t_dir = time_em_iteration(grid, mass, mn, true, cli.quick ? 3 : 20);
    sep.x.push_back(mn * mn);
    sep.y.push_back(t_sep);
    dir.x.push_back(mn * mn);
    dir.y.push_back(t_dir);
    if (mn == 24) ratio_24 = t_dir / t_sep;
    em_table.add_row({std::to_string(mn), std::to_string(mn * mn), format("%.3e", t_sep),
                      format("%.3e", t_dir), format("%.1fx", t_dir / t_sep)});
  }
  out += format("### EM iteration vs M * N (grid %d x %d = %d cells incl. padding, medians)\n\n",
                grid.a_count(), grid.b_count(), grid.a_count() * grid.b_count());
  out += em_table.str() + "\n";
  out += format("Growth exponents (time ~ (M N)^k): separable k = %.2f (M + N growth would be "
                "0.5), direct k = %.2f (M N growth would be 1.0).\n\n",
                growth_exponent(sep.x, sep.y), growth_exponent(dir.x, dir.y));
  out += format("Goal (issue 3): separable iteration >= 20x the direct one at M = N = 24: %.1fx, "
                "%s.\n\n",
                ratio_24, goal_word(ratio_24 >= 20.0));
  {
    PlotSpec plot;
    plot.title = "One EM iteration: separable vs direct";
    plot.x_label = "M * N";
    plot.y_label = "seconds per iteration";
    plot.series = {sep, dir};
    write_plot_png(cli.plots + "/em_scaling.png", plot);
    out += "![EM scaling](plots/em_scaling.png)\n\n";
  }

  // --- EM iteration vs grid cells G ---------------------------------------------------------
  {
    MarkdownTable g_table({"grid (theta x phi bins)", "cells G", "separable s/iteration",
                           "direct s/iteration"});
    std::vector<double> cells, t_sep, t_dir;
    const std::vector<std::pair<int, int>> grids =
        cli.quick ? std::vector<std::pair<int, int>>{{24, 24}, {72, 64}}
                  : std::vector<std::pair<int, int>>{{24, 24}, {48, 36}, {72, 64}, {128, 96},
                                                     {256, 192}};
    for (auto [tb, pb] : grids) {
      const DistributionGrid g = make_separable_grid(tb, pb, kTwoPi);
      const Eigen::MatrixXd m = lobe_masses(g);
      const double s = time_em_iteration(g, m, 16, false, cli.quick ? 3 : 50);
      const double d = time_em_iteration(g, m, 16, true, cli.quick ? 3 : 10);
      cells.push_back(static_cast<double>(g.a_count()) * g.b_count());
      t_sep.push_back(s);
      t_dir.push_back(d);
      g_table.add_row({format("%d x %d", tb, pb), format("%.0f", cells.back()),
                       format("%.3e", s), format("%.3e", d)});
    }
    out += "### EM iteration vs grid cells G (M = N = 16)\n\n" + g_table.str() + "\n";
    out += format("Growth exponents (time ~ G^k): separable k = %.2f, direct k = %.2f.\n\n",
                  growth_exponent(cells, t_sep), growth_exponent(cells, t_dir));
  }

  // --- Fit time and peak memory vs sample count (child processes) -------------------------
  {
    MarkdownTable f_table({"direction pairs", "values (x3 channels)", "fit s", "status",
                           "peak RSS after table, MiB", "peak RSS of the fit process, MiB"});
    std::vector<double> n_pairs, t_fit, rss;
    const std::vector<std::size_t> counts =
        cli.quick ? std::vector<std::size_t>{82944}
                  : std::vector<std::size_t>{82944, 250000, 500000, 1458000};
    std::string failures;
    for (std::size_t count : counts) {
      rusage usage{};
      int status = 0;
      const auto kv = parse_key_values(run_child({"--child-fit", std::to_string(count)}, usage, status));
      const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && kv.count("fit_seconds");
      const double peak = static_cast<double>(usage.ru_maxrss) * 1024.0;
      const double table_rss = kv.count("table_rss") ? std::stod(kv.at("table_rss")) : 0.0;
      if (ok) {
        n_pairs.push_back(static_cast<double>(count));
        t_fit.push_back(std::stod(kv.at("fit_seconds")));
        rss.push_back(peak);
      } else {
        failures += format(" %zu pairs (%s);", count,
                           WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM
                               ? format("stopped after %u s", kChildTimeLimitSeconds).c_str()
                               : "child failed");
      }
      f_table.add_row({std::to_string(count), std::to_string(count * 3),
                       ok ? format("%.3f", t_fit.back()) : "—",
                       kv.count("status") ? kv.at("status") : "—",
                       format("%.1f", table_rss / 1048576.0), format("%.1f", peak / 1048576.0)});
    }
    out += "### Fit time and peak memory vs sample count\n\n";
    out += "Satin material, `standard` options, scattered direction pairs with theta <= 75 deg, "
           "one fit per child process pinned to one core (single runs: each is long and they "
           "form a series). Peak RSS is the child's ru_maxrss; it includes the table itself "
           "(a BrdfSample is 64 bytes) and about 130 MiB of the bench process's own start-up "
           "footprint (shared libraries, OpenImageIO among them for the plots): compare the "
           "growth, not the first row.\n\n";
    out += f_table.str() + "\n";
    if (!failures.empty()) out += "Not measured:" + failures + "\n\n";
    if (n_pairs.size() >= 2) {
      out += format("Growth exponents vs sample count: fit time k = %.2f, peak memory k = %.2f.\n\n",
                    growth_exponent(n_pairs, t_fit), growth_exponent(n_pairs, rss));
      PlotSpec plot;
      plot.title = "Fit time vs sample count (standard, one core)";
      plot.x_label = "direction pairs";
      plot.y_label = "seconds";
      plot.series = {PlotSeries{"fit time", n_pairs, t_fit, palette_colour(0), true, 4, {}}};
      write_plot_png(cli.plots + "/fit_scaling.png", plot);
      out += "![fit scaling](plots/fit_scaling.png)\n\n";
    }
  }

  // --- UTIA-sized standard fit on one core --------------------------------------------------
  {
    rusage usage{};
    int status = 0;
    const int repeats = cli.quick ? 1 : 5;
    const auto kv = parse_key_values(run_child({"--child-utia", std::to_string(repeats)}, usage, status));
    out += "### UTIA-sized `standard` fit on one core\n\n";
    out += format("82,944 direction pairs x 3 channels (248,832 values) on the UTIA grid, default "
                  "options, child process pinned to CPU 0, median of %d fits per material.\n\n",
                  repeats);
    MarkdownTable u_table({"material", "median fit s", "runs", "status"});
    double worst = 0.0;
    int measured = 0;
    for (const SuiteMaterial& m : suite_materials()) {
      auto it = kv.find(m.name);
      if (it == kv.end()) {
        u_table.add_row({m.name, "—", "0", "not measured (child stopped or failed)"});
        continue;
      }
      double seconds = 0.0;
      int runs = 0;
      char status_text[64] = {0};
      std::sscanf(it->second.c_str(), "%lf %d %63s", &seconds, &runs, status_text);
      worst = std::max(worst, seconds);
      ++measured;
      u_table.add_row({m.name, format("%.3f", seconds), std::to_string(runs), status_text});
    }
    out += u_table.str() + "\n";
    if (measured == 4) {
      out += format("Goal (issue 3): UTIA-sized standard fit < 1 s on one core: slowest material "
                    "%.3f s, %s.\n\n", worst, goal_word(worst < 1.0));
    } else {
      out += format("Goal (issue 3): UTIA-sized standard fit < 1 s on one core: **not measured** "
                    "for %d of 4 materials (the child was stopped after %u s).\n\n",
                    4 - measured, kChildTimeLimitSeconds * 2);
    }
  }
  write_text_file(cli.fragments + "/scaling.md", out);
  std::printf("%s", out.c_str());
  return 0;
}
