// Line plots and the d / f slices of plots.h.
#include <algorithm>
#include <cmath>
#include <limits>

#include "image/oiio_output.h"
#include "image/plot_canvas.h"
#include "image/plots.h"
#include "math/errors.h"

namespace brdfmap {

using image_detail::Align;
using image_detail::Canvas;

namespace {

struct Range {
  double low = std::numeric_limits<double>::infinity();
  double high = -std::numeric_limits<double>::infinity();
  void add(double v) { low = std::min(low, v), high = std::max(high, v); }
};

bool point_valid(const PlotCurve& curve, std::size_t i) {
  return (curve.valid.empty() || curve.valid[i]) && std::isfinite(curve.x[i]) &&
         std::isfinite(curve.y[i]);
}

/// Normalised height of y on the panel's value axis (0 = bottom, 1 = top), clamped.
double value_fraction(double y, double low, double high, PlotScale scale) {
  double t;
  if (scale == PlotScale::logarithmic) {
    // Zeros and negatives have no logarithm: they sit on the lower edge.
    t = y <= low ? 0.0 : (std::log10(y) - std::log10(low)) / (std::log10(high) - std::log10(low));
  } else {
    t = (y - low) / (high - low);
  }
  return std::clamp(t, 0.0, 1.0);
}

void draw_panel(Canvas& canvas, const LinePlot& panel, int x0, int y0, const PlotStyle& style) {
  const int w = style.panel_width, h = style.panel_height;
  Range xr, yr;
  for (const auto& curve : panel.curves) {
    for (std::size_t i = 0; i < curve.x.size(); ++i) {
      if (!point_valid(curve, i)) continue;
      xr.add(curve.x[i]);
      yr.add(curve.y[i]);
    }
  }
  if (panel.x_max > panel.x_min) xr.low = panel.x_min, xr.high = panel.x_max;
  // Empty or degenerate data still gets a drawable axis.
  if (!(xr.high > xr.low))
    xr.low = std::isfinite(xr.low) ? xr.low - 1.0 : 0.0, xr.high = xr.low + 2.0;
  double y_low, y_high;
  if (style.scale == PlotScale::logarithmic) {
    y_high = yr.high > 0.0 ? yr.high * 1.5 : 1.0;
    y_low = y_high * std::pow(10.0, -style.log_decades);
  } else {
    y_low = std::isfinite(yr.low) ? std::min(0.0, yr.low) : 0.0;
    y_high = std::isfinite(yr.high) && yr.high > y_low ? yr.high * 1.05 : y_low + 1.0;
  }
  auto px = [&](double x) {
    return x0 + static_cast<int>(std::lround((x - xr.low) / (xr.high - xr.low) * w));
  };
  auto py = [&](double y) {
    return y0 + h -
           static_cast<int>(std::lround(value_fraction(y, y_low, y_high, style.scale) * h));
  };
  const int fs = style.font_size - 2;
  canvas.box(x0 - 1, y0 - 1, x0 + w, y0 + h, image_detail::kBlack);
  for (const double t : image_detail::nice_ticks(xr.low, xr.high, 6, panel.x_tick_step)) {
    canvas.line(px(t), y0 + h, px(t), y0 + h + 5, image_detail::kBlack);
    canvas.text(px(t), y0 + h + 7, image_detail::tick_label(t), fs, image_detail::kBlack,
                Align::centre, Align::start);
  }
  std::vector<double> y_ticks;
  std::vector<std::string> y_labels;
  if (style.scale == PlotScale::logarithmic) {
    const int first = static_cast<int>(std::ceil(std::log10(y_low) - 1e-9));
    const int last = static_cast<int>(std::floor(std::log10(y_high) + 1e-9));
    for (int k = first; k <= last; ++k) {
      y_ticks.push_back(std::pow(10.0, k));
      y_labels.push_back("1e" + std::to_string(k));
    }
  } else {
    for (const double t : image_detail::nice_ticks(y_low, y_high, 5)) {
      y_ticks.push_back(t);
      y_labels.push_back(image_detail::tick_label(t));
    }
  }
  for (std::size_t i = 0; i < y_ticks.size(); ++i) {
    const int y = py(y_ticks[i]);
    canvas.line(x0 + 1, y, x0 + w - 1, y, {0.9f, 0.9f, 0.9f});  // light grid line
    canvas.line(x0 - 5, y, x0, y, image_detail::kBlack);
    canvas.text(x0 - 8, y, y_labels[i], fs, image_detail::kBlack, Align::end, Align::centre);
  }
  for (const auto& curve : panel.curves) {
    const auto colour = image_detail::series_colour(curve.colour_index);
    bool have_previous = false;
    int previous_x = 0, previous_y = 0;
    for (std::size_t i = 0; i < curve.x.size(); ++i) {
      if (!point_valid(curve, i)) {
        have_previous = false;  // a gap in the data breaks the line
        continue;
      }
      const int x = px(curve.x[i]), y = py(curve.y[i]);
      if (curve.markers) {
        canvas.fill_rect(x - 3, y - 3, x + 4, y + 4, colour);
      } else if (have_previous) {
        canvas.line(previous_x, previous_y, x, y, colour, 2);
      }
      previous_x = x, previous_y = y, have_previous = true;
    }
  }
  canvas.text(x0 + w / 2, y0 + h + 8 + fs + 6, panel.x_label, style.font_size, image_detail::kBlack,
              Align::centre, Align::start);
  canvas.text(x0 - 60, y0 - 6, panel.y_label, fs, image_detail::kBlack, Align::start, Align::end);
  canvas.text(x0 + w / 2, y0 - 24, panel.title, style.font_size, image_detail::kBlack,
              Align::centre, Align::end);
  // Legend to the right of the plot area.
  int ly = y0 + 4;
  for (const auto& curve : panel.curves) {
    const auto colour = image_detail::series_colour(curve.colour_index);
    const int lx = x0 + w + 14;
    if (curve.markers) {
      canvas.fill_rect(lx + 8, ly + 4, lx + 15, ly + 11, colour);
    } else {
      canvas.line(lx, ly + 7, lx + 22, ly + 7, colour, 2);
    }
    canvas.text(lx + 30, ly + 7, curve.label, fs, image_detail::kBlack, Align::start,
                Align::centre);
    ly += fs + 8;
  }
}

}  // namespace

std::vector<unsigned char> oiio::plot_lines_png(const std::vector<LinePlot>& panels,
                                                const PlotStyle& style) {
  style.validate();
  if (panels.empty()) throw InvalidArgument("line plot: expected at least one panel");
  for (const auto& panel : panels) {
    for (const auto& curve : panel.curves) {
      if (curve.x.size() != curve.y.size() ||
          (!curve.valid.empty() && curve.valid.size() != curve.x.size())) {
        throw InvalidArgument("line plot curve '" + curve.label +
                              "': x, y (and valid) must have the same length");
      }
    }
  }
  const int left = 80, legend = 190, top = 70, bottom = 70;
  const int panel_total = left + style.panel_width + legend;
  Canvas canvas(panel_total * static_cast<int>(panels.size()), top + style.panel_height + bottom,
                image_detail::kWhite, style.font);
  for (std::size_t i = 0; i < panels.size(); ++i) {
    draw_panel(canvas, panels[i], static_cast<int>(i) * panel_total + left, top, style);
  }
  return canvas.encode_png();
}

namespace {

std::size_t nearest_index(const std::vector<double>& axis, double value) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < axis.size(); ++i) {
    if (std::fabs(axis[i] - value) < std::fabs(axis[best] - value)) best = i;
  }
  return best;
}

std::string degree_label(double radians) {
  return image_detail::tick_label(radians_to_degrees(radians)) + " deg";
}

}  // namespace

std::vector<LinePlot> oiio::distribution_slices(const DistributionPlotData& data,
                                                const std::vector<double>& phi_h_values,
                                                const std::vector<double>& theta_h_values) {
  data.fitted.validate("fitted distribution f");
  const bool with_observed = !data.observed.empty();
  if (with_observed) data.observed.validate("observed distribution d");
  const HeatMapGrid& f = data.fitted;
  const std::size_t columns = f.phi_h.size();

  LinePlot by_theta;
  by_theta.title = "slices at fixed phi_h";
  by_theta.x_label = "theta_h (degrees)";
  by_theta.y_label = "d, f";
  by_theta.x_tick_step = 15.0;
  LinePlot by_phi;
  by_phi.title = "slices at fixed theta_h";
  by_phi.x_label = "phi_h (degrees)";
  by_phi.y_label = "d, f";
  by_phi.x_tick_step = 45.0;

  auto add_pair = [&](LinePlot& panel, const std::string& where, int colour,
                      const std::vector<double>& x, const std::vector<std::size_t>& cells) {
    PlotCurve fitted{"f, " + where, x, {}, {}, false, colour};
    for (const std::size_t c : cells) fitted.y.push_back(f.values[c]);
    if (with_observed) {
      PlotCurve observed{"d, " + where, x, {}, {}, true, colour};
      for (const std::size_t c : cells) {
        observed.y.push_back(data.observed.values[c]);
        observed.valid.push_back(data.observed.observed.empty() ? 1 : data.observed.observed[c]);
      }
      panel.curves.push_back(std::move(observed));
    }
    panel.curves.push_back(std::move(fitted));
  };

  std::vector<double> theta_degrees, phi_degrees;
  for (const double t : f.theta_h) theta_degrees.push_back(radians_to_degrees(t));
  for (const double p : f.phi_h) phi_degrees.push_back(radians_to_degrees(p));
  // The x ranges run over the cells' extent (half a spacing beyond the first and last centre).
  auto set_range = [](LinePlot& panel, const std::vector<double>& centres) {
    const double half = centres.size() > 1 ? 0.5 * (centres[1] - centres[0]) : 0.5;
    panel.x_min = centres.front() - half;
    panel.x_max = centres.back() +
                  (centres.size() > 1 ? 0.5 * (centres.back() - centres[centres.size() - 2]) : 0.5);
  };
  set_range(by_theta, theta_degrees);
  set_range(by_phi, phi_degrees);
  for (std::size_t s = 0; s < phi_h_values.size(); ++s) {
    const std::size_t j = nearest_index(f.phi_h, phi_h_values[s]);
    std::vector<std::size_t> cells;
    for (std::size_t i = 0; i < f.theta_h.size(); ++i) cells.push_back(i * columns + j);
    add_pair(by_theta, "phi_h = " + degree_label(f.phi_h[j]), static_cast<int>(s), theta_degrees,
             cells);
  }
  for (std::size_t s = 0; s < theta_h_values.size(); ++s) {
    const std::size_t i = nearest_index(f.theta_h, theta_h_values[s]);
    std::vector<std::size_t> cells;
    for (std::size_t j = 0; j < columns; ++j) cells.push_back(i * columns + j);
    add_pair(by_phi, "theta_h = " + degree_label(f.theta_h[i]), static_cast<int>(s), phi_degrees,
             cells);
  }
  return {by_theta, by_phi};
}

}  // namespace brdfmap
