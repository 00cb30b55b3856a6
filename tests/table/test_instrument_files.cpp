// Files as instruments write them: the Light Tec Mini-Diff V2 ASTM layout (blank lines in the
// header, CRLF, VARS without phi_s, spectral columns), the spectral -> RGB reduction, and
// files that are not data at all (Git LFS pointers).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "fit/fitter.h"
#include "model/fitted_brdf.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"
#include "formats/astm_format.h"
#include "formats/csv_format.h"
#include "formats/file_bytes.h"
#include "formats/merl_format.h"
#include "formats/number_text.h"
#include "formats/spectral_to_rgb.h"
#include "formats/table_format.h"
#include "formats/utia_format.h"
#include "json/table_io.h"
#include "math/errors.h"
#include "table/channel_artifact.h"
#include "table/horizon_taper.h"
#include "table/table_summary.h"

using namespace brdfmap;
using Catch::Contains;

namespace {

const std::string kRealLayout = BRDFMAP_TEST_DATA_DIR "/table/minidiff_red.astm";

/// The value fields of the first data row of a file, read with the generic helpers (not the
/// ASTM reader), to check what the reader made of them.
std::vector<double> first_row_values(const std::string& text, std::size_t angle_fields) {
  LineReader lines(text);
  while (auto line = lines.next()) {
    const std::string_view l = trim(*line);
    if (l.empty() || !(std::isdigit(static_cast<unsigned char>(l[0])))) continue;
    std::vector<double> values;
    const auto fields = split_fields(l, ',');
    for (std::size_t i = angle_fields; i < fields.size(); ++i)
      values.push_back(parse_number_field(fields[i]).value);
    return values;
  }
  return {};
}

const std::string kPointer =
    "version https://git-lfs.github.com/spec/v1\n"
    "oid sha256:4d7a214614ab2935c943f9e0ff69d22eadbb8f32b1258daaa5e2ca24d17e2393\n"
    "size 34992012\n";

/// The plastic the horizon-taper tests sample: GGX 0.2, r0 0.04, a red body.
GgxParameters taper_truth() {
  GgxParameters g;
  g.alpha_x = g.alpha_y = 0.2;
  g.r0 = {0.04, 0.04, 0.04};
  g.rho_d = {0.5, 0.17, 0.05};
  return g;
}

}  // namespace

TEST_CASE("the Mini-Diff V2 layout reads: blank header lines, CRLF, VARS without phi_s") {
  const std::string bytes = read_file_bytes(kRealLayout);
  REQUIRE(bytes.find("\r\n") != std::string::npos);  // the file keeps its CRLF line endings
  // Recognised by content even without the .astm extension.
  CHECK(detect_table_format(bytes, "export.txt") == TableFormat::astm);
  const BrdfTable t = read_table(bytes, "export.txt");
  CHECK(t.metadata.at("astm.LAB_NAME") == "Light Tec");
  CHECK(t.metadata.at("astm.SYSTEM_NAME") == "Mini-Diff V2");
  CHECK(t.metadata.at("astm.SAMPLE_NAME") == "R&Blue_5&5");
  CHECK_THAT(t.metadata.at("columns_inferred"), Contains("phi_s"));
  CHECK_THAT(t.metadata.at("channel_mapping"), Contains("spectral") && Contains("465nm"));
  const std::size_t rows = std::stoul(t.metadata.at("astm.NUM_POINTS"));
  CHECK(t.observed_count() == rows);
  // One phi_i, theta_o = 0 only at phi_o = 0: a grid whose other theta_o = 0 nodes are missing.
  REQUIRE(t.grid);
  CHECK(t.grid->phi_i.size() == 1);
  CHECK(t.grid->phi_i[0] == Approx(kPi));
  CHECK(t.missing_count() == t.grid->theta_i.size() * (t.grid->phi_o.size() - 1));
  CHECK(t.isotropic);
  CHECK(summarize_table(t).single_phi_i);
}

TEST_CASE("spectral columns map by wavelength: the red paint has R > B") {
  const std::string bytes = read_file_bytes(kRealLayout);
  const BrdfTable spectral = read_table(bytes, "red.astm");
  ReadOptions as_is;
  as_is.channels = ChannelMode::as_is;
  const BrdfTable file_order = read_table(bytes, "red.astm", as_is);
  REQUIRE(spectral.size() == file_order.size());
  std::size_t compared = 0;
  for (std::size_t i = 0; i < spectral.size(); ++i) {
    const BrdfSample& s = spectral.samples[i];
    if (s.missing || file_order.samples[i].value[2] <= 0.0) continue;
    // The file's 630 nm column is the largest on every row: the paint is red.
    REQUIRE(file_order.samples[i].value[2] > file_order.samples[i].value[0]);
    CHECK(s.value[0] > s.value[2]);                                // spectral: red
    CHECK(file_order.samples[i].value[0] < file_order.samples[i].value[2]);  // as-is: blue
    ++compared;
  }
  CHECK(compared > 200);
  // The first row reduced with the documented weights.
  const std::vector<double> values = first_row_values(bytes, 4);
  REQUIRE(values.size() == 3);
  const SpectralWeights w = spectral_to_rgb_weights({465.0, 525.0, 630.0});
  const BrdfSample& first = spectral.samples[0];  // theta_i 0, theta_o 0, phi_o 0: node 0
  REQUIRE_FALSE(first.missing);
  for (std::size_t c = 0; c < 3; ++c) {
    const double expected =
        w.weights[c][0] * values[0] + w.weights[c][1] * values[1] + w.weights[c][2] * values[2];
    CHECK(first.value[c] == Approx(expected).epsilon(1e-14));
  }
}

TEST_CASE("the colour-matching fit and the spectral weights behave as documented") {
  // Published CIE 1931 2-degree values: y-bar(555) = 1.000, x-bar(600) = 1.062,
  // z-bar(450) = 1.772 (the fit is within a few percent of them).
  CHECK(cie1931_xyz(555.0)[1] == Approx(1.0).epsilon(0.03));
  CHECK(cie1931_xyz(600.0)[0] == Approx(1.062).epsilon(0.03));
  CHECK(cie1931_xyz(450.0)[2] == Approx(1.772).epsilon(0.05));
  for (const std::vector<double>& nm : std::vector<std::vector<double>>{
           {550.0}, {465.0, 525.0, 630.0}, {630.0, 465.0, 525.0}, {400, 450, 500, 550, 600, 700}}) {
    const SpectralWeights w = spectral_to_rgb_weights(nm);
    for (std::size_t c = 0; c < 3; ++c) {
      REQUIRE(w.weights[c].size() == nm.size());
      double flat = 0.0;
      for (double weight : w.weights[c]) flat += 0.37 * weight;
      CHECK(flat == Approx(0.37).epsilon(1e-12));  // a flat spectrum is grey
    }
  }
  // Three samples near the primaries: each wavelength feeds mostly its own primary.
  const SpectralWeights w = spectral_to_rgb_weights({465.0, 525.0, 630.0});
  CHECK(w.weights[0][2] > 0.8);  // R from 630 nm
  CHECK(w.weights[1][1] > 0.6);  // G from 525 nm
  CHECK(w.weights[2][0] > 0.8);  // B from 465 nm
  // The order of the samples does not matter.
  const SpectralWeights shuffled = spectral_to_rgb_weights({630.0, 465.0, 525.0});
  CHECK(shuffled.weights[0][0] == Approx(w.weights[0][2]).epsilon(1e-12));
  CHECK_THROWS_AS(spectral_to_rgb_weights({300.0, 500.0}), InvalidArgument);
  CHECK_THROWS_AS(spectral_to_rgb_weights({500.0, 500.0}), InvalidArgument);
  CHECK_THROWS_AS(spectral_to_rgb_weights({}), InvalidArgument);

  CHECK(wavelength_from_column_name("465nm") == 465.0);
  CHECK(wavelength_from_column_name("532.5NM") == 532.5);
  for (const char* name : {"nm", "R", "465", "465 nm", "-465nm", "4e2nm", ".5nm", "5.nm",
                           "46.5.5nm", "465nmx", "465um"}) {
    INFO(name);
    CHECK_FALSE(wavelength_from_column_name(name));
  }
}

TEST_CASE("the real-layout red paint fits red: the horizon taper does not zero rho_d", "[fit]") {
  // Mini-Diff software tapers its values towards 0 at 90 deg; with this sparse layout the
  // diffuse separation falls back to a percentile of the samples, which took those zeros and
  // gave rho_d = 0 (a grey fit of a red paint).
  const BrdfTable table = read_table_file(kRealLayout);
  FitOptions options;
  options.quality = Quality::draft;
  const FitResult result = fit_brdf(table, options);
  REQUIRE(result.diagnostics.status != FitStatus::failed);
  const Rgb& rho_d = result.parameters.rho_d;
  INFO("rho_d " << rho_d[0] << " " << rho_d[1] << " " << rho_d[2]);
  CHECK(rho_d[0] > 0.3);
  CHECK(rho_d[0] > 2.0 * rho_d[1]);
  CHECK(rho_d[1] > rho_d[2]);
}

TEST_CASE("theta max: --theta-max reads an instrument's horizon taper as missing, and the fit improves",
          "[fit]") {
  // A Mini-Diff-like layout whose software tapers the values linearly to 0 from 75 to 90 deg.
  const AnisotropicGgx truth(taper_truth());
  BrdfTable table = sample_table(truth, SynthGrid::instrument({0, 20, 40, 60}, {180}, 3, 15, 89));
  for (BrdfSample& s : table.samples) {
    const double theta_o = radians_to_degrees(s.theta_o);
    if (theta_o > 75.0 + 1e-9) {
      for (double& v : s.value) v *= (90.0 - theta_o) / 15.0;
    }
  }
  const std::string csv = write_table(table, TableFormat::csv);
  ReadOptions cut;
  cut.theta_max_deg = 75.0;
  ReadOptions keep_all;  // an explicit 90 keeps every sample (no taper detection)
  keep_all.theta_max_deg = 90.0;
  const BrdfTable all = read_table(csv, "taper.csv", keep_all);
  const BrdfTable kept = read_table(csv, "taper.csv", cut);
  // This layout stops at 87 deg, where the ramp is still at a fifth of its start: the defaults
  // do not call that a taper (the next test has the layout that reaches the horizon).
  CHECK(read_table(csv, "taper.csv").metadata.count("horizon_taper") == 0);
  const TableSummary before = summarize_table(all), after = summarize_table(kept);
  CHECK(after.missing_count > before.missing_count);
  CHECK(kept.metadata.at("theta_max_deg") == "75");
  // Error against the truth where the instrument measured properly (theta_o <= 75).
  auto error = [&](const BrdfTable& input) {
    FitOptions options;
    options.quality = Quality::draft;
    const FitResult r = fit_brdf(input, options);
    REQUIRE(r.diagnostics.status != FitStatus::failed);
    const FittedBrdf model(r.parameters);
    double num = 0.0, den = 0.0;
    for (const BrdfSample& s : table.samples) {
      if (s.theta_o > degrees_to_radians(75.0) + 1e-9) continue;
      const Vec3 k1 = direction_from_spherical(s.theta_i, s.phi_i);
      const Vec3 k2 = direction_from_spherical(s.theta_o, s.phi_o);
      const Rgb f = *model.evaluate(k1, k2), t = *truth.evaluate(k1, k2);
      for (int c = 0; c < 3; ++c) {
        num += (f[c] - t[c]) * (f[c] - t[c]) * k1.z * k1.z;
        den += t[c] * t[c] * k1.z * k1.z;
      }
    }
    return std::sqrt(num / den);
  };
  const double with_taper = error(all), without = error(kept);
  INFO("relRMS with the taper " << with_taper << ", read with --theta-max 75 " << without);
  CHECK(without < 0.8 * with_taper);
  CHECK(without < 0.05);
  ReadOptions bad;
  bad.theta_max_deg = 95.0;
  CHECK_THROWS_AS(read_table(csv, "taper.csv", bad), InvalidArgument);
}

TEST_CASE("the ASTM reader rejects each class of bad instrument header with a precise message") {
  const std::string spectral_vars = "VARS theta_i,phi_i,theta_s,465nm,525nm,630nm\r\n\r\n";
  const std::string row7 = "0,3.14159265358979,0.1,0,4.2,4.4,5.0\r\n";
  // Accepted: blank lines and CRLF inside the header, NUM_POINTS after them, phi_s inferred.
  const BrdfTable ok = read_astm_table(
      "LAB_NAME Light Tec\r\n\r\nSYSTEM_NAME x\r\n\r\nNUM_POINTS 2\r\n" + spectral_vars + row7 +
          "0.5,3.14159265358979,0.1,1,4.2,4.4,5.0\r\n",
      "ok.astm");
  CHECK(ok.observed_count() == 2);
  CHECK(ok.metadata.count("columns_inferred") == 1);

  // VARS and the first data row disagree by more than phi_s: both named, with line numbers.
  CHECK_THROWS_WITH(
      read_astm_table("NUM_POINTS 1\r\n" + spectral_vars + "0,3.1,0.1,0,0,4.2,4.4,5.0\r\n",
                      "a.astm"),
      Contains("line 2") && Contains("names 6 columns") && Contains("line 4") &&
          Contains("has 8 fields"));
  // One field more, but VARS does not start with the standard angles: no guess.
  CHECK_THROWS_WITH(
      read_astm_table("NUM_POINTS 1\nVARS a,b,c,465nm,525nm,630nm\n\n" + row7, "b.astm"),
      Contains("line 2") && Contains("inferred only when VARS starts theta_i,phi_i,theta_s"));
  // One field more and the 4th name is an angle: VARS names the angles, the row is wrong.
  CHECK_THROWS_WITH(
      read_astm_table("NUM_POINTS 1\nVARS theta_i,phi_i,theta_s,phi_s,R,G\n\n" + row7, "c.astm"),
      Contains("names 6 columns") && Contains("has 7 fields"));
  // Inferred layout, then a row that lost a field.
  CHECK_THROWS_WITH(read_astm_table("NUM_POINTS 2\n" + spectral_vars + row7 + "0,3.1,0.1,4,4,5\n",
                                    "d.astm"),
                    Contains("line 5") && Contains("expected 7") && Contains("inferred phi_s") &&
                        Contains("got 6"));
  // Wavelength columns mixed with others.
  CHECK_THROWS_WITH(read_astm_table("NUM_POINTS 1\nVARS theta_i,phi_i,theta_s,phi_s,465nm,G,B\n\n" +
                                        row7, "e.astm"),
                    Contains("line 2") && Contains("mixes") && Contains("'465nm'") &&
                        Contains("'G'") && Contains("channel mode as-is") && !Contains("--"));
  // A wavelength outside the colour-matching functions, and one given twice.
  CHECK_THROWS_WITH(read_astm_table("NUM_POINTS 1\nVARS theta_i,phi_i,theta_s,465nm,525nm,900nm\n\n" +
                                        row7, "f.astm"),
                    Contains("field VARS") && Contains("'900nm'") && Contains("360-830"));
  CHECK_THROWS_WITH(read_astm_table("NUM_POINTS 1\nVARS theta_i,phi_i,theta_s,465nm,465.0nm,630nm\n\n" +
                                        row7, "g.astm"),
                    Contains("'465nm' and '465.0nm'") && Contains("same wavelength"));
  // --channels spectral on R, G, B names; --channels as-is on more than 3 columns.
  const std::string rgb = "NUM_POINTS 1\nVARS theta_i,phi_i,theta_s,phi_s,R,G,B\n\n" + row7;
  CHECK_THROWS_WITH(read_astm_table(rgb, "h.astm", ChannelMode::spectral),
                    Contains("line 2") && Contains("'R'") && Contains("not named by a wavelength"));
  CHECK_THROWS_WITH(
      read_astm_table("NUM_POINTS 1\nVARS theta_i,phi_i,theta_s,400nm,500nm,600nm,700nm\n\n"
                      "0,0,0,0,1,1,1,1\n",
                      "i.astm", ChannelMode::as_is),
      Contains("4 value columns") && Contains("--channels as-is reads 1"));
  // A key repeated across a blank line is still a duplicate.
  CHECK_THROWS_WITH(read_astm_table("NUM_POINTS 1\n\nNUM_POINTS 1\n" + spectral_vars + row7, "j.astm"),
                    Contains("line 3") && Contains("appears twice") && Contains("line 1"));
  // A non-numeric line after the first data row is a bad row, not a late header line.
  CHECK_THROWS_WITH(read_astm_table("NUM_POINTS 2\n" + spectral_vars + row7 + "SAMPLE x\n", "k.astm"),
                    Contains("line 5") && Contains("expected 7"));
  CHECK_THROWS_WITH(read_table(rgb, "l.csv", [] {
                      ReadOptions o;
                      o.format = TableFormat::csv;
                      o.channels = ChannelMode::spectral;
                      return o;
                    }()),
                    Contains("spectral applies to ASTM"));
  CHECK(parse_channel_mode("as-is") == ChannelMode::as_is);
  CHECK(to_string(ChannelMode::automatic) == "auto");
  CHECK_THROWS_WITH(parse_channel_mode("rgb"), Contains("auto, spectral, as-is"));
}

TEST_CASE("a Git LFS pointer is named as such by every reader and by detection") {
// Why a macro: Catch's combined matchers keep references to their parts, so they cannot be
// stored in a variable and reused.
#define says_pointer                                                               \
  Contains("Git LFS pointer") && Contains("x.binary") && Contains("34992012 bytes") && \
      Contains("git lfs pull")
  CHECK_THROWS_WITH(read_merl_table(kPointer, "x.binary"), says_pointer);
  CHECK_THROWS_WITH(read_utia_table(kPointer, "x.binary", UtiaEncoding::linear), says_pointer);
  CHECK_THROWS_WITH(read_astm_table(kPointer, "x.binary"), says_pointer);
  CHECK_THROWS_WITH(read_csv_table(kPointer, "x.binary"), says_pointer);
  CHECK_THROWS_WITH(detect_table_format(kPointer, "x.binary"), says_pointer);
  for (TableFormat format : {TableFormat::csv, TableFormat::json, TableFormat::utia,
                             TableFormat::merl, TableFormat::astm}) {
    ReadOptions options;
    options.format = format;
    CHECK_THROWS_WITH(read_table(kPointer, "x.binary", options), says_pointer);
  }
  // Without a size line the message still names the pointer; a file that merely mentions
  // git-lfs later on is not one.
  CHECK_THROWS_WITH(read_merl_table("version https://git-lfs.github.com/spec/v1\n", "y.binary"),
                    Contains("y.binary") && Contains("Git LFS pointer"));
  CHECK_THROWS_WITH(read_merl_table("# version https://git-lfs\n", "z.binary"),
                    Contains("12-byte header") || Contains("dimensions"));
#undef says_pointer
}

TEST_CASE("horizon taper: found where the values ramp to 0 at the horizon, at the ramp's start, and nowhere else",
          "[fit]") {
  const AnisotropicGgx truth(taper_truth());
  // Read back as a file is (a CSV of the scan layout is read as a grid, the readers' layout for
  // scans), with every sample kept: detect_horizon_taper sees what the readers give it.
  ReadOptions keep_all;
  keep_all.theta_max_deg = 90.0;
  auto as_read = [&](const BrdfTable& t) {
    const BrdfTable read = read_table(write_table(t, TableFormat::csv), "scan.csv", keep_all);
    REQUIRE(read.grid);
    return read;
  };
  const BrdfTable clean = sample_table(truth, SynthGrid::instrument({0, 20, 40, 60}, {180}, 1, 10, 90));
  auto tapered = [&](double start) {
    BrdfTable t = clean;
    for (BrdfSample& s : t.samples) {
      const double theta_o = radians_to_degrees(s.theta_o);
      if (theta_o > start + 1e-9) {
        for (double& v : s.value) v *= (90.0 - theta_o) / (90.0 - start);
      }
    }
    return t;
  };
  // A BRDF up to the horizon (a body, a lobe whose value grows at grazing) has no taper.
  CHECK_FALSE(detect_horizon_taper(as_read(clean)));
  CHECK_FALSE(detect_horizon_taper(clean));  // scattered (not read): no scans
  GgxParameters body;  // r0 = 0: Lambert's term alone
  body.r0 = {0.0, 0.0, 0.0};
  body.rho_d = {0.3, 0.3, 0.3};
  CHECK_FALSE(detect_horizon_taper(
      as_read(sample_table(AnisotropicGgx(body), SynthGrid::instrument({0, 30, 60}, {180}, 1, 10, 90)))));
  // Ramps up to 15 deg long (the Mini-Diff's) are read exactly (horizon_taper.h).
  for (double start : {75.0, 78.0, 80.0}) {
    INFO("ramp from " << start << " deg");
    const std::optional<HorizonTaper> taper = detect_horizon_taper(as_read(tapered(start)));
    REQUIRE(taper);
    CHECK(taper->start_deg == Approx(start).margin(1e-9));
    CHECK(taper->tapered == taper->scans);
  }
  // A few tapered scans among untapered ones are not a table's taper.
  BrdfTable some = clean;
  for (BrdfSample& s : some.samples) {
    const double theta_o = radians_to_degrees(s.theta_o), phi_o = radians_to_degrees(s.phi_o);
    if (theta_o > 75.0 + 1e-9 && phi_o < 45.0) {
      for (double& v : s.value) v *= (90.0 - theta_o) / 15.0;
    }
  }
  CHECK_FALSE(detect_horizon_taper(as_read(some)));
  // The fit says what the reader left out.
  const std::string csv = write_table(tapered(75.0), TableFormat::csv);
  FitOptions options;
  options.quality = Quality::draft;
  const FitResult fit = fit_brdf(read_table(csv, "taper.csv"), options);
  bool noted = false;
  for (const std::string& note : fit.diagnostics.notes) noted = noted || note.find("towards the horizon above 75 deg") != std::string::npos;
  CHECK(noted);
}

namespace {

/// A glossy grey plastic on the Mini-Diff's layout up to 75 deg, read back as a file is (a grid).
BrdfTable glossy_scans(const GgxParameters& truth) {
  ReadOptions keep_all;
  keep_all.theta_max_deg = 90.0;
  const BrdfTable t = sample_table(AnisotropicGgx(truth), SynthGrid::instrument({0, 20, 40, 60}, {180}, 1, 10, 75));
  return read_table(write_table(t, TableFormat::csv), "scan.csv", keep_all);
}

GgxParameters glossy_truth() {
  GgxParameters g;
  g.alpha_x = g.alpha_y = 0.05;
  g.r0 = {0.04, 0.04, 0.04};
  g.rho_d = {0.1, 0.1, 0.1};
  return g;
}

/// The Mini-Diff's artifact copied: at theta_i = 60 deg in the plane of incidence (phi_o = 0),
/// channel 0 stays at 60 % of its peak from theta_o = `from` to the last node while the others
/// fall as the lobe does. Returns the indices of the samples it changed.
std::vector<std::size_t> add_bright_column(BrdfTable& table, double from) {
  double peak = 0.0;
  for (const BrdfSample& s : table.samples) {
    if (!s.missing && std::abs(radians_to_degrees(s.theta_i) - 60.0) < 1e-6) peak = std::max(peak, s.value[0]);
  }
  std::vector<std::size_t> changed;
  for (std::size_t i = 0; i < table.samples.size(); ++i) {
    BrdfSample& s = table.samples[i];
    if (s.missing || std::abs(radians_to_degrees(s.theta_i) - 60.0) > 1e-6 || std::abs(s.phi_o) > 1e-9) continue;
    if (radians_to_degrees(s.theta_o) < from - 1e-9) continue;
    s.value[0] = 0.6 * peak;
    changed.push_back(i);
  }
  return changed;
}

}  // namespace

TEST_CASE("a wavelength column that stays bright towards grazing is found where it is, and nowhere else",
          "[fit]") {
  BrdfTable table = glossy_scans(glossy_truth());
  REQUIRE(table.grid);
  CHECK(detect_channel_artifact(table).samples.empty());
  const std::vector<std::size_t> changed = add_bright_column(table, 66.0);
  REQUIRE(changed.size() == 10);  // theta_o 66 ... 75
  const ChannelArtifact found = detect_channel_artifact(table);
  REQUIRE(found.runs.size() == 1);
  const ChannelArtifactRun& run = found.runs.front();
  CHECK(run.theta_i_deg == Approx(60.0));
  CHECK(run.phi_o_deg == Approx(0.0).margin(1e-9));
  CHECK(run.theta_o_to_deg == Approx(75.0));
  CHECK(run.channel == 0);
  // The run starts where the others have fallen far enough below the column (within 2 nodes of
  // where it was put), and every sample it names is one that was changed.
  CHECK(run.theta_o_from_deg >= 66.0 - 1e-9);
  CHECK(run.theta_o_from_deg <= 68.0 + 1e-9);
  CHECK(found.samples.size() >= 8);
  for (std::size_t i : found.samples) CHECK(std::find(changed.begin(), changed.end(), i) != changed.end());
  // What reflectance does is not flagged: a coloured metal's highlight (its colour stays along
  // the lobe), a grey lobe over a red body (the tail falls to the body's colour), a broad lobe
  // whose channels stay bright together. The same scans unread (a scattered table) are scans too.
  GgxParameters metal = glossy_truth();
  metal.r0 = {0.95, 0.64, 0.54};
  metal.rho_d = {0.01, 0.01, 0.01};
  CHECK(detect_channel_artifact(glossy_scans(metal)).samples.empty());
  GgxParameters red_body = glossy_truth();
  red_body.rho_d = {0.5, 0.17, 0.05};
  CHECK(detect_channel_artifact(glossy_scans(red_body)).samples.empty());
  GgxParameters broad = glossy_truth();
  broad.alpha_x = broad.alpha_y = 0.3;
  broad.rho_d = {0.005, 0.005, 0.005};
  CHECK(detect_channel_artifact(glossy_scans(broad)).samples.empty());
  BrdfTable scattered = sample_table(AnisotropicGgx(glossy_truth()), SynthGrid::instrument({0, 20, 40, 60}, {180}, 1, 10, 75));
  CHECK(add_bright_column(scattered, 66.0).size() == 10);
  CHECK(detect_channel_artifact(scattered).samples.size() == found.samples.size());
}

TEST_CASE("the fit leaves a bright column out and says where; --instrument-artifacts keep fits it", "[fit]") {
  BrdfTable table = glossy_scans(glossy_truth());
  add_bright_column(table, 66.0);
  const std::size_t flagged = detect_channel_artifact(table).samples.size();
  REQUIRE(flagged > 0);
  FitOptions options;
  options.quality = Quality::draft;
  const FitResult left_out = fit_brdf(table, options);
  REQUIRE(left_out.diagnostics.status != FitStatus::failed);
  CHECK(left_out.diagnostics.missing_samples == table.missing_count() + flagged);
  bool named = false;
  for (const std::string& note : left_out.diagnostics.notes) {
    if (note.find("left out of the fit") != std::string::npos) {
      named = true;
      CHECK_THAT(note, Contains(std::to_string(flagged) + " samples") && Contains("theta_i 60") &&
                           Contains("phi_o 0 deg") && Contains("-75 deg"));
    }
  }
  CHECK(named);
  options.instrument_artifacts = InstrumentArtifacts::keep;
  const FitResult kept = fit_brdf(table, options);
  CHECK(kept.diagnostics.missing_samples == table.missing_count());
  for (const std::string& note : kept.diagnostics.notes) CHECK(note.find("left out of the fit") == std::string::npos);
  // Left out, the grey highlight stays grey: channel 0's peak amplitude within 5 % of channel 1's.
  const std::optional<Rgb> f = FittedBrdf(left_out.parameters)
                                   .evaluate(direction_from_spherical(degrees_to_radians(60.0), kPi),
                                             direction_from_spherical(degrees_to_radians(60.0), 0.0));
  REQUIRE(f);
  CHECK((*f)[0] == Approx((*f)[1]).epsilon(0.05));
}
