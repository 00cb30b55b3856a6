#include "real/real_files.h"

#include <fstream>

namespace brdfmap::bench {

const char* to_string(Instrument instrument) {
  switch (instrument) {
    case Instrument::mini_diff:
      return "mini-diff";
    case Instrument::cornell:
      return "cornell";
    case Instrument::rgl:
      return "rgl";
  }
  return "unknown";
}

const std::vector<RealFile>& development_files() {
  static const std::vector<RealFile> files = [] {
    std::vector<RealFile> out;
    // Why spelled out: a loop over families and mixes would be as safe, but the list is the
    // one thing a reviewer checks against the reserved families, so it reads as a list.
    const char* const mini_diff[] = {
        "B&R_1&9",    "B&R_3&7",    "B&R_5&5",    "B&R_7&3",    "B&R_9&1",    "Blue&B_1&9",
        "Blue&B_3&7", "Blue&B_5&5", "Blue&B_7&3", "Blue&B_9&1", "G&B_1&9",    "G&B_3&7",
        "G&B_5&5",    "G&B_7&3",    "G&B_9&1",    "G&Blue_1&9", "G&Blue_3&7", "G&Blue_5&5",
        "G&Blue_7&3", "G&Blue_9&1", "G&R_1&9",    "G&R_3&7",    "G&R_5&5",    "G&R_7&3",
        "G&R_9&1",    "W&B_1&9",    "W&B_3&7",    "W&B_5&5",    "W&B_7&3",    "W&B_9&1",
        "W&Blue_1&9", "W&Blue_3&7", "W&Blue_5&5", "W&Blue_7&3", "W&Blue_9&1", "Y&B_1&9",
        "Y&B_3&7",    "Y&B_5&5",    "Y&B_7&3",    "Y&B_9&1",
    };
    for (const char* name : mini_diff) {
      const std::string text = name;
      out.push_back({text, text.substr(0, text.find('_')), Instrument::mini_diff});
    }
    out.push_back({"garnet_red", "cornell", Instrument::cornell});
    out.push_back({"krylon_blue", "cornell", Instrument::cornell});
    out.push_back({"cc_ibiza_sunset", "rgl", Instrument::rgl});
    out.push_back({"cg_sunflower", "rgl", Instrument::rgl});
    out.push_back({"paper_white", "rgl", Instrument::rgl});
    out.push_back({"satin_rosaline", "rgl", Instrument::rgl});
    return out;
  }();
  return files;
}

std::vector<std::string> candidate_paths(const std::string& root, const RealFile& file) {
  if (file.instrument == Instrument::rgl) {
    const std::string name = file.name + "_rgb.bsdf";
    return {root + "/luminiferous/assets/brdfs/" + name, root + "/assets/brdfs/" + name,
            root + "/rgl/" + name};
  }
  const std::string name = file.name + ".astm";
  if (file.instrument == Instrument::mini_diff) {
    return {root + "/Mixing_Paint/measured_BRDF/" + name, root + "/measured_BRDF/" + name,
            root + "/mixing_paint/" + name};
  }
  return {root + "/Spectral-Clara-Lux-Tracer/Scenes/BRDFs/" + name, root + "/Scenes/BRDFs/" + name,
          root + "/cornell/" + name};
}

std::optional<std::string> find_real_file(const std::string& root, const RealFile& file) {
  for (const std::string& path : candidate_paths(root, file)) {
    if (std::ifstream(path).good()) return path;
  }
  return std::nullopt;
}

std::string where_to_get_real_data() {
  return "The real-data section reads measured files that the repository does not hold (no "
         "licence to redistribute). Clone the three public repositories into one folder and name "
         "it in BRDFMAP_REAL_DATA:\n"
         "  git clone https://github.com/Bambootree0818/Mixing_Paint        "
         "(files measured_BRDF/<name>.astm)\n"
         "  git clone https://github.com/chicio/Spectral-Clara-Lux-Tracer  "
         "(files Scenes/BRDFs/<name>.astm)\n"
         "  git clone https://github.com/adenine-dev/luminiferous          "
         "(files assets/brdfs/<name>_rgb.bsdf)\n"
         "  export BRDFMAP_REAL_DATA=$PWD\n"
         "Flat folders <root>/mixing_paint/<name>.astm, <root>/cornell/<name>.astm and "
         "<root>/rgl/<name>_rgb.bsdf work too. "
         "Only the development files listed in bench/real/real_files.cpp are read.\n";
}

}  // namespace brdfmap::bench
