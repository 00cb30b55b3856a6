#include "sampling/specular_lobe_sampler.h"

#include <algorithm>
#include <cmath>

#include "math/errors.h"

namespace brdfmap {
namespace {

/// Index i with cdf[i] <= u < cdf[i + 1] among cells of positive mass.
std::size_t find_interval(const double* cdf, std::size_t count, double u) {
  // upper_bound skips cells of zero mass: their two edges are equal, u cannot fall between.
  const double* it = std::upper_bound(cdf, cdf + count + 1, u);
  std::size_t index = static_cast<std::size_t>(it - cdf);
  index = index == 0 ? 0 : index - 1;
  if (index >= count) index = count - 1;
  // u rounding to the last edge could land on a zero-mass tail cell: step back to a real one.
  while (index > 0 && !(cdf[index + 1] > cdf[index])) --index;
  return index;
}

}  // namespace

SpecularLobeSampler::SpecularLobeSampler(const FittedBrdf& brdf, const SamplerResolution& resolution)
    : theta_count_(resolution.theta) {
  if (resolution.theta < 2 || resolution.phi < 1) {
    throw InvalidArgument("sampler resolution: theta >= 2 and phi >= 1 cells");
  }
  theta_edges_.resize(theta_count_ + 1);
  for (int i = 0; i <= theta_count_; ++i) {
    const double t = static_cast<double>(i) / theta_count_;
    theta_edges_[i] = kHalfPi * t * t;
  }
  for (int lobe = 0; lobe < brdf.lobe_count(); ++lobe) {
    const MicrofacetDensity& density = brdf.density(lobe);
    lobes_.push_back(build(density, density.isotropic() ? 1 : resolution.phi));
  }
}

SpecularLobeSampler::LobeTable SpecularLobeSampler::build(const MicrofacetDensity& density,
                                                          int phi_count) const {
  LobeTable table;
  table.phi_count = phi_count;
  const int n_phi = table.phi_count;
  const double d_phi = kTwoPi / n_phi;
  // Each cell's mass by a 4 x 4 midpoint rule in (cos theta, phi): uniform in solid angle,
  // the measure h is drawn with inside a cell.
  constexpr int kSub = 4;
  std::vector<double> mass(static_cast<std::size_t>(theta_count_) * n_phi, 0.0);
  std::vector<double> area(theta_count_, 0.0);
  for (int i = 0; i < theta_count_; ++i) {
    const double z_top = std::cos(theta_edges_[i]);
    const double z_bottom = std::cos(theta_edges_[i + 1]);
    area[i] = (z_top - z_bottom) * d_phi;
    for (int j = 0; j < n_phi; ++j) {
      double sum = 0.0;
      for (int a = 0; a < kSub; ++a) {
        const double z = z_top + (z_bottom - z_top) * (a + 0.5) / kSub;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        for (int b = 0; b < kSub; ++b) {
          const double phi = (j + (b + 0.5) / kSub) * d_phi;
          const Vec3 h{r * std::cos(phi), r * std::sin(phi), z};
          sum += density.evaluate(h) * z;
        }
      }
      mass[static_cast<std::size_t>(i) * n_phi + j] = sum / (kSub * kSub) * area[i];
    }
  }
  double total = 0.0;
  for (double m : mass) total += m;
  if (!(total > 0.0) || !std::isfinite(total)) {
    throw InvalidArgument("the specular lobe has no mass to sample (p(h) vanishes everywhere)");
  }
  table.row_cdf.assign(theta_count_ + 1, 0.0);
  table.cell_cdf.assign(static_cast<std::size_t>(theta_count_) * (n_phi + 1), 0.0);
  table.density.assign(mass.size(), 0.0);
  for (int i = 0; i < theta_count_; ++i) {
    double row = 0.0;
    double* cdf = &table.cell_cdf[static_cast<std::size_t>(i) * (n_phi + 1)];
    for (int j = 0; j < n_phi; ++j) {
      const double m = mass[static_cast<std::size_t>(i) * n_phi + j] / total;
      table.density[static_cast<std::size_t>(i) * n_phi + j] = m / area[i];
      row += m;
      cdf[j + 1] = row;
    }
    for (int j = 1; j <= n_phi; ++j) cdf[j] = row > 0.0 ? cdf[j] / row : static_cast<double>(j) / n_phi;
    cdf[n_phi] = 1.0;
    table.row_cdf[i + 1] = table.row_cdf[i] + row;
  }
  table.row_cdf[theta_count_] = 1.0;
  return table;
}

Vec3 SpecularLobeSampler::sample_half_vector(const LobeTable& table, double u1, double u2,
                                             double u3, double& cell_density) const {
  const std::size_t i = find_interval(table.row_cdf.data(), theta_count_, u1);
  const double* cdf = &table.cell_cdf[i * (table.phi_count + 1)];
  const std::size_t j = find_interval(cdf, table.phi_count, u2);
  // Re-use the position of u2 inside its interval: uniform in [0, 1) and independent of j.
  const double width = cdf[j + 1] - cdf[j];
  const double v = width > 0.0 ? std::clamp((u2 - cdf[j]) / width, 0.0, 1.0) : 0.5;
  const double z_top = std::cos(theta_edges_[i]);
  const double z_bottom = std::cos(theta_edges_[i + 1]);
  const double z = z_top + (z_bottom - z_top) * u3;
  cell_density = table.density[i * table.phi_count + j];
  const double phi = (static_cast<double>(j) + v) * kTwoPi / table.phi_count;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

double SpecularLobeSampler::lobe_pdf(const LobeTable& table, const Vec3& h) const {
  if (h.z <= 0.0) return 0.0;
  const Spherical angles = spherical_from_direction(h);
  // Invert theta = (pi/2) t^2.
  int i = static_cast<int>(std::sqrt(std::min(angles.theta / kHalfPi, 1.0)) * theta_count_);
  i = std::clamp(i, 0, theta_count_ - 1);
  // The graded edges are not exactly representable: settle on the cell that holds theta.
  while (i > 0 && angles.theta < theta_edges_[i]) --i;
  while (i < theta_count_ - 1 && angles.theta >= theta_edges_[i + 1]) ++i;
  int j = static_cast<int>(angles.phi / kTwoPi * table.phi_count);
  j = std::clamp(j, 0, table.phi_count - 1);
  return table.density[static_cast<std::size_t>(i) * table.phi_count + j];
}

double SpecularLobeSampler::half_vector_pdf(const Vec3& h) const {
  double sum = 0.0;
  for (const LobeTable& table : lobes_) sum += lobe_pdf(table, h);
  return sum / static_cast<double>(lobes_.size());
}

std::optional<DirectionSample> SpecularLobeSampler::sample(const Vec3& k1, double u1, double u2,
                                                           double u3) const {
  if (k1.z <= 0.0) return std::nullopt;
  std::size_t lobe = 0;
  if (lobes_.size() > 1) {
    // Choose a lobe with u1 and rescale it back to [0, 1).
    const double scaled = u1 * static_cast<double>(lobes_.size());
    lobe = std::min(lobes_.size() - 1, static_cast<std::size_t>(scaled));
    u1 = scaled - static_cast<double>(lobe);
  }
  double cell_density = 0.0;
  const Vec3 h = sample_half_vector(lobes_[lobe], u1, u2, u3, cell_density);
  const double cos_d = k1.dot(h);
  if (cos_d <= 0.0) return std::nullopt;
  const Vec3 k2 = h * (2.0 * cos_d) - k1;
  if (k2.z <= 0.0) return std::nullopt;
  DirectionSample s;
  s.k2 = k2;
  // One lobe: the drawn cell's density is pdf_h, no need to find the cell again from angles.
  const double pdf_h = lobes_.size() == 1 ? cell_density : half_vector_pdf(h);
  s.pdf = pdf_h / (4.0 * cos_d);
  if (!(s.pdf > 0.0)) return std::nullopt;
  return s;
}

double SpecularLobeSampler::pdf(const Vec3& k1, const Vec3& k2) const {
  if (k1.z <= 0.0 || k2.z <= 0.0) return 0.0;
  const Vec3 h = half_vector(k1, k2);
  const double cos_d = k1.dot(h);
  if (cos_d <= 0.0) return 0.0;
  return half_vector_pdf(h) / (4.0 * cos_d);
}

}  // namespace brdfmap
