// Plots of brdfmap as PNG: the observed distribution d(theta_h, phi_h) against the fitted
// density f (heat maps and slices, the paper's Fig. 6-7) and the comparison sheet of measured
// and reconstructed sphere renders (the paper's Fig. 2 and 8).
//
// Inputs are plain data (grids with masks, curves, renders) so this code does not depend on
// the fitter; the CLI and the service fill them in.
//
// Conventions of every plot:
//   * angles are stored in radians and drawn in degrees;
//   * heat maps: phi_h runs left to right, theta_h bottom (0) to top; the colour scale is
//     shared by both panels and drawn as a colour bar; cells without samples (observed == 0)
//     are drawn as a light grey hatch ("no samples" in the legend), never as a colour;
//   * line plots: the observed d is drawn as markers (points without samples are left out),
//     the fitted f as solid lines of the same colour;
//   * logarithmic scales show `log_decades` decades below the largest value; smaller values
//     (including zeros) sit on the lower edge;
//   * text is ASCII ("theta_h", "phi_h", "deg"): OpenImageIO 2.4's render_text draws bytes,
//     not UTF-8 code points, so Greek letters would come out as boxes.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "image/image_io.h"
#include "render/sphere_renderer.h"
#include "table/brdf_function.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// Values on a (theta_h, phi_h) grid, theta-major: values[i_theta * phi_h.size() + i_phi].
struct HeatMapGrid {
  std::vector<double> theta_h;  ///< cell centres (radians), strictly increasing
  std::vector<double> phi_h;    ///< cell centres (radians), strictly increasing
  std::vector<double> values;
  /// 1 where the cell has samples, 0 where it has none; empty = every cell observed.
  std::vector<std::uint8_t> observed;

  /// True when the grid holds no values (an absent d).
  bool empty() const { return values.empty(); }
  /// Throws InvalidArgument (naming `what`) when the sizes do not match or axes are not
  /// increasing or values are not finite.
  void validate(const std::string& what) const;
};

/// The observed distribution d and the fitted f on the same grid.
struct DistributionPlotData {
  HeatMapGrid observed;  ///< d(theta_h, phi_h); may be empty (then only f is drawn)
  HeatMapGrid fitted;    ///< f(theta_h, phi_h) = rho_s u(theta_h) v(phi_h) (eq. 5)
  std::string title;     ///< drawn above the panels; may be empty
};

enum class PlotScale { linear, logarithmic };

/// Look of the plots. Every field has a default.
struct PlotStyle {
  int panel_width = 420;                     ///< plot area of one panel, pixels (>= 64)
  int panel_height = 280;                    ///< (>= 64)
  PlotScale scale = PlotScale::logarithmic;  ///< value axis of heat maps and slices
  double log_decades = 4.0;                  ///< range of a logarithmic scale, 0.5..12
  std::string font = "DejaVuSans";           ///< a font name or a .ttf path
  int font_size = 14;                        ///< 8..48

  /// Throws InvalidArgument naming the field.
  void validate() const;
};

/// distribution.png: d and f heat maps side by side with axes, tick labels and a colour bar.
/// Throws InvalidArgument for malformed grids (or when d and f have different axes),
/// std::runtime_error when the font cannot be loaded or encoding fails.
std::vector<unsigned char> plot_distribution_png(const DistributionPlotData& data,
                                                 const PlotStyle& style = {});

/// One curve of a line plot. `valid` (empty = all valid) leaves points out.
struct PlotCurve {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  std::vector<std::uint8_t> valid;
  bool markers = false;  ///< true: markers at the points; false: a solid line through them
  int colour_index = 0;  ///< index into the series colours (same index = same colour)
};

/// One panel of line plots.
struct LinePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotCurve> curves;
  double x_min = 0.0, x_max = 0.0;  ///< x range; equal = from the data
  double x_tick_step = 0.0;         ///< > 0: ticks at its multiples; 0 = automatic
};

/// Line plot panels side by side, each with axes, ticks and a legend; y uses style.scale.
std::vector<unsigned char> plot_lines_png(const std::vector<LinePlot>& panels,
                                          const PlotStyle& style = {});

/// The slices of the paper's Fig. 6-7: panel 1 is d and f against theta_h at each azimuth of
/// `phi_h_values` (radians; the nearest grid column is used and named in the legend), panel 2
/// against phi_h at each elevation of `theta_h_values` (nearest grid row). x in degrees.
std::vector<LinePlot> distribution_slices(const DistributionPlotData& data,
                                          const std::vector<double>& phi_h_values,
                                          const std::vector<double>& theta_h_values);

/// One row of the comparison sheet: two renders of the same scene and a label for it.
struct ComparisonRow {
  std::string label;          ///< e.g. "light near the view direction (theta 10, phi 0)"
  RenderImage measured;       ///< eq. 22, from the table interpolated between its nodes (holes)
  RenderImage reconstructed;  ///< eq. 23 (cosine restored), from the fit
  /// The fit against the table at the table's own measured nodes (relative_rms_at_nodes), NaN
  /// when not computed. The renders' difference also holds the interpolation error of the
  /// measured render between nodes (a coarse grid shows tens of per cent for an exact fit).
  double node_relative_rms = std::numeric_limits<double>::quiet_NaN();
};

/// sqrt(sum |f - m|^2 / sum |m|^2) over the observed samples of `table` and three channels,
/// f = `fit` at the sample's directions, m the measured value; 0 for a black table. Throws
/// InvalidArgument when the table has no observed sample.
double relative_rms_at_nodes(const BrdfFunction& fit, const BrdfTable& table);

/// The statistics line of a comparison row: the hole count, the fit's relative RMS at the
/// table's nodes (when known) and the renders' relative RMS difference, named as what it is
/// (the table interpolated between its nodes against the fit).
std::string comparison_row_stats(const ComparisonRow& row);

/// compare.png: per row, measured | reconstructed | |measured - reconstructed|, all tone
/// mapped with `png` (same exposure, so the difference is to scale). Holes of the measured
/// render are drawn as the hole checkerboard in the measured and the difference column. Each
/// row's label carries comparison_row_stats: the hole count, the fit at the table's nodes and
/// the relative RMS difference of the renders over pixels that are on the sphere and not
/// holes, sqrt(sum |m - r|^2 / sum |m|^2) over the three channels.
/// Throws InvalidArgument when the two renders of a row differ in size or there are no rows.
std::vector<unsigned char> comparison_sheet_png(const std::vector<ComparisonRow>& rows,
                                                const PngOptions& png = {},
                                                const PlotStyle& style = {});

/// The relative RMS difference used in the comparison sheet labels (see above); 0 when the
/// measured render has no energy on the compared pixels.
double relative_rms_difference(const RenderImage& measured, const RenderImage& reconstructed);

}  // namespace brdfmap
