// bench_startup: start-up and I/O of the command-line tool and the service (issue 29), timed
// as whole processes: from the spawn to the reaped exit, start-up, reading and writing
// included (common/process_run.h).
//   * `brdfmap --version` and `brdfmap info` of a small table (5,184 rows);
//   * reading the UTIA-sized CSV (82,944 rows): in this process (read_csv_table_file) and as
//     `brdfmap info`;
//   * `brdfmap fit` of that CSV: the process's wall time against the fit's own timing (the
//     "iterations ...; S s" line, fit_brdf alone);
//   * `brdfmap render` of the fit, 512 x 512 PNG, net of the same command at 8 x 8 (start-up,
//     reading the fit and writing the file are in both), and the same for EXR;
//   * brdfmapd: time to its "listening" line, then one client asking for 512 x 512 previews
//     of a fitted job, each with a light not asked before (a render-cache miss: render and
//     encode), one request after the other; and whether the daemon mapped OpenImageIO.
// Usage: bench_startup --cli PATH/brdfmap [--daemon PATH/brdfmapd] [--fragments DIR]
//                      [--plots DIR] [--quick]
// Writes DIR/startup.md.
#include <httplib.h>
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <fstream>
#include <iterator>
#include <sstream>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "common/bench_support.h"
#include "common/process_run.h"
#include "formats/csv_format.h"
#include "formats/file_bytes.h"
#include "json/table_io.h"
#include "suite/material_suite.h"

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

/// Medians of repeated whole-process runs (after one run that is not counted).
struct ProcessTiming {
  double wall = 0.0;
  double cpu = 0.0;
  double wall_min = 0.0;
  int failures = 0;
  std::string last_output;
};

ProcessTiming time_process(const std::vector<std::string>& argv, int repeats) {
  ProcessTiming timing;
  run_process(argv);  // warm-up: page cache and dynamic loader
  std::vector<double> walls, cpus;
  for (int r = 0; r < repeats; ++r) {
    const ProcessRun run = run_process(argv);
    if (run.exit_code != 0) ++timing.failures;
    walls.push_back(run.wall_seconds);
    cpus.push_back(run.cpu_seconds);
    timing.last_output = run.output;
  }
  timing.wall = median_of(walls);
  timing.cpu = median_of(cpus);
  timing.wall_min = *std::min_element(walls.begin(), walls.end());
  return timing;
}

/// The fit's own seconds from `brdfmap fit`'s "iterations ...; S s" line; -1 when absent.
double fit_own_seconds(const std::string& output) {
  const std::size_t line = output.find("iterations  ");
  if (line == std::string::npos) return -1.0;
  const std::size_t semicolon = output.find(';', line);
  if (semicolon == std::string::npos) return -1.0;
  return std::atof(output.c_str() + semicolon + 1);
}

std::string ms(double seconds) { return format("%.1f", 1e3 * seconds); }

/// A goal line; `cpu` (same unit, < 0: none) is the CPU time beside it, since on a machine
/// shared with other work the wall time includes waiting for a core.
std::string goal(const char* what, double value, double bound, const char* unit, double cpu = -1) {
  return format("Goal (issue 29): %s <= %g %s: %.1f %s%s, %s.\n\n", what, bound, unit, value, unit,
                cpu >= 0.0 ? format(" (cpu %.1f %s)", cpu, unit).c_str() : "",
                goal_word(value <= bound));
}

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// User + system CPU seconds of process `pid` so far (/proc/PID/stat), -1 when unreadable.
double process_cpu_seconds(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return -1.0;
  std::istringstream fields(text.substr(close + 2));
  std::string field;
  double ticks = 0.0;
  for (int i = 3; i <= 15 && fields >> field; ++i) {
    if (i == 14 || i == 15) ticks += std::atof(field.c_str());  // utime, stime
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

std::string job_status(httplib::Client& client, const std::string& id) {
  const httplib::Result r = client.Get(("/v1/fits/" + id).c_str());
  if (!r || r->status != 200) return "unreachable";
  return nlohmann::json::parse(r->body).value("status", "unknown");
}

/// The daemon part; appends its section text to `out`.
void bench_daemon(const std::string& daemon_path, const BrdfTable& table, int repeats,
                  std::string& out) {
  out += "### The service\n\n";
  char dir_template[] = "/tmp/brdfmap-bench-startup-XXXXXX";
  if (!mkdtemp(dir_template)) {
    out += "Not measured (issue 29): cannot create a temporary data directory.\n\n";
    return;
  }
  StartedProcess daemon = start_process({daemon_path, "--host", "127.0.0.1", "--port", "0",
                                         "--data-dir", dir_template, "--log-level", "warn"},
                                        "listening on http://127.0.0.1:", 30.0);
  const std::string marker = "listening on http://127.0.0.1:";
  const std::size_t at = daemon.ready_line.find(marker);
  if (at == std::string::npos) {
    out += "Not measured (issue 29): brdfmapd did not report a listening port.\n\n";
    stop_process(daemon);
    std::filesystem::remove_all(dir_template);
    return;
  }
  const int port = std::atoi(daemon.ready_line.c_str() + at + marker.size());
  const bool mapped_at_start = process_maps_library(daemon.pid, "libOpenImageIO");
  httplib::Client client("127.0.0.1", port);
  client.set_read_timeout(120, 0);
  const std::string upload = write_table(table, TableFormat::utia);
  const httplib::Result posted = client.Post("/v1/fits?format=utia&quality=standard&name=startup",
                                             upload, "application/octet-stream");
  std::string id;
  if (posted && posted->status == 202) id = nlohmann::json::parse(posted->body).value("id", "");
  for (int wait = 0; !id.empty() && wait < 1200; ++wait) {
    const std::string status = job_status(client, id);
    if (status != "queued" && status != "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::vector<double> latencies;
  double cpu_before = 0.0;
  int errors = 0;
  std::size_t bytes = 0;
  for (int r = 0; !id.empty() && r < repeats + 1; ++r) {
    // A light asked once only: the render cache misses every time.
    const std::string path = "/v1/fits/" + id + "/preview.png?size=512&light=" +
                             std::to_string(20 + r % 40) + "," + std::to_string(3 * r % 360);
    if (r == 1) cpu_before = process_cpu_seconds(daemon.pid);
    const double start = now_seconds();
    const httplib::Result answer = client.Get(path.c_str());
    const double seconds = now_seconds() - start;
    if (!answer || answer->status != 200) {
      ++errors;
      continue;
    }
    bytes = answer->body.size();
    if (r > 0) latencies.push_back(seconds);  // the first opens the connection
  }
  const double daemon_cpu = process_cpu_seconds(daemon.pid) - cpu_before;
  const bool mapped_after = process_maps_library(daemon.pid, "libOpenImageIO");
  stop_process(daemon);
  std::filesystem::remove_all(dir_template);
  if (latencies.empty()) {
    out += "Not measured (issue 29): no preview was answered (job " + (id.empty() ? "not created" : id) +
           ").\n\n";
    return;
  }
  const double median = median_of(latencies);
  out += format(
      "brdfmapd (default options, ephemeral port, temporary data directory) reported its "
      "listening line %.1f ms after the spawn. One client, one keep-alive connection, then %zu "
      "requests one after the other for `GET /v1/fits/{id}/preview.png?size=512&light=T,P` of a "
      "`standard` fit of the UTIA-sized table, each with a light not asked before (a "
      "render-cache miss: the render and the PNG encoding): median %s ms, min %s ms per request "
      "(%zu bytes; errors %d); the daemon's CPU time over them (/proc, clock ticks) %.1f ms per "
      "request. OpenImageIO mapped by the daemon at start: %s; after the previews: %s.\n\n",
      1e3 * daemon.seconds_to_ready, latencies.size(), ms(median).c_str(),
      ms(*std::min_element(latencies.begin(), latencies.end())).c_str(), bytes, errors,
      1e3 * daemon_cpu / latencies.size(), mapped_at_start ? "yes" : "no",
      mapped_after ? "yes" : "no");
  out += goal("512 x 512 PNG preview per uncached request in the daemon, one client", 1e3 * median,
              25.0, "ms", 1e3 * daemon_cpu / latencies.size());
}

}  // namespace

int main(int argc, char** argv) {
  std::string cli_path, daemon_path, fragments = ".";
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--cli" && i + 1 < argc) cli_path = argv[++i];
    else if (arg == "--daemon" && i + 1 < argc) daemon_path = argv[++i];
    else if (arg == "--fragments" && i + 1 < argc) fragments = argv[++i];
    else if (arg == "--plots" && i + 1 < argc) ++i;  // accepted for a uniform command line
    else if (arg == "--quick") quick = true;
    else {
      std::fprintf(stderr,
                   "usage: %s --cli PATH [--daemon PATH] [--fragments DIR] [--quick]\n", argv[0]);
      return 2;
    }
  }
  std::string out = "## Start-up and I/O\n\n";
  if (cli_path.empty()) {
    out += "Not measured (issue 29): no --cli given.\n\n";
    write_text_file(fragments + "/startup.md", out);
    return 0;
  }
  const int repeats = quick ? 3 : 15;
  char dir_template[] = "/tmp/brdfmap-bench-startup-XXXXXX";
  if (!mkdtemp(dir_template)) return 1;
  const std::filesystem::path dir = dir_template;
  const std::vector<SuiteMaterial> materials = suite_materials();
  const BrdfTable big = sample_case(*materials[1].truth, SynthGrid::utia(), false, 11);
  const BrdfTable small = sample_case(*materials[1].truth, SynthGrid::regular(15.0, 75.0, 30.0),
                                      false, 11);
  const std::string big_csv = (dir / "utia.csv").string();
  const std::string small_csv = (dir / "small.csv").string();
  write_file_bytes(big_csv, write_csv_table(big));
  write_file_bytes(small_csv, write_csv_table(small));
  const auto big_bytes = std::filesystem::file_size(big_csv);

  const ProcessTiming version = time_process({cli_path, "--version"}, repeats);
  const ProcessTiming info_small = time_process({cli_path, "info", small_csv}, repeats);
  const ProcessTiming info_big = time_process({cli_path, "info", big_csv}, repeats);
  std::vector<double> read_cpu;
  const Timing read = time_repeated(repeats, [&] {
    const double start = thread_cpu_seconds();
    read_csv_table_file(big_csv);
    read_cpu.push_back(thread_cpu_seconds() - start);
  });

  // The fit: whole process against its own timing, run by run.
  const std::string fit_dir = (dir / "fit").string();
  std::vector<double> fit_walls, fit_own, fit_ratios;
  const int fit_repeats = quick ? 1 : 5;
  int fit_failures = 0;
  for (int r = 0; r < fit_repeats; ++r) {
    const ProcessRun run = run_process({cli_path, "fit", big_csv, "--out", fit_dir, "--quiet"});
    const double own = fit_own_seconds(run.output);
    if (run.exit_code != 0 || own <= 0.0) {
      ++fit_failures;
      continue;
    }
    fit_walls.push_back(run.wall_seconds);
    fit_own.push_back(own);
    fit_ratios.push_back(run.wall_seconds / own);
  }
  const std::string fit_json = fit_dir + "/fit.json";
  auto render = [&](int size, const char* extension) {
    return time_process({cli_path, "render", fit_json, "--size", std::to_string(size), "-o",
                         (dir / (std::string("r.") + extension)).string()},
                        repeats);
  };
  const ProcessTiming png8 = render(8, "png"), png512 = render(512, "png");
  const ProcessTiming exr8 = render(8, "exr"), exr512 = render(512, "exr");

  MarkdownTable table({"command (whole process)", "runs", "wall median, ms", "wall min, ms",
                       "cpu median, ms", "failed runs"});
  auto row = [&](const std::string& what, const ProcessTiming& t) {
    table.add_row({what, std::to_string(repeats), ms(t.wall), ms(t.wall_min), ms(t.cpu),
                   std::to_string(t.failures)});
  };
  row("`brdfmap --version`", version);
  row(format("`brdfmap info` small CSV (%zu rows)", small.samples.size()), info_small);
  row(format("`brdfmap info` UTIA-sized CSV (%zu rows, %.1f MB)", big.samples.size(),
             big_bytes / 1e6),
      info_big);
  row("`brdfmap render FIT --size 8` PNG", png8);
  row("`brdfmap render FIT --size 512` PNG", png512);
  row("`brdfmap render FIT --size 8` EXR", exr8);
  row("`brdfmap render FIT --size 512` EXR", exr512);
  out += format("%d runs of each command after one that is not counted; wall from the spawn to "
                "the reaped exit, cpu the kernel's user + system time of the child. The tables "
                "are the suite's satin sampled without noise, written as CSV by brdfmap.\n\n",
                repeats);
  out += table.str() + "\n";
  const double read_ms = 1e3 * read.median();
  out += format("Reading the UTIA-sized CSV in this process (`read_csv_table_file`: the file, "
                "parsing, grid detection), %d repeats: median %.1f ms, min %.1f ms (thread cpu "
                "median %.1f ms).\n\n",
                repeats, read_ms, 1e3 * read.minimum(), 1e3 * median_of(read_cpu));
  const double png_net = 1e3 * (png512.wall - png8.wall);
  const double png_net_cpu = 1e3 * (png512.cpu - png8.cpu);
  out += format("512 x 512 preview net of start-up (the size-512 command minus the size-8 one): "
                "PNG %.1f ms wall (%.1f ms cpu; the render uses the CLI's default threads), EXR "
                "%.1f ms wall. An EXR loads the image plug-in (OpenImageIO) in both.\n\n",
                png_net, png_net_cpu, 1e3 * (exr512.wall - exr8.wall));
  const double fit_ratio = fit_ratios.empty() ? 0.0 : median_of(fit_ratios);
  out += format("`brdfmap fit` of the UTIA-sized CSV (`standard`), %d runs: wall median %.3f s, "
                "the fit's own timing median %.3f s, ratio per run median %.3f (failed runs "
                "%d).\n\n",
                static_cast<int>(fit_walls.size()), fit_walls.empty() ? 0.0 : median_of(fit_walls),
                fit_own.empty() ? 0.0 : median_of(fit_own), fit_ratio, fit_failures);
  out += goal("`brdfmap --version` wall median", 1e3 * version.wall, 30.0, "ms",
              1e3 * version.cpu);
  out += goal("`brdfmap info` of a small table wall median", 1e3 * info_small.wall, 30.0, "ms",
              1e3 * info_small.cpu);
  out += goal("reading the 82,944-row CSV, median", read_ms, 50.0, "ms",
              1e3 * median_of(read_cpu));
  out += format("Goal (issue 29): `brdfmap fit` wall <= 1.3x the fit's own timing: %.3fx, %s.\n\n",
                fit_ratio, goal_word(!fit_ratios.empty() && fit_ratio <= 1.3));
  out += goal("512 x 512 PNG preview net of start-up in the CLI (wall)", png_net, 20.0, "ms",
              png_net_cpu);

  if (!daemon_path.empty()) bench_daemon(daemon_path, big, quick ? 5 : 30, out);
  std::filesystem::remove_all(dir);
  write_text_file(fragments + "/startup.md", out);
  std::printf("%s", out.c_str());
  return 0;
}
