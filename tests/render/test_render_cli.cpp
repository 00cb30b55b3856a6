// brdfmap render and brdfmap plot run as real processes: outputs, defaults and exit codes.
#include <OpenImageIO/imageio.h>
#include <sys/wait.h>

#include <array>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "json/fit_json.h"

namespace {

const std::string kBinary = BRDFMAP_BINARY_DIR "/server/cli/brdfmap";

struct Run {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr
};

/// Runs brdfmap with `arguments`; `environment` ("NAME=value ...") is set for it alone.
Run run(const std::string& arguments, const std::string& working_directory = "",
        const std::string& environment = "") {
  Run result;
  const std::string command =
      (working_directory.empty() ? "" : "cd " + working_directory + " && ") +
      (environment.empty() ? "" : "env " + environment + " ") + kBinary + " " + arguments +
      " 2>&1";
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

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("brdfmap_test_render_cli_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// A fit.json with known parameters (a glossy anisotropic lobe), written by the JSON layer.
std::string write_fit(const std::filesystem::path& dir) {
  brdfmap::FitResult fit;
  fit.parameters.rho_d = {0.05, 0.08, 0.1};
  fit.parameters.set_schlick({0.8, 0.6, 0.4});
  brdfmap::DensityParameters lobe;
  lobe.u = {{0.5, 0.3, 0.2}, -0.08, 0.08, 0.0};
  lobe.v = {{0.35, 0.15, 0.35, 0.15}, -brdfmap::kHalfPi, brdfmap::kHalfPi, brdfmap::kTwoPi};
  fit.parameters.lobes = {lobe};
  fit.diagnostics.status = brdfmap::FitStatus::converged;
  const std::string path = (dir / "fit.json").string();
  std::ofstream(path) << brdfmap::fit_result_to_json(fit).dump(2);
  return path;
}

struct Image {
  int width = 0, height = 0, channels = 0;
  std::string format;
  std::vector<float> pixels;
  std::size_t count_magenta() const {
    std::size_t n = 0;
    for (std::size_t i = 0; i + 2 < pixels.size(); i += channels) {
      n += pixels[i] == 1.0f && pixels[i + 1] == 0.0f && pixels[i + 2] == 1.0f;
    }
    return n;
  }
};

Image read_image(const std::string& path) {
  auto input = OIIO::ImageInput::open(path);
  REQUIRE(input);
  Image image;
  image.width = input->spec().width;
  image.height = input->spec().height;
  image.channels = input->spec().nchannels;
  image.format = input->format_name();
  image.pixels.resize(static_cast<std::size_t>(image.width) * image.height * image.channels);
  REQUIRE(input->read_image(0, 0, 0, image.channels, OIIO::TypeDesc::FLOAT, image.pixels.data()));
  return image;
}

}  // namespace

TEST_CASE("brdfmap render: table with holes, fit without, PNG and EXR, defaults") {
  const auto dir = scratch("render");
  const std::string table = (dir / "ward.bin").string();
  REQUIRE(run("synth --model ward --alpha-x 0.3 --alpha-y 0.1 --out " + table).exit_code == 0);
  const std::string fit = write_fit(dir);

  // Bare invocation: render.png in the working directory, 256 x 256, one headlight.
  const Run bare = run("render " + fit, dir.string());
  INFO(bare.output);
  REQUIRE(bare.exit_code == 0);
  const Image fitted = read_image((dir / "render.png").string());
  REQUIRE(fitted.format == "png");
  REQUIRE((fitted.width == 256 && fitted.height == 256 && fitted.channels == 3));
  REQUIRE(fitted.count_magenta() == 0);

  const Run measured =
      run("render " + table + " --light 60,0 --size 96 -o " + (dir / "m.png").string());
  INFO(measured.output);
  REQUIRE(measured.exit_code == 0);
  REQUIRE_THAT(measured.output, Catch::Contains("1 lights"));
  const Image holes = read_image((dir / "m.png").string());
  REQUIRE(holes.width == 96);
  REQUIRE(holes.count_magenta() > 0);

  const Run exr = run("render " + table +
                      " --light 60,0 --light 10,90,1,0.5,0.25 --threads 2 "
                      "--size 64 --tangent-angle 30 --out " +
                      (dir / "m.exr").string());
  INFO(exr.output);
  REQUIRE(exr.exit_code == 0);
  const Image linear = read_image((dir / "m.exr").string());
  REQUIRE(linear.format == "openexr");
  REQUIRE(linear.channels == 5);
  float hole_sum = 0.0f;
  for (std::size_t i = 4; i < linear.pixels.size(); i += 5) hole_sum += linear.pixels[i];
  REQUIRE(hole_sum > 0.0f);

  // Filling the holes from the edge (the baseline) leaves none.
  REQUIRE(run("render " + table + " --light 60,0 --size 64 --clamp-theta -o " +
              (dir / "c.png").string())
              .exit_code == 0);
  REQUIRE(read_image((dir / "c.png").string()).count_magenta() == 0);
}

TEST_CASE("brdfmap render: environment map lighting") {
  const auto dir = scratch("env");
  const std::string fit = write_fit(dir);
  const std::string env = (dir / "sky.exr").string();
  {
    std::vector<float> pixels(32 * 16 * 3, 0.2f);
    for (int c = 0; c < 3; ++c) pixels[3 * (4 * 32 + 30) + c] = 50.0f;  // a sun
    auto output = OIIO::ImageOutput::create(env);
    REQUIRE(output);
    REQUIRE(output->open(env, OIIO::ImageSpec(32, 16, 3, OIIO::TypeDesc::FLOAT)));
    REQUIRE(output->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
    REQUIRE(output->close());
  }
  const Run lit = run("render " + fit + " --env " + env + " --env-lights 16 --size 48 -o " +
                      (dir / "e.png").string());
  INFO(lit.output);
  REQUIRE(lit.exit_code == 0);
  REQUIRE_THAT(lit.output, Catch::Contains("16 lights"));
  REQUIRE(run("render " + fit + " --env-lights 16").exit_code == 2);
  REQUIRE(run("render " + fit + " --env " + (dir / "none.exr").string()).exit_code == 4);
}

TEST_CASE("brdfmap plot: distribution, slices and the comparison sheet") {
  const auto dir = scratch("plot");
  const std::string table = (dir / "ward.bin").string();
  REQUIRE(run("synth --model ward --alpha-x 0.3 --alpha-y 0.1 --out " + table).exit_code == 0);
  const std::string fit = write_fit(dir);
  const Run full = run("plot " + fit + " " + table + " --size 64 -o " + (dir / "out").string());
  INFO(full.output);
  REQUIRE(full.exit_code == 0);
  for (const char* name : {"distribution.png", "slices.png", "compare.png"}) {
    const Image image = read_image((dir / "out" / name).string());
    REQUIRE(image.format == "png");
    REQUIRE(image.width > 300);
  }
  // The measured column of the sheet shows holes.
  REQUIRE(read_image((dir / "out" / "compare.png").string()).count_magenta() > 0);

  const Run only_fit =
      run("plot " + fit + " --scale linear --slice-phi 45 -o " + (dir / "f").string());
  INFO(only_fit.output);
  REQUIRE(only_fit.exit_code == 0);
  REQUIRE(std::filesystem::exists(dir / "f" / "distribution.png"));
  REQUIRE(!std::filesystem::exists(dir / "f" / "compare.png"));
}

TEST_CASE("brdfmap render and plot: exit codes") {
  const auto dir = scratch("errors");
  const std::string table = (dir / "ward.bin").string();
  REQUIRE(run("synth --model ward --out " + table).exit_code == 0);
  const std::string fit = write_fit(dir);
  CHECK(run("render " + table + " -o " + (dir / "x.tif").string()).exit_code == 2);
  CHECK(run("render " + table + " --size 0").exit_code == 3);
  CHECK(run("render " + (dir / "missing.bin").string()).exit_code == 4);
  CHECK(run("plot " + table).exit_code == 2);  // the first argument must be a fit
  std::ofstream(dir / "broken.json") << "{\"schema\": \"brdfmap.fit/1\", \"parameters\": 3}";
  CHECK(run("render " + (dir / "broken.json").string()).exit_code == 3);
  // The incidence rule: a TABLE option, one of two names.
  CHECK(run("render " + table + " --incidence-interp mirror --size 16 -o " + (dir / "m.png").string()).exit_code == 0);
  CHECK(run("render " + table + " --incidence-interp cubic").exit_code == 3);
  CHECK(run("render " + fit + " --incidence-interp mirror").exit_code == 2);
  // A scattered table (a goniometer's ASTM samples) cannot be interpolated: bad input, and the
  // message says what to do instead.
  std::ofstream(dir / "scattered.astm") << "SYSTEM_NAME gonio\nNUM_POINTS 3\nVARS theta_i,phi_i,theta_s,phi_s,r,g,b\n"
                                           "0.2,0,0.3,3.1,0.1,0.1,0.1\n0.5,0,0.4,3.0,0.2,0.2,0.2\n"
                                           "0.7,0,0.9,1.0,0.05,0.05,0.05\n";
  const Run scattered = run("render " + (dir / "scattered.astm").string() + " -o " + (dir / "s.png").string());
  INFO(scattered.output);
  CHECK(scattered.exit_code == 3);
  CHECK(scattered.output.find("scattered (3 samples") != std::string::npos);
  CHECK(scattered.output.find("brdfmap fit") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "s.png"));
}

TEST_CASE("brdfmap render: PNG without the image plug-in, a clear error for EXR and plots") {
  const auto dir = scratch("no_plugin");
  const std::string table = (dir / "ward.bin").string();
  REQUIRE(run("synth --model ward --out " + table).exit_code == 0);
  const std::string missing = (dir / "no_such_plugin.so").string();
  const std::string environment = "BRDFMAP_IMAGE_PLUGIN=" + missing;
  // A PNG preview never needs the plug-in.
  const Run png = run("render " + table + " --size 32 -o " + (dir / "p.png").string(), "",
                      environment);
  INFO(png.output);
  REQUIRE(png.exit_code == 0);
  REQUIRE(read_image((dir / "p.png").string()).width == 32);
  // An EXR does: the error names the file tried and the variable, and nothing is written.
  const Run exr = run("render " + table + " --size 32 -o " + (dir / "p.exr").string(), "",
                      environment);
  INFO(exr.output);
  REQUIRE(exr.exit_code == 4);
  REQUIRE_THAT(exr.output, Catch::Contains("image plug-in") && Catch::Contains(missing) &&
                               Catch::Contains("BRDFMAP_IMAGE_PLUGIN"));
  REQUIRE_FALSE(std::filesystem::exists(dir / "p.exr"));
  // With the variable naming the real plug-in the same command works.
  const Run named = run("render " + table + " --size 32 -o " + (dir / "p.exr").string(), "",
                        "BRDFMAP_IMAGE_PLUGIN=" BRDFMAP_BINARY_DIR
                        "/core/image/libbrdfmap_image_oiio.so");
  INFO(named.output);
  REQUIRE(named.exit_code == 0);
  REQUIRE(read_image((dir / "p.exr").string()).channels == 5);
}

TEST_CASE("brdfmap render: the Mini-Diff V2 red paint renders red, with its highlight") {
  const auto dir = scratch("instrument");
  const std::string file = BRDFMAP_TEST_DATA_DIR "/table/minidiff_red.astm";
  const std::string spectral = (dir / "spectral.exr").string();
  const std::string as_is = (dir / "as_is.exr").string();
  // The light near the view axis: every lit pixel's incidence is within the measured 0-60 deg.
  REQUIRE(run("render " + file + " --light 10,0 --size 64 -o " + spectral).exit_code == 0);
  REQUIRE(run("render " + file + " --light 10,0 --size 64 --channels as-is -o " + as_is)
              .exit_code == 0);
  const Image red = read_image(spectral);
  const Image blue = read_image(as_is);
  REQUIRE(red.channels == 5);
  double sum[2][3] = {{0, 0, 0}, {0, 0, 0}};
  float peak = 0.0f;
  std::size_t lit = 0;
  for (std::size_t i = 0; i + 4 < red.pixels.size(); i += 5) {
    if (red.pixels[i + 4] != 0.0f || red.pixels[i + 3] == 0.0f) continue;  // hole / off-sphere
    for (int c = 0; c < 3; ++c) {
      sum[0][c] += red.pixels[i + static_cast<std::size_t>(c)];
      sum[1][c] += blue.pixels[i + static_cast<std::size_t>(c)];
    }
    peak = std::max(peak, red.pixels[i + 1]);
    ++lit;
  }
  REQUIRE(lit > 1000);
  INFO("spectral R " << sum[0][0] << " B " << sum[0][2] << "; as-is R " << sum[1][0] << " B "
                     << sum[1][2]);
  CHECK(sum[0][0] > 1.5 * sum[0][2]);  // 630 nm -> R: the paint is red
  CHECK(sum[1][2] > 1.5 * sum[1][0]);  // the columns taken in file order make it blue
  // The gloss lobe shows (one phi_i rotated onto every pixel's plane of incidence).
  CHECK(peak > 3.0 * sum[0][1] / static_cast<double>(lit));
}
