// The reference of the web viewer's shader test (viewer_shader_test.js): the suite's four
// truths sampled as the suite samples them (UTIA grid, nothing above 75 deg, with and without
// its noise) and fitted with the default options, the satin also with the separable and slope
// forms and with a lobe per channel; for each fit the viewer model (json/viewer_model.h, what
// GET /v1/fits/{id}/model serves) with the C++ lobe factor K = p <h.n> / (4 g(k1) g(k2))
// (model/lobe.h) of each lobe at direction pairs: half of them near the mirror direction (the
// lobe's peak), half anywhere above the horizon.
//
// usage: viewer_reference OUT.json
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fit/fit_options.h"
#include "fit/fit_test_support.h"
#include "fit/fitter.h"
#include "json/viewer_model.h"
#include "model/fitted_brdf.h"

using namespace brdfmap;

namespace {

constexpr int kPairs = 300;

Vec3 random_above(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double z = uniform(rng) * 0.999 + 0.001;
  return direction_from_spherical(std::acos(z), kTwoPi * uniform(rng));
}

/// k2 near the mirror direction of k1 (within about `spread` radians).
Vec3 near_mirror(const Vec3& k1, double spread, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, spread);
  for (;;) {
    const Vec3 mirror(-k1.x, -k1.y, k1.z);
    const Vec3 k2 = Vec3(mirror.x + normal(rng), mirror.y + normal(rng), mirror.z + normal(rng)).normalized();
    if (k2.z > 0.001) return k2;
  }
}

nlohmann::json case_json(const std::string& name, const FittedBrdf& brdf, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  nlohmann::json pairs = nlohmann::json::array();
  for (int n = 0; n < kPairs; ++n) {
    const Vec3 k1 = random_above(rng);
    const Vec3 k2 = n % 2 == 0 ? near_mirror(k1, 0.15, rng) : random_above(rng);
    const Vec3 h = half_vector(k1, k2);
    nlohmann::json row = {k1.x, k1.y, k1.z, k2.x, k2.y, k2.z};
    for (int l = 0; l < brdf.lobe_count(); ++l) {
      const Lobe& lobe = brdf.lobe(l);
      const double k = lobe.has_mass() ? Lobe::factor(lobe.density().evaluate(h),
                                                      lobe.direction_factor(lobe.shadowing().g(k1)),
                                                      lobe.shadowing().g(k2))
                                       : 0.0;
      row.push_back(k);
    }
    pairs.push_back(row);
  }
  return {{"name", name}, {"model", viewer_model_json(brdf)}, {"pairs", pairs}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: viewer_reference OUT.json\n");
    return 2;
  }
  WardParameters fabric;
  fabric.alpha_x = 0.5;
  fabric.alpha_y = 0.35;
  fabric.rho_s = {0.06, 0.06, 0.06};
  fabric.rho_d = {0.55, 0.50, 0.40};
  fabric.variant = WardVariant::classic;
  const AnisotropicGgx plastic(test::plastic());
  const AnisotropicWard satin(test::satin());
  const AnisotropicGgx brushed(test::copper(0.35, 0.05, 0.0));
  const AnisotropicWard fabric_truth(fabric);
  struct Truth {
    const char* name;
    const BrdfFunction* function;
  };
  const std::vector<Truth> truths = {{"plastic", &plastic}, {"satin", &satin}, {"brushed", &brushed}, {"fabric", &fabric_truth}};
  nlohmann::json cases = nlohmann::json::array();
  std::uint64_t seed = 1001;
  for (const Truth& truth : truths) {
    for (bool noisy : {false, true}) {
      const BrdfTable table = noisy ? test::noisy_utia_without_grazing(*truth.function, seed)
                                    : test::utia_without_grazing(*truth.function);
      ++seed;
      const std::string name = std::string(truth.name) + (noisy ? "+noise" : "");
      const FitResult fit = fit_brdf(table, FitOptions{});
      if (fit.diagnostics.status == FitStatus::failed) {
        std::fprintf(stderr, "viewer_reference: the fit of %s failed: %s\n", name.c_str(), fit.diagnostics.reason.c_str());
        return 1;
      }
      cases.push_back(case_json(name, FittedBrdf(fit.parameters), seed));
    }
  }
  // The product forms of the viewer model on the satin.
  const BrdfTable satin_table = test::utia_without_grazing(satin);
  for (DensityForm form : {DensityForm::separable, DensityForm::slope_space}) {
    FitOptions options;
    options.density_form = form;
    const FitResult fit = fit_brdf(satin_table, options);
    if (fit.diagnostics.status == FitStatus::failed) {
      std::fprintf(stderr, "viewer_reference: the %s fit failed: %s\n", to_string(form), fit.diagnostics.reason.c_str());
      return 1;
    }
    cases.push_back(case_json(std::string("satin ") + to_string(form), FittedBrdf(fit.parameters), ++seed));
  }
  // A lobe per channel: three rows of each texture.
  FitOptions per_channel;
  per_channel.per_channel_lobe = true;
  const FitResult channels = fit_brdf(satin_table, per_channel);
  if (channels.diagnostics.status == FitStatus::failed) {
    std::fprintf(stderr, "viewer_reference: the per-channel fit failed: %s\n", channels.diagnostics.reason.c_str());
    return 1;
  }
  cases.push_back(case_json("satin per channel", FittedBrdf(channels.parameters), ++seed));
  std::ofstream out(argv[1]);
  out << cases.dump();
  if (!out) {
    std::fprintf(stderr, "viewer_reference: cannot write %s\n", argv[1]);
    return 4;
  }
  return 0;
}
