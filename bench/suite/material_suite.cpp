#include "suite/material_suite.h"

#include "synth/analytic_brdfs.h"
#include "synth/coated_paint.h"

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

std::vector<SuiteMaterial> outside_family_materials() {
  CoatedPaintParameters coat;
  coat.eta = 1.5;
  coat.alpha = 0.08;
  coat.rho_d = {0.30, 0.15, 0.05};
  CoatedPaintParameters two_scale = coat;
  two_scale.second_weight = 0.3;
  two_scale.alpha_2 = 0.3;
  CoatedPaintParameters aperture = coat;
  aperture.alpha = 0.04;
  aperture.aperture = degrees_to_radians(2.0);
  return {
      {"coat", "clear coat (eta 1.5, GGX 0.08) over a Lambertian base", std::make_shared<CoatedPaint>(coat)},
      {"two-scale", "the coat with 30 % of its lobe at alpha 0.3", std::make_shared<CoatedPaint>(two_scale)},
      {"aperture", "a sharp coat (alpha 0.04) through a 2 deg detector aperture",
       std::make_shared<CoatedPaint>(aperture)},
      {"coat+artifact", "the coat; one column at 8 1/sr at theta_i 60, theta_o 65-75 in its training values",
       std::make_shared<CoatedPaint>(coat)},
  };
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
