// What the real-data section prints and writes: the compact table of the development loop, one
// CSV per protocol (bench/results/real_*.csv) and the Markdown section of bench/REPORT.md with
// the goals of issue 26 evaluated per file, the mirror floor (real_mirror_floor.h) beside the
// baselines and the goals.
#pragma once

#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "real/real_runner.h"

namespace brdfmap::bench {

/// Everything one run of the section produced.
struct RealResults {
  std::vector<RealCase> cases;
  std::vector<RealMethod> methods;  ///< brdfmap presets first, then B2, B3 when run
  std::vector<std::string>
      protocols;  ///< the keys asked for (each applies to one instrument or both)
  /// By (case index, protocol key, method index).
  std::map<std::tuple<std::size_t, std::string, std::size_t>, RealRun> runs;
  int threads = 1;
  double wall_seconds = 0.0;
  std::string channels;  ///< the Mini-Diff channel mode's name

  const RealRun* find(std::size_t c, const std::string& protocol, std::size_t m) const {
    const auto it = runs.find({c, protocol, m});
    return it == runs.end() ? nullptr : &it->second;
  }
  /// The protocols of the run that apply to the case's instrument, in report order.
  std::vector<const RealProtocol*> protocols_of(Instrument instrument) const;
};

/// One line per file, protocol and brdfmap method, then the medians: the development loop's
/// output.
std::string console_table(const RealResults& results);

/// File name (real_<instrument>_<protocol>.csv) -> contents, one per protocol run.
std::map<std::string, std::string> csv_files(const RealResults& results);

/// The "Real measurements" section of bench/REPORT.md, its goal lines marked **met** or
/// **MISSED** per file count.
std::string markdown_section(const RealResults& results);

}  // namespace brdfmap::bench
