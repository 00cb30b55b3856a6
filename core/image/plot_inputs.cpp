// The parts of plots.h that need no image library: validation of the plot inputs and the
// difference figure of the comparison sheet (linked into the executables and the plug-in).
#include <cmath>

#include "image/plots.h"
#include "math/errors.h"

namespace brdfmap {

void HeatMapGrid::validate(const std::string& what) const {
  const std::size_t cells = theta_h.size() * phi_h.size();
  if (theta_h.empty() || phi_h.empty() || values.size() != cells) {
    throw InvalidArgument(what + ": expected " + std::to_string(theta_h.size()) + " x " +
                          std::to_string(phi_h.size()) + " values on non-empty axes, got " +
                          std::to_string(values.size()));
  }
  if (!observed.empty() && observed.size() != cells) {
    throw InvalidArgument(what + ": observed mask has " + std::to_string(observed.size()) +
                          " entries, expected " + std::to_string(cells));
  }
  for (const auto* axis : {&theta_h, &phi_h}) {
    for (std::size_t i = 0; i < axis->size(); ++i) {
      if (!std::isfinite((*axis)[i]) || (i > 0 && (*axis)[i] <= (*axis)[i - 1])) {
        throw InvalidArgument(what + ": axis values must be finite and strictly increasing");
      }
    }
  }
  for (const double v : values) {
    if (!std::isfinite(v)) throw InvalidArgument(what + ": values must be finite");
  }
}

void PlotStyle::validate() const {
  if (panel_width < 64 || panel_height < 64 || panel_width > 4096 || panel_height > 4096) {
    throw InvalidArgument("plot style: panel_width and panel_height must be in 64..4096");
  }
  if (!(log_decades >= 0.5 && log_decades <= 12.0)) {
    throw InvalidArgument("plot style: log_decades must be in 0.5..12");
  }
  if (font_size < 8 || font_size > 48) {
    throw InvalidArgument("plot style: font_size must be in 8..48");
  }
}

double relative_rms_difference(const RenderImage& measured, const RenderImage& reconstructed) {
  if (measured.size != reconstructed.size) {
    throw InvalidArgument("relative RMS difference: renders differ in size");
  }
  double difference = 0.0, reference = 0.0;
  for (std::size_t i = 0; i < measured.on_sphere.size(); ++i) {
    if (!measured.on_sphere[i] || !reconstructed.on_sphere[i] || measured.hole[i] ||
        reconstructed.hole[i]) {
      continue;
    }
    for (int c = 0; c < 3; ++c) {
      const double m = measured.rgb[3 * i + c], r = reconstructed.rgb[3 * i + c];
      difference += (m - r) * (m - r);
      reference += m * m;
    }
  }
  // A black reference has no scale to be relative to.
  return reference > 0.0 ? std::sqrt(difference / reference) : 0.0;
}

}  // namespace brdfmap
