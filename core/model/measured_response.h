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
#include <string>
#include <vector>

#include "math/conventions.h"
#include "table/brdf_function.h"

namespace brdfmap {

class FittedBrdf;
struct FitParameters;

/// The instrument's response: identity (every fit before it and every table the fit finds read
/// as it is), a projected-disk Gaussian of standard deviation disk_sigma, and the sample's tilt:
/// the sample's normal is (tilt_x, tilt_y, sqrt(1 - tilt_x^2 - tilt_y^2)) in the instrument's
/// frame (a sample mounted a fraction of a degree off the stage's axis moves the mirror direction
/// by twice that: at normal incidence the peak leaves theta_o = 0 and one side of every ring
/// reads brighter than the other).
/// Where the spot has one size: on the projected disk (a lens-imaging instrument: its detector
/// is the disk plane) or on the sphere of directions (a goniometer's detector: a cone of fixed
/// angle about k2).
enum class SpotChart { disk, sphere };

struct MeasuredResponse {
  /// The spot's standard deviation: in projected-disk units (sin theta) for the disk chart, in
  /// radians for the sphere chart; 0.0175 is about 1 deg at normal incidence either way.
  double disk_sigma = 0.0;
  SpotChart chart = SpotChart::disk;
  double tilt_x = 0.0;      ///< the sample normal's x in the instrument frame
  double tilt_y = 0.0;      ///< its y
  /// The lens's radial distortion kappa: the detector point the file calls k2 (projected-disk
  /// radius r = sin theta_o) receives the light of radius r (1 - kappa r^4) (to_true_direction).
  double distortion = 0.0;
  bool blurred() const { return disk_sigma > 0.0; }
  bool tilted() const { return tilt_x != 0.0 || tilt_y != 0.0; }
  bool distorted() const { return distortion != 0.0; }
  bool identity() const { return !blurred() && !tilted() && !distorted(); }
  /// The sample's normal in the instrument frame.
  Vec3 normal() const;
};

/// The chart of an instrument's spot from its name (an ASTM file's SYSTEM_NAME): a Light Tec
/// Mini-Diff images the outgoing hemisphere through a lens (the disk); a gonioreflectometer's
/// detector subtends a cone (the sphere); none for a name that says neither.
std::optional<SpotChart> instrument_spot_chart(const std::string& system_name);

/// The radial distortion (to_true_direction) of the lens of an instrument named `system_name`
/// (an ASTM file's SYSTEM_NAME), 0 when it is not known. A Light Tec Mini-Diff records the
/// specular peak of a 60 deg incidence 1-2 deg beyond the mirror direction while its 20 and 40
/// deg peaks lie within 0.5 deg of theirs: kMiniDiffDistortion (docs/method.md "The measured
/// response" says how it was measured).
double instrument_lens_distortion(const std::string& system_name);
inline constexpr double kMiniDiffDistortion = 0.019;

/// The largest tilt component the fit and fit.json accept: 0.02 (1.15 deg) is more than any
/// mounted sample is off; a larger "tilt" is a lobe's asymmetry, not the mounting.
inline constexpr double kMaxTilt = 0.02;

/// The largest |kappa| the fit and fit.json accept: 0.1 moves a direction recorded at
/// theta_o = 75 deg by 6 deg, more than any calibrated lens is off.
inline constexpr double kMaxDistortion = 0.1;

/// The outgoing direction whose light reaches the detector point the instrument records as
/// `k2` (both in the instrument's frame): the same azimuth, the projected-disk radius
/// r = |(k2.x, k2.y)| taken to r (1 - kappa r^4). A lens-imaging instrument maps directions to
/// detector points through its lens; a lens calibrated near the axis and a little off towards
/// the rim of its field records a peak at theta_o = 62 deg that lies at 60 deg (the r^4 term:
/// the error grows with the fifth power of the radius and vanishes near the axis). The
/// identity when the response has no distortion.
Vec3 to_true_direction(const MeasuredResponse& response, const Vec3& k2);

/// `k` (in the instrument's frame) in the sample's frame: the rotation that takes the sample's
/// normal to z, about the axis normal x z. The identity when the response is not tilted.
Vec3 to_sample_frame(const MeasuredResponse& response, const Vec3& k);

/// One node of the response around a nominal outgoing direction.
struct ResponseNode {
  Vec3 k2;              ///< a unit outgoing direction on the upper hemisphere
  double weight = 0.0;  ///< the weights of one direction's nodes sum to 1
};

/// The largest sigma the fit and fit.json accept: 0.1 (about 6 deg at normal incidence) is
/// wider than any instrument's spot; a wider "response" would be a lobe, not a response.
inline constexpr double kMaxDiskSigma = 0.1;

/// Widths (in `chart`'s units) of the specular lobe near k2 for light from k1 along the plane of
/// incidence and across it, for a lobe of elliptical scale alpha: a GGX lobe falls to half at
/// theta_h = 0.64 alpha, and theta_o moves twice as far as theta_h; across the plane that is
/// scaled by k1.h, and along it, in the disk plane, by cos theta_o.
struct LobeWidths {
  double along = 1.0;
  double across = 1.0;
};
LobeWidths lobe_widths(double alpha, const Vec3& k1, const Vec3& k2, SpotChart chart = SpotChart::disk);

/// The unit direction of the plane of incidence in the disk plane: k1's azimuth, k2's at normal
/// incidence, x when both are at the normal. The axis the response's rule is laid along.
struct DiskAxis {
  double x = 1.0, y = 0.0;
};
DiskAxis incidence_axis(const Vec3& k1, const Vec3& k2);

/// The nodes of `response` around `k2` for light from `k1`: a product midpoint rule over the
/// disk of radius 3.5 sigma of the Gaussian in the response's chart (the projected-disk plane,
/// or the sphere's tangent plane at k2 mapped back onto the sphere), weighted by the Gaussian, its axes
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

/// The material as `response` reads it: the recorded outgoing direction taken to the one whose
/// light the detector point receives (to_true_direction), the directions turned into the
/// sample's frame, the body
/// of `material` there plus its specular part averaged over the response's nodes around k2
/// (placed in the instrument's disk, then turned; the lobe widths from the material's narrowest
/// elliptical scale). Equals `material` for the identity.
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
