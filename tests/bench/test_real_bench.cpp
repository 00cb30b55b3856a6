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
#include "real/real_mirror_floor.h"
#include "real/real_presets.h"
#include "real/real_protocols.h"
#include "real/real_report.h"
#include "real/real_ring_reference.h"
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

/// A Mini-Diff-like table (phi_i 180 deg) with a known mirror asymmetry: m + eps = c r on the
/// side 0 < phi_s < 180 deg, c / r on the other, so every pair's geometric mean is c - eps and
/// each row of a pair misses it by ln r in log. Rows in the plane of incidence (their own mirror
/// image) hold 1000, far from anything, so a score that took them in would show it.
constexpr double kAsymmetryC = 2.0;
BrdfTable asymmetric_table(double r) {
  BrdfTable table = sample_table(Lambert({0.5, 0.5, 0.5}),
                                 SynthGrid::instrument({0, 20, 40, 60}, {180}, 1, 10, 90));
  for (BrdfSample& s : table.samples) {
    const long long phi = std::llround(deg(s.phi_o)) % 360;
    const bool in_plane = std::llround(deg(s.theta_o)) == 0 || phi == 0 || phi == 180;
    const double v =
        in_plane ? 1000.0 : (phi < 180 ? kAsymmetryC * r : kAsymmetryC / r) - kLogOffset;
    s.value = {v, v, v};
  }
  return table;
}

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

TEST_CASE("the mirror floor is the geometric mean of a row and its partner, clamped as scored",
          "[real]") {
  const Rgb v = mirror_floor_value({1.0, -2.0, 3.0}, {4.0, 0.0, -1.0});
  CHECK(v[0] == Approx(std::sqrt((1.0 + kLogOffset) * (4.0 + kLogOffset)) - kLogOffset));
  CHECK(v[1] == 0.0);  // both clamped at 0
  CHECK(v[2] == Approx(std::sqrt((3.0 + kLogOffset) * kLogOffset) - kLogOffset));
  // The value is the one that minimises the pair's summed squared log error.
  auto pair_error = [](double f) {
    return std::pow(std::log((f + kLogOffset) / (1.0 + kLogOffset)), 2) +
           std::pow(std::log((f + kLogOffset) / (4.0 + kLogOffset)), 2);
  };
  CHECK(pair_error(v[0]) < pair_error(v[0] * 1.01));
  CHECK(pair_error(v[0]) < pair_error(v[0] * 0.99));
  CHECK(pair_error(v[0]) < pair_error(2.5));  // the arithmetic mean
}

TEST_CASE("the mirror floor is 0 on a symmetric table and ln r on a known asymmetry", "[real]") {
  // Symmetric: the values depend on phi_s only through |phi_s - phi_i|.
  BrdfTable symmetric = angle_table(SynthGrid::instrument({0, 20, 40, 60}, {180}, 1, 10, 90));
  for (BrdfSample& s : symmetric.samples)
    s.value = {1.0 + deg(s.theta_o), 1.0 + deg(s.theta_i), 1.0 + std::fabs(deg(s.phi_o) - 180.0)};
  const std::vector<std::size_t> kept = kept_rows(symmetric, Instrument::mini_diff);
  for (const std::string key : {"a", "b", "c"}) {
    const RealFold fold =
        split_protocol(protocol(Instrument::mini_diff, key), symmetric, kept, 1).at(0);
    const std::optional<RealScore> floor = mirror_floor_score(symmetric, fold.held, kept);
    REQUIRE(floor);
    CHECK(floor->rows > 0);
    CHECK(floor->log == Approx(0.0).margin(1e-12));
    CHECK(floor->rel == Approx(0.0).margin(1e-12));
  }

  const double r = 1.2, c = kAsymmetryC, e = kLogOffset;
  const BrdfTable table = asymmetric_table(r);
  const std::vector<std::size_t> rows = kept_rows(table, Instrument::mini_diff);
  // (c): every held-out row (50 <= phi_s <= 130) has its partner at 230-310 deg.
  const RealFold c_fold =
      split_protocol(protocol(Instrument::mini_diff, "c"), table, rows, 1).at(0);
  const std::optional<RealScore> gap = mirror_floor_score(table, c_fold.held, rows);
  REQUIRE(gap);
  CHECK(gap->rows == 4u * 75 * 9);
  CHECK(gap->holes == 0);
  CHECK(gap->log == Approx(std::log(r)).epsilon(1e-12));
  // All held-out rows on one side: f - m = c (1 - r), m = c r - eps, the cos weights cancel.
  CHECK(gap->rel == Approx(c * (r - 1.0) / (c * r - e)).epsilon(1e-12));
  // Every kept row: both sides, as many rows each at every incidence.
  const std::optional<RealScore> all = mirror_floor_score(table, rows, rows);
  REQUIRE(all);
  CHECK(all->log == Approx(std::log(r)).epsilon(1e-12));
  const double both = std::sqrt((std::pow(c * (1.0 - r), 2) + std::pow(c * (1.0 - 1.0 / r), 2)) /
                                (std::pow(c * r - e, 2) + std::pow(c / r - e, 2)));
  CHECK(all->rel == Approx(both).epsilon(1e-12));
}

TEST_CASE("the normal-incidence ring references: 0 on an isotropic ring, the known miss on an uneven one",
          "[real]") {
  // theta_i = 0 rows hold (1 + theta_s) (1 + k sin phi_s): k = 0 is an isotropic ring; with k > 0
  // the gap (phi_s 50-130 deg) is the ring's bright side. Other
  // incidences hold `other`, which the references count as exact.
  auto ring_table = [](double k, double other) {
    BrdfTable table = sample_table(Lambert({0.5, 0.5, 0.5}), SynthGrid::instrument({0, 20, 40, 60}, {180}, 1, 10, 90));
    for (BrdfSample& s : table.samples) {
      const double v = s.theta_i > 1e-9 ? other : (1.0 + deg(s.theta_o)) * (1.0 + k * std::sin(s.phi_o));
      s.value = {v, v, v};
    }
    return table;
  };
  const RealProtocol& gap = protocol(Instrument::mini_diff, "c");
  const BrdfTable isotropic = ring_table(0.0, 1000.0);
  const std::vector<std::size_t> kept = kept_rows(isotropic, Instrument::mini_diff);
  const std::vector<RealFold> folds = split_protocol(gap, isotropic, kept, 1);
  for (const RingMean source : {RingMean::training, RingMean::held_out}) {
    const std::optional<RealScore> ring = normal_ring_reference(isotropic, folds, source);
    REQUIRE(ring);
    CHECK(ring->holes == 0);
    CHECK(ring->log == Approx(0.0).margin(1e-12));
    CHECK(ring->rel == Approx(0.0).margin(1e-12));
  }
  // k = 0.2, other incidences 0 (exact, and nothing in rel's denominator): every ring's miss is
  // its azimuth profile's, scaled by 1 + theta_s alike in the error and the measurement, so rel is
  // one ring's, computed here by hand for both means.
  const double k = 0.2;
  const BrdfTable uneven = ring_table(k, 0.0);
  const std::vector<RealFold> uneven_folds = split_protocol(gap, uneven, kept, 1);
  const std::optional<RealScore> trained = normal_ring_reference(uneven, uneven_folds, RingMean::training);
  const std::optional<RealScore> floor = normal_ring_reference(uneven, uneven_folds, RingMean::held_out);
  REQUIRE(trained);
  REQUIRE(floor);
  std::vector<double> held, training;
  for (int p = 0; p < 360; p += 10) {
    const double v = 1.0 + k * std::sin(degrees_to_radians(p));
    (p >= 50 && p <= 130 ? held : training).push_back(v);
  }
  auto mean = [](const std::vector<double>& v) {
    double sum = 0.0;
    for (double x : v) sum += x;
    return sum / static_cast<double>(v.size());
  };
  auto rel_of = [&](double prediction) {
    double se = 0.0, sm = 0.0;
    for (double v : held) {
      se += (prediction - v) * (prediction - v);
      sm += v * v;
    }
    return std::sqrt(se / sm);
  };
  CHECK(floor->rel == Approx(rel_of(mean(held))).epsilon(1e-9));
  CHECK(trained->rel == Approx(rel_of(mean(training))).epsilon(1e-9));
  CHECK(trained->rel > floor->rel);
  CHECK(trained->holes == 0);
}

TEST_CASE("rows without a measured mirror partner are not scored by the mirror floor", "[real]") {
  const double r = 1.2;
  BrdfTable table = asymmetric_table(r);
  // The plane of incidence is its own mirror image: theta_s = 0 and phi_s 0 and 180 deg.
  std::vector<std::size_t> kept = kept_rows(table, Instrument::mini_diff);
  const std::optional<RealScore> all = mirror_floor_score(table, kept, kept);
  REQUIRE(all);
  CHECK(all->holes == 4u * (1 + 75 * 2));
  CHECK(all->rows == kept.size() - all->holes);

  // The partners of the (c) rows at theta_i = 20 deg not measured; one partner at theta_i = 40
  // deg moved by 0.2 deg (beyond the tolerance), another by 0.01 deg (within it).
  std::size_t moved_far = 0, moved_near = 0;
  for (std::size_t k = 0; k < table.samples.size(); ++k) {
    BrdfSample& s = table.samples[k];
    const long long phi = std::llround(deg(s.phi_o)), theta = std::llround(deg(s.theta_o));
    if (std::llround(deg(s.theta_i)) == 20 && theta > 0 && phi >= 230 && phi <= 310) {
      s.missing = true;
      s.value = {NAN, NAN, NAN};
    }
    if (std::llround(deg(s.theta_i)) == 40 && theta == 30 && phi == 270) {
      s.phi_o += degrees_to_radians(0.2);
      moved_far = k;
    }
    if (std::llround(deg(s.theta_i)) == 40 && theta == 30 && phi == 250) {
      s.phi_o += degrees_to_radians(0.01);
      moved_near = k;
    }
  }
  REQUIRE(moved_far > 0);
  REQUIRE(moved_near > 0);
  kept = kept_rows(table, Instrument::mini_diff);
  const RealFold fold = split_protocol(protocol(Instrument::mini_diff, "c"), table, kept, 1).at(0);
  const std::vector<std::optional<std::size_t>> partners = mirror_partners(table, fold.held, kept);
  std::size_t found = 0;
  for (std::size_t k = 0; k < fold.held.size(); ++k) {
    const BrdfSample& s = table.samples[fold.held[k]];
    const long long phi = std::llround(deg(s.phi_o)), theta = std::llround(deg(s.theta_o));
    const bool at_20 = std::llround(deg(s.theta_i)) == 20;
    const bool far = std::llround(deg(s.theta_i)) == 40 && theta == 30 && phi == 90;
    CHECK(partners[k].has_value() == !(at_20 || far));
    if (std::llround(deg(s.theta_i)) == 40 && theta == 30 && phi == 110) {
      REQUIRE(partners[k]);
      CHECK(*partners[k] == moved_near);
    }
    found += partners[k] ? 1 : 0;
  }
  const std::optional<RealScore> gap = mirror_floor_score(table, fold.held, kept);
  REQUIRE(gap);
  CHECK(gap->rows == found);
  CHECK(gap->holes == 75u * 9 + 1);
  CHECK(gap->rows + gap->holes == fold.held.size());
  // The rows left out change nothing: each scored row still misses by ln r exactly.
  CHECK(gap->log == Approx(std::log(r)).epsilon(1e-12));

  // A table with two phi_i has no floor.
  const BrdfTable two = angle_table(SynthGrid::instrument({20, 40}, {0, 90}, 10, 30, 80));
  const std::vector<std::size_t> two_kept = kept_rows(two, Instrument::mini_diff);
  CHECK_FALSE(single_incidence_azimuth(two, two_kept));
  CHECK_FALSE(mirror_floor_score(two, two_kept, two_kept));
}

TEST_CASE("the report shows the mirror floor in the medians, the CSVs and beside the goals",
          "[real]") {
  RealResults results;
  RealMethod method;
  method.name = "default";
  results.methods.push_back(method);
  results.protocols = {"c"};
  // Two Mini-Diff files: the fit's (c) log/rel against floors 0.1/0.2 and 0.1/0.1.
  const double own[2][2] = {{0.14, 0.35}, {0.25, 0.15}};
  const double floor[2][2] = {{0.1, 0.2}, {0.1, 0.1}};
  for (std::size_t c = 0; c < 2; ++c) {
    RealCase rc;
    rc.file = development_files()[c];
    REQUIRE(rc.file.instrument == Instrument::mini_diff);
    rc.baseline["c"] = RealScore{0.05, 0.05, 10, 0};
    rc.mirror_floor["c"] = RealScore{floor[c][0], floor[c][1], 10, 2};
    results.cases.push_back(rc);
    RealRun run;
    run.held = RealScore{own[c][0], own[c][1], 10, 0};
    run.training = RealScore{0.1, 0.1, 40, 0};
    results.runs[{c, "c", 0}] = run;
  }
  const std::string section = markdown_section(results);
  CHECK(section.find("| mini-diff | c | mirror floor (best symmetric) | 2 | 0.100 (0.100–0.100) | "
                     "0.150 (0.100–0.200) |") != std::string::npos);
  // log: 0.14 <= 1.5 x 0.1 (file 1 only), 2x on file 1; rel: 0.15 <= 1.5 x 0.1 (file 2),
  // 0.35 <= 2 x 0.2 and 0.15 <= 2 x 0.1 (both).
  CHECK(section.find("- Mirror floor (a reference, not a goal), brdfmap default, mini-diff (c) "
                     "azimuth gap: held-out log within 1.5x of the floor on 1 of 2 files, within "
                     "2x on 1; rel within 1.5x on 1, within 2x on 2") != std::string::npos);
  // The existing goal line is unchanged: neither file within 1.5x of linear in phi.
  CHECK(section.find("(c) azimuth gap: log and rel <= 1.5x linear-in-phi's, 0 of 2 files") !=
        std::string::npos);

  const std::map<std::string, std::string> csv = csv_files(results);
  REQUIRE(csv.size() == 1);
  const std::string& text = csv.begin()->second;
  const std::size_t columns = std::count(text.begin(), text.begin() + text.find('\n'), ',');
  std::size_t floors = 0, start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    CHECK(static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) == columns);
    if (line.find(",c,mirror floor,10,0,0.1,") != std::string::npos) ++floors;
    start = end + 1;
  }
  CHECK(floors == 2);
  // Without a floor (a Cornell-like table, no pair) nothing is reported.
  results.cases[0].mirror_floor["c"] = RealScore{};
  CHECK(markdown_section(results).find("0.150 (0.100–0.200)") == std::string::npos);
}
