// bench_export: what taking a fit into a renderer costs and how close the stand-ins are.
//   * per suite material (clean, UTIA sampling, default fit): the GGX + Lambert stand-in's relRMS
//     against the reconstruction and its fitted roughnesses, and the time of its fit;
//   * importance sampling of the fitted lobe (core/sampling): the sampler's build time, ns per
//     sample() and per pdf() call, over a fixed stream of light directions and random numbers;
//   * the size in bytes and the time of every export kind (core/export export_fit);
//   * per suite material, the RGL export read back as Mitsuba 3's and pbrt-v4's loaders
//     interpolate it (core/export/rgl_round_trip.h): its log RMS against the fit (the fixed
//     seed, a second one, and over six seeds), its size and its write time.
// Usage: bench_export --fragments DIR [--plots DIR] [--quick]. Writes DIR/export.md.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "common/bench_cli.h"
#include "common/bench_support.h"
#include "export/fit_export.h"
#include "export/ggx_approximation.h"
#include "export/rgl_round_trip.h"
#include "fit/fitter.h"
#include "formats/rgl_format.h"
#include "model/fitted_brdf.h"
#include "sampling/specular_lobe_sampler.h"
#include "suite/material_suite.h"

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

/// The RGL round trip's seeds: 7 is the fixed one the tests use.
constexpr unsigned kSeeds[] = {7, 11, 13, 17, 19, 23};
constexpr int kSeedCount = 6;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// The round-trip test's narrowest anisotropic lobe (tests/export/test_rgl_round_trip.cpp):
/// elliptical, 0.3 x 0.02 (1.1 deg across), a bump-shaped profile, rho_d (0.3, 0.2, 0.1),
/// Schlick r0 0.04.
FitParameters narrow_test_lobe() {
  DensityParameters lobe;
  lobe.form = DensityForm::elliptical;
  lobe.rho_s = 1.0;
  lobe.alpha_x = 0.3;
  lobe.alpha_y = 0.02;
  lobe.phi0 = 0.0;
  lobe.u = {{0.2, 0.5, 0.9, 0.5, 0.2}, -0.5, 0.25, 0.0};
  lobe.v = {{1.0}, -0.5, 1.0, 1.0};
  FitParameters parameters;
  parameters.rho_d = {0.3, 0.2, 0.1};
  parameters.set_schlick({0.04, 0.04, 0.04});
  parameters.lobes = {lobe};
  return parameters;
}

/// issue 27's bounds for the RGL export: log RMS over the hemisphere on every seed, and the
/// file's size.
constexpr double kRglLogRmsBound = 0.02;
constexpr double kRglBytesBound = 100e6;

}  // namespace

int main(int argc, char** argv) {
  const BenchCli cli = parse_bench_cli(argc, argv);
  const std::vector<SuiteMaterial> materials = suite_materials();
  std::string out = "## Exports and importance sampling\n\n";
  out += "Each suite material, clean, at UTIA sampling with nothing above 75 deg, fitted with the "
         "default options; one thread. Stand-in: the anisotropic GGX + Lambert material the "
         "Mitsuba, pbrt and MaterialX exports write, fitted to the reconstruction over the whole "
         "hemisphere (core/export/ggx_approximation.h; relRMS of cos-weighted values). Sampling: "
         "SpecularLobeSampler (tabulated-CDF half vectors), 200,000 draws over random light "
         "directions; ns per call is wall time over the calls.\n\n";
  out += "| material | stand-in relRMS | alpha_x | alpha_y | stand-in fit s | sampler build ms | "
         "sample() ns | pdf() ns |\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
  const int draws = cli.quick ? 20000 : 200000;
  std::vector<std::pair<std::string, FitParameters>> fits;
  for (const SuiteMaterial& material : materials) {
    const BrdfTable table = sample_case(*material.truth, SynthGrid::utia(), false, 7);
    const FitResult result = fit_brdf(table, FitOptions{});
    if (result.diagnostics.status == FitStatus::failed) {
      out += format("| %s | fit failed: %s |  |  |  |  |  |  |\n", material.name.c_str(),
                    result.diagnostics.reason.c_str());
      continue;
    }
    const FittedBrdf brdf(result.parameters);
    auto t0 = std::chrono::steady_clock::now();
    const GgxApproximation stand_in = fit_ggx_approximation(brdf);
    const double stand_in_seconds = seconds_since(t0);

    t0 = std::chrono::steady_clock::now();
    const SpecularLobeSampler sampler(brdf);
    const double build_ms = 1e3 * seconds_since(t0);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    std::vector<Vec3> lights(draws);
    std::vector<std::array<double, 3>> numbers(draws);
    for (int i = 0; i < draws; ++i) {
      lights[i] = direction_from_spherical(1.4 * uniform(rng), 6.283185307179586 * uniform(rng));
      numbers[i] = {uniform(rng), uniform(rng), uniform(rng)};
    }
    std::vector<Vec3> drawn;
    drawn.reserve(draws);
    t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < draws; ++i) {
      const auto s = sampler.sample(lights[i], numbers[i][0], numbers[i][1], numbers[i][2]);
      if (s) drawn.push_back(s->k2);
    }
    const double sample_ns = 1e9 * seconds_since(t0) / draws;
    double checksum = 0.0;
    t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < drawn.size(); ++i) checksum += sampler.pdf(lights[i], drawn[i]);
    const double pdf_ns = drawn.empty() ? 0.0 : 1e9 * seconds_since(t0) / static_cast<double>(drawn.size());
    if (!(checksum >= 0.0)) std::fprintf(stderr, "non-finite pdf sum\n");
    out += format("| %s | %.4f | %.4f | %.4f | %.2f | %.1f | %.0f | %.0f |\n", material.name.c_str(),
                  stand_in.rel_rms_cos, stand_in.ggx.alpha_x, stand_in.ggx.alpha_y, stand_in_seconds,
                  build_ms, sample_ns, pdf_ns);
    std::fprintf(stderr, "%s: stand-in %.4f, sample %.0f ns\n", material.name.c_str(), stand_in.rel_rms_cos,
                 sample_ns);
    fits.emplace_back(material.name, result.parameters);
  }
  if (!fits.empty()) {
    out += "\nExport sizes and times, for the " + fits.front().first + " fit (" +
           std::string(export_target_names()) + "):\n\n| export | bytes | s |\n|---|---:|---:|\n";
    const FittedBrdf brdf(fits.front().second);
    for (const char* name : {"mitsuba", "pbrt", "materialx", "merl", "albedo", "brdf-explorer", "rgl",
                             "rgl-spectral"}) {
      const auto t0 = std::chrono::steady_clock::now();
      const ExportOutput e = export_fit(brdf, parse_export_target(name), "bench");
      out += format("| %s | %zu | %.3f |\n", name, e.bytes.size(), seconds_since(t0));
    }
    out += "\n(mitsuba, pbrt and materialx each fit the stand-in here; the service fits it once for "
           "all three and caches them.)\n\n";
  }
  if (!fits.empty()) {
    const int pairs = cli.quick ? 5000 : 20000;
    out += format(
        "RGL export (`--to rgl`) of each fit, and of the round-trip test's 0.3 x 0.02 lobe "
        "(1.1 deg across; tests/export/test_rgl_round_trip.cpp), read back as Mitsuba 3's and "
        "pbrt-v4's "
        "loaders interpolate it (core/formats/rgl_format.h): log RMS (offset 1e-3 per sr) "
        "against the fit over %d direction pairs uniform on the hemisphere above 1 deg "
        "elevation, and over those with both directions within 80 deg of the normal "
        "(core/export/rgl_round_trip.h; seed 7, the fixed one); issue 27 asks for <= 0.02 "
        "over the hemisphere. A few grazing pairs weigh heavily in one seed's figure, so "
        "the same is given for seed 11 and, over %d seeds (7, 11, 13, 17, 19, 23; %d "
        "pairs in all), the log RMS of all their pairs and the worst seed's. Write time "
        "with the writer's 2 threads: wall and CPU (the process's, both threads).\n\n",
        pairs, kSeedCount, kSeedCount * pairs);
    out +=
        "| material | kind | bytes | write s | write CPU s | log RMS hemisphere | within 80 deg | "
        "seed 11 | all seeds | worst seed |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    std::vector<std::pair<std::string, FitParameters>> rgl_cases = fits;
    rgl_cases.emplace_back("test lobe 0.3 x 0.02", narrow_test_lobe());
    double worst_all = 0.0, largest = 0.0;
    std::string worst_list;
    for (const auto& [name, parameters] : rgl_cases) {
      const FittedBrdf brdf(parameters);
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      const ExportOutput e = export_fit(brdf, ExportTarget::rgl, "bench");
      const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      const double seconds = seconds_since(t0);
      const RglMaterial file = parse_rgl_material(e.bytes, name);
      const RglRoundTrip error = rgl_round_trip(file, brdf, pairs);
      // Equal pair counts per seed: the log RMS of all pairs is the RMS of the seeds' figures.
      double squares = 0.0, worst = 0.0, second = 0.0;
      for (const unsigned seed : kSeeds) {
        const double e_seed =
            seed == 7 ? error.hemisphere : rgl_round_trip(file, brdf, pairs, 80.0, seed).hemisphere;
        if (seed == 11) second = e_seed;
        squares += e_seed * e_seed;
        worst = std::max(worst, e_seed);
      }
      out += format("| %s | %s | %zu | %.3f | %.2f | %.4f | %.4f | %.4f | %.4f | %.4f |\n",
                    name.c_str(), file.isotropic ? "isotropic" : "anisotropic", e.bytes.size(),
                    seconds, cpu, error.hemisphere, error.within, second,
                    std::sqrt(squares / kSeedCount), worst);
      worst_all = std::max(worst_all, worst);
      largest = std::max(largest, static_cast<double>(e.bytes.size()));
      worst_list += format("%s%s %.4f", worst_list.empty() ? "" : ", ", name.c_str(), worst);
    }
    out += "\n";
    out += format(
        "- Goal (issue 27): RGL export log RMS over the hemisphere <= %.2f on each of the %d "
        "seeds, for every fit and the 0.3 x 0.02 test lobe (worst seed: %s): **%s**.\n",
        kRglLogRmsBound, kSeedCount, worst_list.c_str(),
        worst_all <= kRglLogRmsBound ? "met" : "MISSED");
    out += format(
        "- Goal (issue 27): RGL export files not above %.0f MB: largest %.1f MB: **%s**.\n\n",
        kRglBytesBound / 1e6, largest / 1e6, largest <= kRglBytesBound ? "met" : "MISSED");
  }
  write_text_file(cli.fragments + "/export.md", out);
  std::printf("%s", out.c_str());
  return 0;
}
