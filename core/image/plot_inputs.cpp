// The parts of plots.h that need no image library: validation of the plot inputs and the
// difference figures and row captions of the comparison sheet (linked into the executables and
// the plug-in).
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "image/plots.h"
#include "math/conventions.h"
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

double relative_rms_at_nodes(const BrdfFunction& fit, const BrdfTable& table) {
  double difference = 0.0, reference = 0.0;
  std::size_t observed = 0;
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    ++observed;
    const std::optional<Rgb> f = fit.evaluate(direction_from_spherical(s.theta_i, s.phi_i),
                                              direction_from_spherical(s.theta_o, s.phi_o));
    for (int c = 0; c < 3; ++c) {
      const double m = s.value[c], r = f ? (*f)[c] : 0.0;
      difference += (m - r) * (m - r);
      reference += m * m;
    }
  }
  if (observed == 0) throw InvalidArgument("relative RMS at the nodes: the table has no sample");
  return reference > 0.0 ? std::sqrt(difference / reference) : 0.0;
}

std::string comparison_row_stats(const ComparisonRow& row) {
  char text[192];
  const double renders = 100.0 * relative_rms_difference(row.measured, row.reconstructed);
  if (std::isfinite(row.node_relative_rms)) {
    std::snprintf(text, sizeof text,
                  "holes %zu px; rel. RMS fit vs table at its nodes %.1f%%, renders (table "
                  "interpolated between nodes) %.1f%%",
                  row.measured.hole_pixels, 100.0 * row.node_relative_rms, renders);
  } else {
    std::snprintf(text, sizeof text,
                  "holes %zu px; rel. RMS of the renders (table interpolated between nodes vs "
                  "fit) %.1f%%",
                  row.measured.hole_pixels, renders);
  }
  return text;
}

}  // namespace brdfmap
