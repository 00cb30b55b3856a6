// What an instrument reads, as opposed to the material it measures (docs/method.md "The
// measured response"). A lens-imaging instrument such as a Fourier-optics BRDF meter maps each
// outgoing direction k2 to a point of its detector at the projected-disk coordinates
// (k2.x, k2.y) = (sin theta cos phi, sin theta sin phi); its detector and aperture read a spot
// of fixed size there, so one recorded value is the BRDF averaged over a small patch of that
// plane. In angles the patch grows towards grazing (d theta = d r / cos theta): a peak at
// theta_i = 60 deg is read twice as wide in theta as one at normal incidence, which no single
// material lobe draws at every incidence.
//
// The response modelled here: a Gaussian of standard deviation sigma in the projected-disk
// plane around the nominal outgoing direction, applied to the specular part (the body varies
// over a distance of radians, not of a spot, and is read as it is). The material -- what the
// renderers, exports and previews get -- is FittedBrdf of the fit's parameters; AsMeasuredBrdf
// is what the instrument would read of it: the bench predicts held-out measurements with it
// and `brdfmap eval --as-measured` writes it.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "math/conventions.h"
#include "table/brdf_function.h"

namespace brdfmap {

class FittedBrdf;
struct FitParameters;

/// The instrument's response: identity (sigma 0, every fit before it and every table the fit
/// finds unblurred) or a projected-disk Gaussian of standard deviation disk_sigma.
struct MeasuredResponse {
  double disk_sigma = 0.0;  ///< in projected-disk units (sin theta); 0.0175 is about 1 deg at normal incidence
  bool identity() const { return !(disk_sigma > 0.0); }
};

/// One node of the response around a nominal outgoing direction.
struct ResponseNode {
  Vec3 k2;              ///< a unit outgoing direction on the upper hemisphere
  double weight = 0.0;  ///< the weights of one direction's nodes sum to 1
};

/// The largest sigma the fit and fit.json accept: 0.1 (about 6 deg at normal incidence) is
/// wider than any instrument's spot; a wider "response" would be a lobe, not a response.
inline constexpr double kMaxDiskSigma = 0.1;

/// Widths (projected-disk units) of the specular lobe near k2 for light from k1 along the plane
/// of incidence and across it, for a lobe of elliptical scale alpha: a GGX lobe falls to half
/// at theta_h = 0.64 alpha, and theta_o moves twice as far as theta_h; in the disk plane that is
/// scaled by cos theta_o along the plane and by k1.h across it.
struct LobeWidths {
  double along = 1.0;
  double across = 1.0;
};
LobeWidths lobe_widths(double alpha, const Vec3& k1, const Vec3& k2);

/// The nodes of `response` around `k2` for light from `k1`: a product midpoint rule over the
/// disk of radius 3.5 sigma of the Gaussian in the projected-disk plane, weighted by the Gaussian, its axes
/// along and across the plane of incidence (k1's azimuth; k2's at normal incidence) so that
/// turning both directions about the normal turns the nodes with them (an isotropic material
/// stays isotropic as read). Along each axis the spacing is at most `kNodeSpacing` times the
/// lobe's width there (`widths`), with 5 to kMaxNodesPerAxis nodes (an odd number: one on k2):
/// a lobe narrower than the spot is still sampled across its peak. Nodes at or beyond the
/// disk's rim (the horizon) are left out and the weights renormalised over the rest. The
/// identity gives k2 itself with weight 1. `out` is cleared first.
void response_nodes(const MeasuredResponse& response, const Vec3& k1, const Vec3& k2, const LobeWidths& widths,
                    std::vector<ResponseNode>& out);

/// The node spacing as a fraction of the lobe's width, and the most nodes along one axis.
inline constexpr double kNodeSpacing = 1.0;
inline constexpr int kMaxNodesPerAxis = 25;

/// The material as `response` reads it: the body of `material` at (k1, k2) plus its specular
/// part averaged over the response's nodes around k2 (the lobe widths from the material's
/// narrowest elliptical scale). Equals `material` for the identity.
class AsMeasuredBrdf : public BrdfFunction {
 public:
  AsMeasuredBrdf(std::shared_ptr<const FittedBrdf> material, const MeasuredResponse& response);
  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override;
  const MeasuredResponse& response() const { return response_; }

 private:
  std::shared_ptr<const FittedBrdf> material_;
  MeasuredResponse response_;
  double alpha_ = 1.0;  ///< the narrowest elliptical scale of the material's lobes
};

/// What the instrument would read of the fit `parameters`: AsMeasuredBrdf of its material and
/// parameters.response, or the material itself when the response is the identity. What a fit is
/// compared with its measured samples by (the quality report, the held-out predictions).
std::shared_ptr<const BrdfFunction> as_measured(const FitParameters& parameters);

}  // namespace brdfmap
