// Scatter / line plots for the benchmark report, drawn with OpenImageIO's ImageBufAlgo
// (render_line, render_box, render_text with the DejaVuSans font from fonts-dejavu-core) and
// written as PNG. Only the bench links this; the core never sees an image library.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace brdfmap::bench {

/// One data series: points (x[i], y[i]), optionally joined by a line, with optional per-point
/// text labels (empty strings draw nothing).
struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
  std::array<float, 3> colour{0.1f, 0.3f, 0.8f};
  bool line = false;        ///< join the points in the given order
  int marker_size = 3;      ///< half side of the square marker, pixels (0 = no marker)
  std::vector<std::string> labels;
};

/// A whole plot. Log axes drop points <= 0.
struct PlotSpec {
  std::string title, x_label, y_label;
  bool log_x = true;
  bool log_y = true;
  int width = 960;
  int height = 620;
  std::vector<PlotSeries> series;
};

/// Draws the plot and writes it to `path` as PNG. Throws std::runtime_error naming the file
/// when OpenImageIO cannot write it or cannot find the font.
void write_plot_png(const std::string& path, const PlotSpec& spec);

/// A fixed palette of distinguishable colours.
std::array<float, 3> palette_colour(int index);

}  // namespace brdfmap::bench
