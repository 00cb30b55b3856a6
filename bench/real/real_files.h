// The real measured files of the bench's real-data section (bench/real/README.md): which files
// form the development set, where on disk they are looked for, and where to get them. The files
// are never part of the repository (no licence to redistribute); the bench reads them from the
// folder named by BRDFMAP_REAL_DATA. Every development file is named here one by one: a folder
// is never listed, so files reserved for review are never read.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace brdfmap::bench {

/// The instrument that measured a file; it decides the protocols (real_protocols.h).
enum class Instrument {
  mini_diff,  ///< Light Tec Mini-Diff V2: theta_i 0/20/40/60 deg, one phi_i, a regular grid
  cornell,    ///< Cornell/Kodak gonioreflectometer: scattered samples, theta_i 10..80 deg
  rgl,        ///< RGL material database tensor file (.bsdf): 8 theta_i slices, one phi_i
};

const char* to_string(Instrument instrument);  ///< "mini-diff", "cornell", "rgl"

/// One development file: its name (the file name without ".astm", or without "_rgb.bsdf" for
/// the RGL files), its colour family (the Mini-Diff paints are mixes of two colours) and
/// instrument.
struct RealFile {
  std::string name;
  std::string family;
  Instrument instrument = Instrument::mini_diff;
};

/// The development set, in report order: 40 Mini-Diff paints (families B&R, Blue&B, G&B,
/// G&Blue, G&R, W&B, W&Blue, Y&B, mixes 1&9 3&7 5&5 7&3 9&1), then 2 Cornell files, then 4
/// RGL files (cc_ibiza_sunset, cg_sunflower, paper_white, satin_rosaline).
const std::vector<RealFile>& development_files();

/// The environment variable naming the folder of the real files.
constexpr const char* kRealDataVariable = "BRDFMAP_REAL_DATA";

/// The paths tried for `file` under `root`, in order: the public repositories' own layout
/// (Mixing_Paint/measured_BRDF/, Spectral-Clara-Lux-Tracer/Scenes/BRDFs/), the repositories'
/// folders copied directly under root (measured_BRDF/, Scenes/BRDFs/), and one flat folder per
/// instrument (mixing_paint/, cornell/). RGL files: luminiferous/assets/brdfs/, assets/brdfs/,
/// rgl/, each <name>_rgb.bsdf.
std::vector<std::string> candidate_paths(const std::string& root, const RealFile& file);

/// The first candidate path that is a readable file, or std::nullopt.
std::optional<std::string> find_real_file(const std::string& root, const RealFile& file);

/// Several lines saying where the files come from and how to lay them out for the bench.
std::string where_to_get_real_data();

}  // namespace brdfmap::bench
