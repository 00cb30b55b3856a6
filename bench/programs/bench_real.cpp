// bench_real: the protocols of issue 26 on real measured files (bench/real/README.md). Reads
// the development files from $BRDFMAP_REAL_DATA (never committed; when the variable is unset or
// a file is missing it says where to get them, writes a section saying so and exits 0), fits
// brdfmap (and B2, B3) on each protocol's training rows and scores the held-out rows.
//
// Usage: bench_real [--files LIST] [--protocols LIST] [--preset LIST] [--fit-option KEY=VALUE]...
//                   [--threads N] [--no-baselines] [--channels as-is|spectral] [--seed N]
//                   [--data DIR] [--fragments DIR] [--plots DIR] [--quick]
//   --files       comma-separated development file names (default: all 46)
//   --protocols   a,b,c,full (Mini-Diff), inc,int,cv,full (Cornell), rgl-int,rgl-inc,full (RGL)
//                 (default: all)
//   --instruments mini-diff,cornell,rgl: only these instruments' files (default: all)
//   --preset      comma-separated presets (real_presets.h; default "default")
//   --fit-option  a fit option on top of every preset, by its fit_option_table() key; repeatable
//   --threads     fits run at once, one per thread (default 2)
//   --no-baselines  leave B2 and B3 out (faster)
//   --fragments   write real.md and real_*.csv there (default: print only)
//   --dump DIR    write DIR/<file>_<protocol>[_<method>].csv: every held-out row of each method's
//                 fit (B2 and B3 too), with its angles (radians), measurement and prediction (to check the scores elsewhere)
//   --quick       three files (B&R_1&9, G&B_5&5, garnet_red)
// Prints one line per file, protocol and preset, then medians and the goals.
#include <atomic>
#include <cctype>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <mutex>
#include <thread>

#include "common/bench_support.h"
#include "math/errors.h"
#include "real/real_presets.h"
#include "real/real_report.h"

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

struct RealCli {
  std::vector<std::string> files;
  std::vector<std::string> protocols{"a",  "b",   "c",  "full",    "inc",
                                     "int", "cv", "rgl-int", "rgl-inc"};
  std::vector<std::string> instruments;
  std::vector<std::string> presets{"default"};
  std::vector<std::string> fit_options;
  int threads = 2;
  bool baselines = true;
  ChannelMode channels = ChannelMode::as_is;
  std::uint64_t seed = 26;
  std::string data;
  std::string fragments;
  std::string dump;
};

[[noreturn]] void usage(const char* program, const std::string& problem) {
  std::fprintf(
      stderr,
      "%s: %s\nusage: %s [--files LIST] [--instruments mini-diff,cornell,rgl]\n"
      "       [--protocols a,b,c,full,inc,int,cv,rgl-int,rgl-inc] [--preset LIST]\n"
      "       [--fit-option KEY=VALUE]... [--threads N] [--no-baselines] [--channels "
      "as-is|spectral]\n"
      "       [--seed N] [--data DIR] [--fragments DIR] [--plots DIR] [--dump DIR] [--quick]\n",
      program, problem.c_str(), program);
  std::exit(2);
}

RealCli parse_cli(int argc, char** argv) {
  RealCli cli;
  if (const char* env = std::getenv(kRealDataVariable)) cli.data = env;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--files" && has_value)
      cli.files = split_list(argv[++i]);
    else if (arg == "--instruments" && has_value)
      cli.instruments = split_list(argv[++i]);
    else if (arg == "--protocols" && has_value)
      cli.protocols = split_list(argv[++i]);
    else if (arg == "--preset" && has_value)
      cli.presets = split_list(argv[++i]);
    else if (arg == "--fit-option" && has_value)
      cli.fit_options.push_back(argv[++i]);
    else if (arg == "--threads" && has_value)
      cli.threads = std::max(1, std::atoi(argv[++i]));
    else if (arg == "--no-baselines")
      cli.baselines = false;
    else if (arg == "--channels" && has_value)
      cli.channels = parse_channel_mode(argv[++i]);
    else if (arg == "--seed" && has_value)
      cli.seed = std::strtoull(argv[++i], nullptr, 10);
    else if (arg == "--data" && has_value)
      cli.data = argv[++i];
    else if (arg == "--fragments" && has_value)
      cli.fragments = argv[++i];
    else if (arg == "--dump" && has_value)
      cli.dump = argv[++i];
    else if (arg == "--plots" && has_value)
      ++i;  // Why: run.sh passes it to every program.
    else if (arg == "--quick")
      cli.files = {"B&R_1&9", "G&B_5&5", "garnet_red"};
    else
      usage(argv[0], "unknown or incomplete option '" + arg + "'");
  }
  for (const std::string& name : cli.instruments) {
    if (name != "mini-diff" && name != "cornell" && name != "rgl")
      usage(argv[0], "unknown instrument '" + name + "' (mini-diff, cornell, rgl)");
  }
  for (const std::string& key : cli.protocols) {
    bool known = false;
    for (const RealProtocol& p : real_protocols()) known = known || p.key == key;
    if (!known) usage(argv[0], "unknown protocol '" + key + "'");
  }
  return cli;
}

/// The development files asked for, in list order; unknown names are a usage error.
std::vector<RealFile> selected_files(const RealCli& cli, const char* program) {
  std::vector<RealFile> out;
  if (cli.files.empty()) {
    for (const RealFile& f : development_files()) {
      if (cli.instruments.empty() ||
          std::find(cli.instruments.begin(), cli.instruments.end(), to_string(f.instrument)) !=
              cli.instruments.end())
        out.push_back(f);
    }
    return out;
  }
  for (const std::string& name : cli.files) {
    bool found = false;
    for (const RealFile& f : development_files()) {
      if (f.name == name) {
        out.push_back(f);
        found = true;
      }
    }
    if (!found)
      usage(program, "'" + name + "' is not a development file (bench/real/real_files.cpp)");
  }
  return out;
}

std::vector<RealMethod> methods_of(const RealCli& cli) {
  std::vector<RealMethod> out;
  for (const std::string& name : cli.presets) {
    RealMethod m;
    m.name = name;
    m.options = find_real_preset(name).options;
    for (const std::string& option : cli.fit_options) {
      apply_fit_option(m.options, option);
      m.name += "+" + option;
    }
    m.keep_predictions = !cli.dump.empty();
    out.push_back(m);
  }
  if (cli.baselines) {
    RealMethod b2;
    b2.name = "B2";
    b2.brdfmap = false;
    b2.b2 = true;
    b2.keep_predictions = !cli.dump.empty();
    out.push_back(b2);
    RealMethod b3;
    b3.name = "B3";
    b3.brdfmap = false;
    b3.keep_predictions = !cli.dump.empty();
    out.push_back(b3);
  }
  return out;
}

/// The held-out rows of every method's fits, one CSV per file, protocol and method: the first
/// preset's as <file>_<protocol>.csv, the others' as <file>_<protocol>_<method>.csv.
void dump_predictions(const RealResults& results, const std::string& folder) {
  for (const auto& [key, run] : results.runs) {
    const auto& [c, protocol, m] = key;
    if (run.predictions.empty()) continue;
    const BrdfTable& table = results.cases[c].table;
    std::string csv = "theta_i,phi_i,theta_o,phi_o,m0,m1,m2,f0,f1,f2\n";
    for (const auto& [row, f] : run.predictions) {
      const BrdfSample& s = table.samples[row];
      csv +=
          format("%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", s.theta_i,
                 s.phi_i, s.theta_o, s.phi_o, s.value[0], s.value[1], s.value[2], f[0], f[1], f[2]);
    }
    std::string suffix;
    if (m != 0) {
      suffix = "_" + results.methods[m].name;
      for (char& ch : suffix)
        if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-' && ch != '.') ch = '_';
    }
    write_text_file(folder + "/" + results.cases[c].file.name + "_" + protocol + suffix + ".csv", csv);
  }
}

/// Without the data: says where to get it and writes a section that says the same.
int skip_section(const RealCli& cli, const std::string& why) {
  const std::string text = "Real-data section skipped: " + why + "\n" + where_to_get_real_data();
  std::fprintf(stderr, "%s", text.c_str());
  if (!cli.fragments.empty()) {
    write_text_file(
        cli.fragments + "/real.md",
        "## Real measurements (bench/real)\n\n- Goal (issue 26), real data: **not measured** "
        "in this run (the files are not here).\n\n" +
            text + "\n");
  }
  return 0;
}

/// Runs every (case, protocol, method) on `threads` threads, one fit per thread.
void run_all(RealResults& results, int threads) {
  struct Job {
    std::size_t c;
    std::string protocol;
    std::size_t m;
  };
  std::vector<Job> jobs;
  for (std::size_t c = 0; c < results.cases.size(); ++c)
    for (const RealProtocol* p : results.protocols_of(results.cases[c].file.instrument))
      for (std::size_t m = 0; m < results.methods.size(); ++m) jobs.push_back({c, p->key, m});
  std::vector<RealRun> runs(jobs.size());
  std::atomic<std::size_t> next{0};
  std::mutex log_mutex;
  auto worker = [&] {
    for (std::size_t j = next++; j < jobs.size(); j = next++) {
      const Job& job = jobs[j];
      runs[j] = run_real_method(results.cases[job.c], job.protocol, results.methods[job.m]);
      const std::lock_guard<std::mutex> lock(log_mutex);
      std::fprintf(stderr, "[%zu/%zu] %s %s %s: log %.3f rel %.3f train %.3f %.2fs %s\n", j + 1,
                   jobs.size(), results.cases[job.c].file.name.c_str(), job.protocol.c_str(),
                   results.methods[job.m].name.c_str(), runs[j].held.log, runs[j].held.rel,
                   runs[j].training.log, runs[j].fit_seconds, runs[j].note.c_str());
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    results.runs[{jobs[j].c, jobs[j].protocol, jobs[j].m}] = std::move(runs[j]);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const RealCli cli = parse_cli(argc, argv);
  const double start = now_seconds();
  // The output folders are made here, so a run does not end in an unwritable file after the fits.
  for (const std::string& folder : {cli.fragments, cli.dump}) {
    std::error_code error;
    if (!folder.empty()) std::filesystem::create_directories(folder, error);
    if (error) {
      std::fprintf(stderr, "bench_real: cannot create %s: %s\n", folder.c_str(), error.message().c_str());
      return 4;
    }
  }
  if (cli.data.empty()) return skip_section(cli, std::string(kRealDataVariable) + " is not set.");
  RealResults results;
  try {
    results.methods = methods_of(cli);
  } catch (const std::exception& e) {
    usage(argv[0], e.what());
  }
  results.protocols = cli.protocols;
  results.threads = cli.threads;
  results.channels = to_string(cli.channels);
  for (const RealFile& file : selected_files(cli, argv[0])) {
    const std::optional<std::string> path = find_real_file(cli.data, file);
    if (!path) {
      return skip_section(cli, "'" + file.name + ".astm' is not under " + cli.data + " (tried " +
                                   candidate_paths(cli.data, file).front() +
                                   " and the other layouts).");
    }
    std::vector<std::string> keys;
    for (const RealProtocol* p : results.protocols_of(file.instrument)) keys.push_back(p->key);
    results.cases.push_back(load_real_case(file, *path, keys, cli.channels, cli.seed));
  }
  run_all(results, cli.threads);
  results.wall_seconds = now_seconds() - start;
  std::printf("%s", console_table(results).c_str());
  if (!cli.fragments.empty()) {
    for (const auto& [name, text] : csv_files(results))
      write_text_file(cli.fragments + "/" + name, text);
    write_text_file(cli.fragments + "/real.md", markdown_section(results));
  }
  if (!cli.dump.empty()) dump_predictions(results, cli.dump);
  return 0;
}
