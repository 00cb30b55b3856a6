#include "suite/material_suite.h"

#include "synth/analytic_brdfs.h"

namespace brdfmap::bench {

std::vector<SuiteMaterial> suite_materials() {
  std::vector<SuiteMaterial> out;
  {
    GgxParameters p;
    p.alpha_x = 0.12;
    p.alpha_y = 0.12;
    p.r0 = {0.04, 0.04, 0.04};
    p.rho_d = {0.45, 0.12, 0.08};
    out.push_back({"plastic", "isotropic GGX, alpha 0.12, r0 0.04, red diffuse",
                   std::make_shared<AnisotropicGgx>(p)});
  }
  {
    WardParameters p;
    p.alpha_x = 0.30;
    p.alpha_y = 0.12;
    p.rho_s = {0.10, 0.10, 0.12};
    p.rho_d = {0.25, 0.22, 0.35};
    p.tangent_angle = degrees_to_radians(30.0);
    out.push_back({"satin", "anisotropic Ward, alpha (0.30, 0.12), tangent 30 deg",
                   std::make_shared<AnisotropicWard>(p)});
  }
  {
    GgxParameters p;
    p.alpha_x = 0.35;
    p.alpha_y = 0.05;
    p.r0 = {0.95, 0.64, 0.54};
    p.rho_d = {0.02, 0.02, 0.02};
    out.push_back({"brushed", "anisotropic GGX metal, alpha (0.35, 0.05), copper r0",
                   std::make_shared<AnisotropicGgx>(p)});
  }
  {
    WardParameters p;
    p.alpha_x = 0.5;
    p.alpha_y = 0.35;
    p.rho_s = {0.06, 0.06, 0.06};
    p.rho_d = {0.55, 0.50, 0.40};
    p.variant = WardVariant::classic;
    out.push_back({"fabric", "broad classic Ward, alpha (0.5, 0.35), grazing sheen, high diffuse",
                   std::make_shared<AnisotropicWard>(p)});
  }
  return out;
}

BrdfTable sample_case(const BrdfFunction& truth, const SynthGrid& grid, bool noisy,
                      std::uint64_t seed) {
  MissingMask mask;
  mask.theta_cutoff_deg = kMissingThetaDeg;
  NoiseOptions noise;
  if (noisy) {
    noise.relative_sigma = kNoiseRelativeSigma;
    noise.additive_sigma = kNoiseAdditiveSigma;
  }
  return sample_table(truth, grid, mask, noise, seed);
}

std::vector<SuiteCase> suite_cases(const std::vector<SuiteMaterial>& materials) {
  std::vector<SuiteCase> out;
  std::uint64_t seed = 1001;
  for (const SuiteMaterial& material : materials) {
    for (bool noisy : {false, true}) {
      SuiteCase c;
      c.name = noisy ? material.name + "+noise" : material.name;
      c.material = &material;
      c.noisy = noisy;
      c.table = sample_case(*material.truth, SynthGrid::utia(), noisy, seed++);
      out.push_back(std::move(c));
    }
  }
  return out;
}

}  // namespace brdfmap::bench
