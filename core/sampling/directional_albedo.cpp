#include "sampling/directional_albedo.h"

#include <algorithm>

#include "math/errors.h"
#include "math/quadrature.h"

namespace brdfmap {
namespace {

Rgb specular_albedo_with(const FittedBrdf& brdf, const Vec3& k1,
                         const std::vector<QuadratureNode>& nodes) {
  Rgb sum{0.0, 0.0, 0.0};
  for (const QuadratureNode& node : nodes) {
    const Vec3& h = node.direction;
    const double cos_d = k1.dot(h);
    if (cos_d <= 0.0) continue;
    const Vec3 k2 = h * (2.0 * cos_d) - k1;
    if (k2.z <= 0.0) continue;
    const Rgb value = brdf.specular(k1, k2);
    const double weight = k2.z * 4.0 * cos_d * node.weight;
    for (int c = 0; c < 3; ++c) sum[c] += value[c] * weight;
  }
  return sum;
}

}  // namespace

Rgb specular_albedo(const FittedBrdf& brdf, const Vec3& k1, int quadrature_theta, int quadrature_phi) {
  if (k1.z <= 0.0) throw InvalidArgument("specular_albedo: k1 must lie above the horizon");
  return specular_albedo_with(brdf, k1, hemisphere_quadrature(quadrature_theta, quadrature_phi));
}

std::vector<AlbedoRow> directional_albedo(const FittedBrdf& brdf, const AlbedoOptions& options) {
  if (options.theta_count < 2 || options.azimuths < 1) {
    throw InvalidArgument("albedo table: theta_count >= 2 and azimuths >= 1");
  }
  const auto nodes = hemisphere_quadrature(options.quadrature_theta, options.quadrature_phi);
  bool isotropic = true;
  for (int lobe = 0; lobe < brdf.lobe_count(); ++lobe) isotropic = isotropic && brdf.density(lobe).isotropic();
  const int azimuths = isotropic ? 1 : options.azimuths;
  std::vector<AlbedoRow> rows;
  for (int i = 0; i < options.theta_count; ++i) {
    AlbedoRow row;
    // Why not exactly pi/2: at the horizon k1 is not a reflection direction.
    row.theta_i = std::min(kHalfPi * i / (options.theta_count - 1), kHalfPi - 1e-3);
    for (int a = 0; a < azimuths; ++a) {
      const Vec3 k1 = direction_from_spherical(row.theta_i, kTwoPi * a / azimuths);
      const Rgb value = specular_albedo_with(brdf, k1, nodes);
      for (int c = 0; c < 3; ++c) row.specular[c] += value[c] / azimuths;
    }
    for (int c = 0; c < 3; ++c) row.total[c] = brdf.parameters().rho_d[c] + row.specular[c];
    rows.push_back(row);
  }
  return rows;
}

double largest_specular_albedo(const std::vector<AlbedoRow>& rows) {
  double largest = 0.0;
  for (const AlbedoRow& row : rows) {
    largest = std::max({largest, row.specular[0], row.specular[1], row.specular[2]});
  }
  return largest;
}

}  // namespace brdfmap
