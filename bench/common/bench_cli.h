// Command line shared by the bench programs:
//   --fragments DIR   where the program writes its Markdown section (default ".")
//   --plots DIR       where it writes PNG plots (default ".")
//   --quick           one repeat per timing and smaller sweeps (a smoke run, not for the report)
//   --all-baselines   bench_accuracy also runs the GGX baseline with cosine-weighted residuals
// Anything else is an error (exit code 2).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace brdfmap::bench {

/// Parsed bench command line.
struct BenchCli {
  std::string fragments = ".";
  std::string plots = ".";
  bool quick = false;
  bool all_baselines = false;
};

/// Parses the options above; prints usage and exits with 2 on an unknown option.
inline BenchCli parse_bench_cli(int argc, char** argv) {
  BenchCli cli;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--fragments" && i + 1 < argc) {
      cli.fragments = argv[++i];
    } else if (arg == "--plots" && i + 1 < argc) {
      cli.plots = argv[++i];
    } else if (arg == "--quick") {
      cli.quick = true;
    } else if (arg == "--all-baselines") {
      cli.all_baselines = true;
    } else {
      std::fprintf(stderr, "%s: unknown option '%s'\nusage: %s [--fragments DIR] [--plots DIR] "
                   "[--quick] [--all-baselines]\n", argv[0], arg.c_str(), argv[0]);
      std::exit(2);
    }
  }
  return cli;
}

}  // namespace brdfmap::bench
