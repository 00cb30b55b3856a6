// The brdfmap info / convert / synth commands, run as a real process.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "export/rgl_writer.h"
#include "formats/csv_format.h"
#include "formats/file_bytes.h"
#include "formats/rgl_format.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"
#include "table/channel_artifact.h"
#include "table/rgl_test_file.h"

namespace {

const std::string kBinary = BRDFMAP_BINARY_DIR "/server/cli/brdfmap";
const std::string kData = BRDFMAP_TEST_DATA_DIR "/table/";

struct Run {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr
};

Run run(const std::string& arguments) {
  Run result;
  const std::string command = kBinary + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// A fresh scratch directory per test case and process (parallel builds share /tmp), removed
/// when the test case ends.
class Scratch {
 public:
  explicit Scratch(const std::string& name)
      : dir_(std::filesystem::temp_directory_path() /
             ("brdfmap_test_cli_" + name + "_" + std::to_string(getpid()))) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~Scratch() {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  std::filesystem::path operator/(const std::string& name) const { return dir_ / name; }

 private:
  std::filesystem::path dir_;
};

}  // namespace

TEST_CASE("brdfmap info on a synthetic UTIA file prints the right figures") {
  const Scratch dir("utia");
  const std::string file = (dir / "sub" / "demo.bin").string();  // parent is created
  const Run synth =
      run("synth --model ggx --alpha-x 0.3 --alpha-y 0.1 --theta-cutoff 45 --seed 3 --out " + file);
  INFO(synth.output);
  REQUIRE(synth.exit_code == 0);
  CHECK(std::filesystem::file_size(file) == 1990656);
  const Run info = run("info " + file);
  INFO(info.output);
  REQUIRE(info.exit_code == 0);
  // theta in {0, 15, 30, 45} of 6 values is kept: 4 * 48 * 4 * 48 = 36864 observed.
  CHECK_THAT(info.output, Catch::Contains("format: utia\n"));
  CHECK_THAT(info.output, Catch::Contains("encoding: linear\n"));
  CHECK_THAT(info.output, Catch::Contains("samples: 82944\n"));
  CHECK_THAT(info.output, Catch::Contains("observed: 36864\n"));
  CHECK_THAT(info.output, Catch::Contains("missing: 46080\n"));
  CHECK_THAT(info.output, Catch::Contains("missing fraction: 0.555556\n"));
  CHECK_THAT(info.output, Catch::Contains("layout: grid 6 x 48 x 6 x 48"));
  CHECK_THAT(info.output, Catch::Contains("theta_i range (deg): 0 .. 45\n"));
  CHECK_THAT(info.output, Catch::Contains("phi_o range (deg): 0 .. 352.5\n"));
  CHECK_THAT(info.output, Catch::Contains("negative values: 0\n"));
  CHECK_THAT(info.output, Catch::Contains("nan values in source: 138240\n"));  // 46080 * 3
  // The same seed writes the same bytes.
  const std::string again = (dir / "again.bin").string();
  REQUIRE(
      run("synth --alpha-x 0.3 --alpha-y 0.1 --model ggx --seed 3 --theta-cutoff 45 --out " + again)
          .exit_code == 0);
  CHECK(brdfmap::read_file_bytes(file) == brdfmap::read_file_bytes(again));
}

TEST_CASE("brdfmap info on the hand-written ASTM file prints its figures") {
  const Run info = run("info " + kData + "tiny.astm");
  INFO(info.output);
  REQUIRE(info.exit_code == 0);
  CHECK_THAT(info.output, Catch::Contains("format: astm\n"));
  CHECK_THAT(info.output, Catch::Contains("samples: 3\n"));
  CHECK_THAT(info.output, Catch::Contains("missing: 0\n"));
  CHECK_THAT(info.output, Catch::Contains("layout: scattered\n"));
  CHECK_THAT(info.output, Catch::Contains("theta_i range (deg): 0 .. 75\n"));
  CHECK_THAT(info.output, Catch::Contains("theta_o range (deg): 15 .. 45\n"));
  CHECK_THAT(info.output, Catch::Contains("phi_i range (deg): 0 .. 270\n"));
  CHECK_THAT(info.output, Catch::Contains("value R range: 0.01 .. 1.5\n"));
  CHECK_THAT(info.output, Catch::Contains("value B range: -0.005 .. 3\n"));
  CHECK_THAT(info.output, Catch::Contains("negative values: 1\n"));
  CHECK_THAT(info.output, Catch::Contains("metadata astm.SAMPLE_NAME: painted aluminium\n"));
}

TEST_CASE("the format option works before or after the file and overrides detection") {
  const std::string file = kData + "tiny.csv";
  CHECK(run("info --format csv " + file).exit_code == 0);
  CHECK(run("info " + file + " --format=csv").exit_code == 0);
  const Run forced = run("info " + file + " --format json");
  CHECK(forced.exit_code == 3);
  CHECK_THAT(forced.output, Catch::Contains("byte offset"));
}

TEST_CASE("exit codes are 2 for usage 3 for bad input 4 for an unreadable file and 0 for help") {
  const Scratch dir("codes");
  CHECK(run("info --bogus " + kData + "tiny.csv").exit_code == 2);
  CHECK(run("info").exit_code == 2);
  CHECK(run("synth --model phong --out x.csv").exit_code == 2);
  CHECK(run("synth --model lambert --alpha-x 0.2 --out x.csv").exit_code == 2);
  CHECK(run("convert " + kData + "tiny.csv").exit_code == 2);
  const std::string bad = (dir / "bad.csv").string();
  brdfmap::write_file_bytes(bad, "theta_i,phi_i,theta_o,phi_o,r,g,b\n0,0,100,0,1,1,1\n");
  const Run rejected = run("info " + bad);
  CHECK(rejected.exit_code == 3);
  CHECK_THAT(rejected.output, Catch::Contains("line 2") && Catch::Contains("theta_o"));
  CHECK(run("synth --alpha-x -1 --out " + (dir / "x.csv").string()).exit_code == 3);
  CHECK(run("info " + (dir / "absent.csv").string()).exit_code == 4);
  for (const char* command : {"info", "convert", "synth"}) {
    const Run help = run(std::string(command) + " --help");
    CHECK(help.exit_code == 0);
    CHECK_THAT(help.output, Catch::StartsWith("usage: brdfmap"));
  }
}

TEST_CASE("brdfmap convert round-trips CSV -> JSON -> CSV and refuses a non-UTIA grid for .bin") {
  const Scratch dir("convert");
  const std::string csv = (dir / "a.csv").string(), json = (dir / "a.json").string(),
                    back = (dir / "b.csv").string();
  REQUIRE(run("synth --model ward --grid 15,60,30 --dropout 0.2 --negatives 0.01 --out " + csv)
              .exit_code == 0);
  REQUIRE(run("convert " + csv + " " + json).exit_code == 0);
  REQUIRE(run("convert " + json + " " + back).exit_code == 0);
  const std::string a = brdfmap::read_file_bytes(csv), b = brdfmap::read_file_bytes(back);
  // The metadata block differs (source file/format lines); the rows must be identical.
  CHECK(a.substr(a.find("theta_i,")) == b.substr(b.find("theta_i,")));
  const Run refused = run("convert " + csv + " " + (dir / "a.bin").string());
  CHECK(refused.exit_code == 3);
  CHECK_THAT(refused.output, Catch::Contains("5x12x5x12"));
  CHECK(run("convert " + csv + " " + (dir / "noext").string() + " --to astm").exit_code == 0);
}

TEST_CASE("info convert fit and render work on the Mini-Diff V2 layout file") {
  const Scratch dir("instrument");
  const std::string file = kData + "minidiff_red.astm";
  const Run info = run("info " + file);
  INFO(info.output);
  REQUIRE(info.exit_code == 0);
  CHECK_THAT(info.output, Catch::Contains("format: astm\n"));
  CHECK_THAT(info.output, Catch::Contains("isotropic: yes (one phi_i)\n"));
  CHECK_THAT(info.output, Catch::Contains("layout: grid 4 x 1 x 7 x 12"));
  CHECK_THAT(info.output, Catch::Contains("columns inferred: VARS names no phi_s"));
  CHECK_THAT(info.output, Catch::Contains("channel mapping: spectral: 465nm,525nm,630nm"));
  CHECK_THAT(info.output, Catch::Contains("metadata astm.SYSTEM_NAME: Mini-Diff V2\n"));
  const Run as_is = run("info " + file + " --channels as-is");
  CHECK(as_is.exit_code == 0);
  CHECK_THAT(as_is.output, Catch::Contains("channel mapping: as-is"));

  const std::string csv = (dir / "red.csv").string();
  REQUIRE(run("convert " + file + " " + csv).exit_code == 0);
  const Run back = run("info " + csv);
  CHECK(back.exit_code == 0);
  CHECK_THAT(back.output, Catch::Contains("isotropic: yes (one phi_i)\n"));

  const Run fit = run("fit " + file + " --quality draft --quiet --out " + (dir / "fit").string());
  INFO(fit.output);
  CHECK(fit.exit_code == 0);
  // One phi_i: the fit decides isotropy from the outgoing azimuths (the paint is isotropic).
  CHECK_THAT(fit.output, Catch::Contains("isotropy    isotropic: the best ellipse"));
  CHECK_THAT(fit.output, Catch::Contains("(one phi_i: decided from the outgoing azimuths)"));
  // A Mini-Diff's rows: the lens's distortion is decided by them (this small scan's rows prefer
  // none to the instrument's calibration), and the draft fit then reproduces them within the
  // noise floor; the verdict names the checks it passed.
  CHECK_THAT(fit.output, Catch::Contains("kept: the lens's radial distortion kappa 0 "));
  CHECK_THAT(fit.output, Catch::Contains("verdict     passes: rho_d above a quarter of the measured floor, F <= 1, log "
                                         "ratio on the fit's rows within the noise floor"));
  const Run declared = run("fit " + file + " --isotropic --quality draft --quiet --out " +
                           (dir / "fit-declared").string());
  CHECK(declared.exit_code == 0);
  CHECK_THAT(declared.output, Catch::Contains("isotropy    isotropic: the table is declared isotropic"));
  CHECK(std::filesystem::exists(dir / "fit" / "fit.json"));

  // Lit pixels near the limb see the light beyond the measured theta_i = 60 deg: clamp them.
  const Run render = run("render " + file + " --light 10,0 --size 48 --clamp-theta "
                         "--measured-interp renormalize -o " + (dir / "r.png").string());
  INFO(render.output);
  CHECK(render.exit_code == 0);
  CHECK_THAT(render.output, Catch::Contains(" 0 hole pixels"));
}

TEST_CASE("the new table options reject bad values and non-data files") {
  const Scratch dir("instrument_bad");
  const Run channels = run("info " + kData + "minidiff_red.astm --channels rgb");
  CHECK(channels.exit_code == 3);
  CHECK_THAT(channels.output, Catch::Contains("auto, spectral, as-is"));
  const Run spectral_csv = run("info " + kData + "tiny.csv --channels spectral");
  CHECK(spectral_csv.exit_code == 3);
  CHECK_THAT(spectral_csv.output, Catch::Contains("spectral applies to ASTM"));
  const Run rgb_spectral = run("info " + kData + "tiny.astm --channels spectral");
  CHECK(rgb_spectral.exit_code == 3);
  CHECK_THAT(rgb_spectral.output, Catch::Contains("line 6") && Catch::Contains("'R'"));
  const Run interp = run("render " + kData + "minidiff_red.astm --measured-interp cubic -o " +
                         (dir / "x.png").string());
  CHECK(interp.exit_code == 3);
  CHECK_THAT(interp.output, Catch::Contains("strict, renormalize, nearest"));
  const Run declared = run("info " + kData + "tiny.csv --isotropic");
  CHECK(declared.exit_code == 0);
  CHECK_THAT(declared.output, Catch::Contains("isotropic: yes (declared with --isotropic)\n"));
  CHECK_THAT(run("info " + kData + "tiny.csv").output, Catch::Contains("isotropic: no\n"));

  const std::string pointer = (dir / "gold-metallic-paint.binary").string();
  brdfmap::write_file_bytes(pointer,
                            "version https://git-lfs.github.com/spec/v1\n"
                            "oid sha256:0f6c0e3b5a4d8f1e2b7c9a3d5e6f708192a3b4c5d6e7f8091a2b3c4d5e6f7081\n"
                            "size 34992012\n");
  for (const char* format : {"", " --format merl", " --format utia"}) {
    const Run lfs = run("info " + pointer + format);
    INFO(format);
    CHECK(lfs.exit_code == 3);
    CHECK_THAT(lfs.output, Catch::Contains("Git LFS pointer") && Catch::Contains("34992012"));
  }
}

TEST_CASE("info names the wavelength-column artifact the fit will leave out, and only where there is one") {
  // A glossy scan on the Mini-Diff layout; at theta_i = 60 deg in the plane of incidence channel 0
  // stays at 60 % of its peak from theta_o = 66 deg on (the instrument's artifact).
  brdfmap::GgxParameters truth;
  truth.alpha_x = truth.alpha_y = 0.05;
  truth.rho_d = {0.1, 0.1, 0.1};
  brdfmap::BrdfTable table = brdfmap::sample_table(brdfmap::AnisotropicGgx(truth),
                                                   brdfmap::SynthGrid::instrument({0, 20, 40, 60}, {180}, 1, 10, 75));
  Scratch scratch("artifact");
  const std::string clean = (scratch / "clean.csv").string(), bright = (scratch / "bright.csv").string();
  brdfmap::write_file_bytes(clean, brdfmap::write_csv_table(table));
  double peak = 0.0;
  for (const auto& s : table.samples) {
    if (std::abs(s.theta_i - brdfmap::degrees_to_radians(60.0)) < 1e-9) peak = std::max(peak, s.value[0]);
  }
  for (auto& s : table.samples) {
    if (std::abs(s.theta_i - brdfmap::degrees_to_radians(60.0)) < 1e-9 && std::abs(s.phi_o) < 1e-9 &&
        s.theta_o >= brdfmap::degrees_to_radians(66.0) - 1e-9)
      s.value[0] = 0.6 * peak;
  }
  brdfmap::write_file_bytes(bright, brdfmap::write_csv_table(table));
  // What the fit's check finds in the table as written (the run's start lies where the other
  // channels have fallen far enough: 68 deg here).
  const brdfmap::ChannelArtifact expected = brdfmap::detect_channel_artifact(table);
  REQUIRE(expected.samples.size() >= 5);
  const Run flagged = run("info " + bright);
  REQUIRE(flagged.exit_code == 0);
  CHECK_THAT(flagged.output,
             Catch::Contains("instrument artifact: " + std::to_string(expected.samples.size()) + " samples in 1 scan(s)") &&
                 Catch::Contains("e.g. " + brdfmap::describe_longest_run(expected)) &&
                 Catch::Contains("theta_i 60, phi_o 0 deg, theta_o ") && Catch::Contains("-75 deg: r at"));
  const Run plain = run("info " + clean);
  REQUIRE(plain.exit_code == 0);
  CHECK_THAT(plain.output, !Catch::Contains("instrument artifact"));
}

TEST_CASE("info convert fit and export rgl work on an RGL .bsdf file") {
  const Scratch dir("rgl");
  // A glossy GGX written as an RGL file.
  const std::string file = (dir / "ggx.bsdf").string();
  brdfmap::write_file_bytes(file, brdfmap::test::small_ggx_bsdf());
  const Run info = run("info " + file);
  INFO(info.output);
  REQUIRE(info.exit_code == 0);
  CHECK_THAT(info.output, Catch::Contains("format: rgl\n"));
  CHECK_THAT(info.output, Catch::Contains("metadata description: a test GGX\n"));
  CHECK_THAT(info.output, Catch::Contains("metadata rgl_grid: 1 phi_i x 8 theta_i x 24 x 24\n"));
  const std::string csv = (dir / "ggx.csv").string();
  REQUIRE(run("convert " + file + " " + csv).exit_code == 0);
  CHECK_THAT(run("info " + csv).output, Catch::Contains("format: csv\n"));

  const Run fit = run("fit " + file + " --quality draft --quiet --out " + (dir / "fit").string());
  INFO(fit.output);
  REQUIRE(fit.exit_code == 0);
  const std::string fit_json = (dir / "fit" / "fit.json").string();
  const std::string exported = (dir / "fit.bsdf").string();
  const Run out = run("export " + fit_json + " --to rgl -o " + exported);
  INFO(out.output);
  REQUIRE(out.exit_code == 0);
  CHECK_THAT(out.output, Catch::Contains("RGL tensor file of the fitted model itself"));
  // The exported file is an RGL file the reader takes, named after the fit.
  const brdfmap::RglMaterial material =
      brdfmap::parse_rgl_material(brdfmap::read_file_bytes(exported), exported);
  CHECK(material.description == "brdfmap fit of " + fit_json);
  CHECK(material.jacobian);
}

TEST_CASE("fit takes -o and --out FILE.json, refuses unknown names as usage errors, logs whole lines") {
  const Scratch dir("fit_out");
  const std::string table = (dir / "ggx.csv").string();
  REQUIRE(run("synth --model ggx --grid 15,75,30 --out " + table).exit_code == 0);
  // -o is --out, as for export.
  const Run short_out = run("fit " + table + " --quality draft -o " + (dir / "a").string());
  INFO(short_out.output);
  CHECK(short_out.exit_code == 0);
  CHECK(std::filesystem::is_regular_file(dir / "a" / "fit.json"));
  // A .json name is the file itself, not a folder.
  const Run file_out = run("fit " + table + " --quality draft --quiet --out " + (dir / "b" / "x.json").string());
  CHECK(file_out.exit_code == 0);
  CHECK(std::filesystem::is_regular_file(dir / "b" / "x.json"));
  // The progress into a pipe (this test reads it) is whole lines, no carriage returns.
  CHECK(short_out.output.find('\r') == std::string::npos);
  CHECK_THAT(short_out.output, Catch::Contains("fit: done"));
  // A fit of its own GGX truth passes every check, and the line gives the highlight's numbers:
  // within 0 % in brightness and colour.
  CHECK_THAT(short_out.output, Catch::Contains("verdict     passes: rho_d above a quarter of the measured floor"));
  CHECK_THAT(short_out.output, Catch::Contains("the highlight within 0 % and its channels within 0 % of each other"));
  // An unknown name is a usage error everywhere (2), a value out of range bad input (3).
  const Run ultra = run("fit " + table + " --quality ultra");
  CHECK(ultra.exit_code == 2);
  CHECK_THAT(ultra.output, Catch::Contains("--quality") && Catch::Contains("draft, standard, high"));
  CHECK(run("export " + (dir / "a" / "fit.json").string() + " --to blender").exit_code == 2);
  CHECK(run("synth --model phong --out " + (dir / "c.csv").string()).exit_code == 2);
  CHECK(run("fit " + table + " --prior-weight -1").exit_code == 3);
}
