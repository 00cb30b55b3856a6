// Importance sampling of the fitted specular lobe (model/fitted_brdf.h). Half vectors are drawn
// from a tabulated distribution proportional to p(h) (h.n), the density of facet normals
// weighted by their projected area (its integral is <h.n>, eq. 2), and reflected:
//
//   k2 = 2 (k1.h) h - k1,   pdf(k2) = pdf_h(h) / (4 k1.h)          (the reflection Jacobian)
//
// The table holds, per (theta_h, phi_h) cell, the integral of p(h) (h.n) over the cell; theta_h
// edges are graded towards the pole like the quadrature (math/quadrature.h), because the lobes
// are sharpest there. Within a cell h is uniform in solid angle, so pdf_h is piecewise constant
// and sample() and pdf() agree exactly (what the chi-square test checks); a rotation-invariant
// density gets one azimuth column and an exactly uniform phi_h. With one density per channel
// the lobe is chosen uniformly and pdf is the mean of the three.
//
// A half vector whose reflection falls below the horizon yields no direction (the sample is
// lost, as in visible-normal-free microfacet sampling); its probability is part of pdf's
// deficit from 1 over the upper hemisphere.
#pragma once

#include <optional>
#include <vector>

#include "model/fitted_brdf.h"

namespace brdfmap {

struct SamplerResolution {
  int theta = 128;  ///< theta_h cells on [0, pi/2], graded towards the pole
  int phi = 128;    ///< phi_h cells on [0, 2 pi) (1 for a rotation-invariant density)
};

struct DirectionSample {
  Vec3 k2;
  double pdf = 0.0;  ///< solid-angle density of k2 (1/sr)
};

/// Immutable after construction, thread-safe.
class SpecularLobeSampler {
 public:
  explicit SpecularLobeSampler(const FittedBrdf& brdf, const SamplerResolution& resolution = {});

  /// Draws k2 for the light direction k1 (z > 0) from three uniform numbers in [0, 1).
  /// std::nullopt when the reflected direction lies on or below the horizon.
  std::optional<DirectionSample> sample(const Vec3& k1, double u1, double u2, double u3) const;

  /// The density sample() draws k2 with (0 below the horizon).
  double pdf(const Vec3& k1, const Vec3& k2) const;
  /// The density of half vectors (1/sr), integrating to 1 over the hemisphere.
  double half_vector_pdf(const Vec3& h) const;

 private:
  struct LobeTable {
    int phi_count = 1;
    std::vector<double> row_cdf;   ///< [theta_count + 1], cumulative row masses, ends at 1
    std::vector<double> cell_cdf;  ///< [theta_count * (phi_count + 1)], within each row
    std::vector<double> density;   ///< [theta_count * phi_count], pdf_h inside each cell
  };

  LobeTable build(const MicrofacetDensity& density, int phi_count) const;
  Vec3 sample_half_vector(const LobeTable& table, double u1, double u2, double u3,
                          double& cell_density) const;
  double lobe_pdf(const LobeTable& table, const Vec3& h) const;

  int theta_count_;
  std::vector<double> theta_edges_;  ///< [theta_count + 1]
  std::vector<LobeTable> lobes_;
};

}  // namespace brdfmap
