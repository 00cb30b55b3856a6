// The real-data section's scores, protocol splits and baselines (bench/real) on tables the test
// builds itself: no measured file is used. Each sample's values are its own angles in degrees
// (theta_o, theta_i, phi_o), so a baseline's prediction says exactly which row it came from.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "math/errors.h"
#include "real/real_files.h"
#include "real/real_presets.h"
#include "real/real_protocols.h"
#include "real/real_report.h"
#include "real/real_scoring.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

/// A table on `grid` whose values are (theta_o, theta_i, phi_o) in degrees.
BrdfTable angle_table(const SynthGrid& grid) {
  BrdfTable table = sample_table(Lambert({0.5, 0.5, 0.5}), grid);
  for (BrdfSample& s : table.samples) {
    s.value = {radians_to_degrees(s.theta_o), radians_to_degrees(s.theta_i),
               radians_to_degrees(s.phi_o)};
  }
  return table;
}

const RealProtocol& protocol(Instrument instrument, const std::string& key) {
  for (const RealProtocol& p : real_protocols())
    if (p.instrument == instrument && p.key == key) return p;
  throw std::runtime_error("no protocol " + key);
}

double deg(double radians) { return radians_to_degrees(radians); }

}  // namespace

TEST_CASE("the log and rel scores follow their definitions, values clamped at 0", "[real]") {
  ErrorSums one;
  const double f = std::exp(1.0) * (1.0 + kLogOffset) - kLogOffset;  // ln ratio exactly 1
  one.add({f, f, f}, {1.0, 1.0, 1.0}, 0.0, 3);
  CHECK(one.score().log == Approx(1.0).epsilon(1e-12));

  // rel: cos theta_i weights; row 1 (theta_i 0) misses by 1, row 2 (60 deg, cos 0.5) is exact.
  ErrorSums two;
  two.add({2.0, 2.0, 2.0}, {1.0, 1.0, 1.0}, 0.0, 3);
  two.add({2.0, 2.0, 2.0}, {2.0, 2.0, 2.0}, degrees_to_radians(60.0), 3);
  CHECK(two.score().rel == Approx(std::sqrt(3.0 / (3.0 + 3.0))).epsilon(1e-12));
  CHECK(two.score().rows == 2);

  // A negative measurement is 0: a prediction of 0 has no error; holes are counted apart.
  ErrorSums negative;
  negative.add({0.0, 0.0, 0.0}, {-5.0, -1e-3, 0.0}, 0.0, 3);
  negative.add_hole();
  CHECK(negative.score().log == 0.0);
  CHECK(negative.score().holes == 1);
  CHECK(negative.score().rows == 1);
}

TEST_CASE("Mini-Diff protocols hide the documented rows and their baselines read the right rows",
          "[real]") {
  // The Mini-Diff layout up to 90 deg: the kept rows stop at 75 deg.
  const BrdfTable table = angle_table(SynthGrid::instrument({0, 20, 40, 60}, {180}, 1, 10, 90));
  const std::vector<std::size_t> kept = kept_rows(table, Instrument::mini_diff);
  REQUIRE(kept.size() == 4u * (1 + 75 * 36));

  const RealFold a = split_protocol(protocol(Instrument::mini_diff, "a"), table, kept, 1).at(0);
  CHECK(a.held.size() == 4u * 15 * 36);
  CHECK(a.training.size() + a.held.size() == kept.size());
  for (std::size_t r = 0; r < a.held.size(); ++r) {
    const BrdfSample& s = table.samples[a.held[r]];
    REQUIRE(a.baseline[r]);
    CHECK((*a.baseline[r])[0] == Approx(60.0));
    CHECK((*a.baseline[r])[1] == Approx(deg(s.theta_i)));
    CHECK((*a.baseline[r])[2] == Approx(deg(s.phi_o)));
  }

  const RealFold b = split_protocol(protocol(Instrument::mini_diff, "b"), table, kept, 1).at(0);
  CHECK(b.held.size() == 1u + 75 * 36);
  for (std::size_t r = 0; r < b.held.size(); ++r) {
    const BrdfSample& s = table.samples[b.held[r]];
    CHECK(deg(s.theta_i) == Approx(60.0));
    REQUIRE(b.baseline[r]);
    CHECK((*b.baseline[r])[0] == Approx(deg(s.theta_o)));
    CHECK((*b.baseline[r])[1] == Approx(40.0));
  }

  const RealFold c = split_protocol(protocol(Instrument::mini_diff, "c"), table, kept, 1).at(0);
  CHECK(c.held.size() == 4u * 75 * 9);
  for (std::size_t r = 0; r < c.held.size(); ++r) {
    const BrdfSample& s = table.samples[c.held[r]];
    REQUIRE(c.baseline[r]);
    // Linear in phi between 40 and 140 deg reproduces phi itself.
    CHECK((*c.baseline[r])[2] == Approx(deg(s.phi_o)));
    CHECK((*c.baseline[r])[0] == Approx(deg(s.theta_o)));
  }
}

TEST_CASE("Cornell protocols: nearest outgoing baselines and five folds that cover every row once",
          "[real]") {
  const BrdfTable table =
      angle_table(SynthGrid::instrument({10, 20, 30, 40, 50, 60, 70, 80}, {0}, 10, 30, 80));
  const std::vector<std::size_t> kept = kept_rows(table, Instrument::cornell);
  REQUIRE(kept.size() == table.samples.size());

  const RealFold inc = split_protocol(protocol(Instrument::cornell, "inc"), table, kept, 1).at(0);
  CHECK(inc.held.size() == 2u * (1 + 8 * 12));
  for (std::size_t r = 0; r < inc.held.size(); ++r) {
    const BrdfSample& s = table.samples[inc.held[r]];
    REQUIRE(inc.baseline[r]);
    CHECK((*inc.baseline[r])[1] == Approx(60.0));
    CHECK((*inc.baseline[r])[0] == Approx(deg(s.theta_o)));
  }

  const RealFold interior =
      split_protocol(protocol(Instrument::cornell, "int"), table, kept, 1).at(0);
  for (std::size_t r = 0; r < interior.held.size(); ++r) {
    const BrdfSample& s = table.samples[interior.held[r]];
    REQUIRE(interior.baseline[r]);
    // The mean of the neighbours 20/40 or 40/60 deg: their own incidence again.
    CHECK((*interior.baseline[r])[1] == Approx(deg(s.theta_i)));
  }

  const std::vector<RealFold> folds =
      split_protocol(protocol(Instrument::cornell, "cv"), table, kept, 26);
  REQUIRE(folds.size() == 5);
  std::multiset<std::size_t> held;
  for (const RealFold& fold : folds) {
    CHECK(fold.held.size() + fold.training.size() == kept.size());
    held.insert(fold.held.begin(), fold.held.end());
    for (std::size_t r = 0; r < fold.held.size(); ++r) {
      REQUIRE(fold.baseline[r]);
      CHECK((*fold.baseline[r])[1] == Approx(deg(table.samples[fold.held[r]].theta_i)));
    }
  }
  CHECK(held.size() == kept.size());
  CHECK(std::set<std::size_t>(held.begin(), held.end()).size() == kept.size());
  // The same seed gives the same folds, another seed others.
  CHECK(split_protocol(protocol(Instrument::cornell, "cv"), table, kept, 26)[0].held ==
        folds[0].held);
  CHECK(split_protocol(protocol(Instrument::cornell, "cv"), table, kept, 27)[0].held !=
        folds[0].held);
}

TEST_CASE("RGL protocols hide whole theta_i slices and read the neighbouring slices", "[real]") {
  // The RGL files' eight incidences; the last (90 deg) is the database's padding, read as missing.
  const std::vector<double> incidences{0.0, 29.6, 42.5, 52.9, 62.2, 71.0, 79.8, 90.0};
  BrdfTable table = angle_table(SynthGrid::instrument(incidences, {0}, 10, 30, 80));
  for (BrdfSample& s : table.samples) {
    if (deg(s.theta_i) > 89.0) {
      s.missing = true;
      s.value = {NAN, NAN, NAN};
    }
  }
  const std::vector<std::size_t> kept = kept_rows(table, Instrument::rgl);
  const std::size_t per_slice = 1 + 8 * 12;
  REQUIRE(kept.size() == 7 * per_slice);

  const RealFold interior =
      split_protocol(protocol(Instrument::rgl, "rgl-int"), table, kept, 1).at(0);
  CHECK(interior.held.size() == per_slice);
  CHECK(interior.training.size() == 6 * per_slice);
  for (std::size_t r = 0; r < interior.held.size(); ++r) {
    const BrdfSample& s = table.samples[interior.held[r]];
    CHECK(deg(s.theta_i) == Approx(42.5));
    REQUIRE(interior.baseline[r]);
    // The mean of the nearest outgoing samples at 29.6 and 52.9 deg.
    CHECK((*interior.baseline[r])[1] == Approx(0.5 * (29.6 + 52.9)));
    CHECK((*interior.baseline[r])[0] == Approx(deg(s.theta_o)));
  }

  // Incidence: the slices above the second-largest measured one (71 deg): 79.8 deg alone, the
  // padded slice being missing; its baseline reads the 71 deg slice.
  const RealFold inc = split_protocol(protocol(Instrument::rgl, "rgl-inc"), table, kept, 1).at(0);
  CHECK(inc.held.size() == per_slice);
  for (std::size_t r = 0; r < inc.held.size(); ++r) {
    const BrdfSample& s = table.samples[inc.held[r]];
    CHECK(deg(s.theta_i) == Approx(79.8));
    REQUIRE(inc.baseline[r]);
    CHECK((*inc.baseline[r])[1] == Approx(71.0));
    CHECK((*inc.baseline[r])[0] == Approx(deg(s.theta_o)));
  }

  // When the top slices lie below 60 deg, only slices above 60 deg are hidden: here none.
  const BrdfTable low = angle_table(SynthGrid::instrument({0, 20, 40, 50}, {0}, 10, 30, 80));
  const std::vector<std::size_t> low_kept = kept_rows(low, Instrument::rgl);
  CHECK(split_protocol(protocol(Instrument::rgl, "rgl-inc"), low, low_kept, 1).at(0).held.empty());
  // Two slices are too few for an interior and an incidence protocol.
  const BrdfTable two = angle_table(SynthGrid::instrument({0, 40}, {0}, 10, 30, 80));
  CHECK_THROWS_AS(split_protocol(protocol(Instrument::rgl, "rgl-int"), two,
                                 kept_rows(two, Instrument::rgl), 1),
                  InvalidArgument);
}

TEST_CASE("the isotropy spread is 0 for a rotation-invariant BRDF and large for an anisotropic one",
          "[real]") {
  const BrdfTable table = angle_table(SynthGrid::instrument({0, 20, 40, 60}, {180}, 5, 30, 75));
  const std::vector<std::size_t> rows = kept_rows(table, Instrument::mini_diff);
  GgxParameters isotropic;
  isotropic.alpha_x = isotropic.alpha_y = 0.2;
  CHECK(isotropy_spread(AnisotropicGgx(isotropic), table, rows) < 1e-9);
  GgxParameters anisotropic;
  anisotropic.alpha_x = 0.3;
  anisotropic.alpha_y = 0.05;
  CHECK(isotropy_spread(AnisotropicGgx(anisotropic), table, rows) > 0.5);
}

TEST_CASE("the measured floor is pi times the 5th percentile", "[real]") {
  BrdfTable table;
  std::vector<std::size_t> rows;
  for (int i = 0; i < 101; ++i) {
    BrdfSample s;
    s.value = {static_cast<double>(i), 2.0 * i, -1.0};
    table.samples.push_back(s);
    rows.push_back(static_cast<std::size_t>(i));
  }
  const Rgb floor = measured_floor(table, rows);
  CHECK(floor[0] == Approx(kPi * 5.0));
  CHECK(floor[1] == Approx(kPi * 10.0));
  CHECK(floor[2] == 0.0);
}

TEST_CASE("fit options pass through the option table", "[real]") {
  FitOptions options = find_real_preset("default").options;
  apply_fit_option(options, "amplitude=bounded");
  CHECK(options.amplitude == AmplitudeMode::bounded);
  CHECK_THROWS_AS(apply_fit_option(options, "no_such_option=1"), InvalidArgument);
  CHECK_THROWS_AS(apply_fit_option(options, "amplitude"), InvalidArgument);
  CHECK_THROWS_AS(apply_fit_option(options, "amplitude=brighter"), InvalidArgument);
  CHECK_THROWS_AS(find_real_preset("fastest"), InvalidArgument);
}

TEST_CASE("the development set is named file by file and leaves the reserved files out", "[real]") {
  const std::vector<RealFile>& files = development_files();
  CHECK(files.size() == 46);
  const std::set<std::string> reserved{"G&W", "G&Y", "R&Blue", "R&Y", "W&R", "Y&Blue", "Y&W"};
  std::set<std::string> names;
  for (const RealFile& f : files) {
    names.insert(f.name);
    CHECK(reserved.count(f.family) == 0);
    CHECK(f.name != "acryl_blue");
    CHECK(f.name != "cayman");
    CHECK(f.name != "cc_iris_purple_gem");
    CHECK(f.name != "colodur_napoli_4f");
    CHECK(f.name != "vch_golden_yellow");
  }
  CHECK(names.size() == files.size());

  const std::filesystem::path root =
      std::filesystem::temp_directory_path() / "brdfmap_real_files_test";
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root / "cornell");
  std::ofstream(root / "cornell" / "garnet_red.astm") << "NUM_POINTS 0\n";
  const RealFile& garnet = files[40];
  REQUIRE(garnet.name == "garnet_red");
  CHECK(find_real_file(root.string(), garnet) == (root / "cornell" / "garnet_red.astm").string());
  CHECK_FALSE(find_real_file(root.string(), files[41]));
  std::filesystem::create_directories(root / "rgl");
  std::ofstream(root / "rgl" / "paper_white_rgb.bsdf") << "tensor_file";
  const RealFile& paper = files[44];
  REQUIRE(paper.name == "paper_white");
  CHECK(paper.instrument == Instrument::rgl);
  CHECK(find_real_file(root.string(), paper) == (root / "rgl" / "paper_white_rgb.bsdf").string());
  std::filesystem::remove_all(root);
}

TEST_CASE("the report has a protocol table only where a file of the run has that protocol",
          "[real]") {
  // A goniometer run without RGL (or Mini-Diff) files: one Cornell file, its "full" fit only,
  // while the protocol list also names the RGL ones.
  RealResults results;
  RealCase garnet;
  garnet.file = development_files()[40];
  REQUIRE(garnet.file.instrument == Instrument::cornell);
  results.cases.push_back(garnet);
  RealMethod method;
  method.name = "default";
  results.methods.push_back(method);
  results.protocols = {"full", "rgl-int", "rgl-inc"};
  RealRun run;
  run.training.log = 0.25;
  results.runs[{0, "full", 0}] = run;
  const std::string section = markdown_section(results);
  CHECK(section.find("### cornell (full)") != std::string::npos);
  CHECK(section.find("### rgl") == std::string::npos);
  CHECK(section.find("### mini-diff") == std::string::npos);
  // The same run with an RGL file has the RGL tables.
  RealCase paper;
  paper.file = development_files()[44];
  REQUIRE(paper.file.instrument == Instrument::rgl);
  results.cases.push_back(paper);
  results.runs[{1, "full", 0}] = run;
  const std::string both = markdown_section(results);
  CHECK(both.find("### cornell (full)") != std::string::npos);
  CHECK(both.find("### rgl (full)") != std::string::npos);
  CHECK(both.find("### rgl (rgl-int)") == std::string::npos);  // no file ran it
}
