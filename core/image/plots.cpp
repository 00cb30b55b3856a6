#include "image/plots.h"

#include <OpenImageIO/imagebuf.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "image/oiio_output.h"
#include "image/plot_canvas.h"
#include "math/errors.h"

namespace brdfmap {

using image_detail::Align;
using image_detail::Canvas;
using image_detail::Colour;

namespace {

constexpr Colour kHatchLight{0.85f, 0.85f, 0.85f};
constexpr Colour kHatchDark{0.45f, 0.45f, 0.45f};

/// Maps values to [0, 1] on the style's scale, shared by every panel of a figure.
struct ValueScale {
  PlotScale scale = PlotScale::logarithmic;
  double low = 0.0, high = 1.0;  ///< in value units (log scale: low = high / 10^decades)

  double normalise(double v) const {
    if (scale == PlotScale::linear) return (v - low) / (high - low);
    // Zeros and negatives have no logarithm: they sit at the bottom of the scale.
    if (v <= low) return 0.0;
    return (std::log10(v) - std::log10(low)) / (std::log10(high) - std::log10(low));
  }
};

ValueScale make_scale(const PlotStyle& style, double max_value, double min_value) {
  ValueScale s;
  s.scale = style.scale;
  // An all-zero plot still needs a non-empty range.
  s.high = max_value > 0.0 ? max_value : 1.0;
  if (s.scale == PlotScale::logarithmic) {
    s.low = s.high * std::pow(10.0, -style.log_decades);
  } else {
    s.low = std::min(0.0, min_value);
    if (s.high <= s.low) s.high = s.low + 1.0;
  }
  return s;
}

/// Cell edges from centres: midpoints inside, half a spacing beyond the ends.
std::vector<double> cell_edges(const std::vector<double>& centres) {
  std::vector<double> edges(centres.size() + 1);
  if (centres.size() == 1) {
    edges[0] = centres[0] - 0.5, edges[1] = centres[0] + 0.5;
    return edges;
  }
  for (std::size_t i = 1; i < centres.size(); ++i) edges[i] = 0.5 * (centres[i - 1] + centres[i]);
  edges.front() = centres.front() - (edges[1] - centres.front());
  edges.back() = centres.back() + (centres.back() - edges[centres.size() - 1]);
  return edges;
}

std::size_t cell_of(const std::vector<double>& edges, double x) {
  const auto it = std::upper_bound(edges.begin(), edges.end(), x);
  const std::ptrdiff_t i = (it - edges.begin()) - 1;
  return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(i, 0, edges.size() - 2));
}

/// Ticks along one axis of a panel; `to_pixel` maps a value to the pixel coordinate.
template <typename ToPixel>
void draw_x_ticks(Canvas& canvas, const std::vector<double>& ticks, ToPixel to_pixel, int y,
                  int font_size) {
  for (const double t : ticks) {
    const int x = to_pixel(t);
    canvas.line(x, y, x, y + 5, image_detail::kBlack);
    canvas.text(x, y + 7, image_detail::tick_label(t), font_size, image_detail::kBlack,
                Align::centre, Align::start);
  }
}

template <typename ToPixel>
void draw_y_ticks(Canvas& canvas, const std::vector<double>& ticks,
                  const std::vector<std::string>& labels, ToPixel to_pixel, int x, int font_size) {
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    const int y = to_pixel(ticks[i]);
    canvas.line(x - 5, y, x, y, image_detail::kBlack);
    canvas.text(x - 8, y, labels[i], font_size, image_detail::kBlack, Align::end, Align::centre);
  }
}

/// Tick values and labels of a value scale (decades for log, nice values for linear).
void scale_ticks(const ValueScale& scale, std::vector<double>& ticks,
                 std::vector<std::string>& labels) {
  ticks.clear(), labels.clear();
  if (scale.scale == PlotScale::logarithmic) {
    const int first = static_cast<int>(std::ceil(std::log10(scale.low) - 1e-9));
    const int last = static_cast<int>(std::floor(std::log10(scale.high) + 1e-9));
    const int stride = std::max(1, (last - first + 1) / 7);
    for (int k = first; k <= last; k += stride) {
      ticks.push_back(std::pow(10.0, k));
      labels.push_back("1e" + std::to_string(k));
    }
  } else {
    for (const double t : image_detail::nice_ticks(scale.low, scale.high, 5)) {
      ticks.push_back(t);
      labels.push_back(image_detail::tick_label(t));
    }
  }
}

/// One heat map panel with its frame, ticks and title; plot area at (x0, y0).
void draw_heat_map(Canvas& canvas, const HeatMapGrid& grid, const ValueScale& scale, int x0, int y0,
                   const PlotStyle& style, const std::string& title) {
  const int w = style.panel_width, h = style.panel_height;
  const std::vector<double> theta_edges = cell_edges(grid.theta_h);
  const std::vector<double> phi_edges = cell_edges(grid.phi_h);
  std::vector<float> pixels(3 * static_cast<std::size_t>(w) * h);
  for (int py = 0; py < h; ++py) {
    const double theta =
        theta_edges.back() - (py + 0.5) / h * (theta_edges.back() - theta_edges.front());
    const std::size_t row = cell_of(theta_edges, theta);
    for (int px = 0; px < w; ++px) {
      const double phi =
          phi_edges.front() + (px + 0.5) / w * (phi_edges.back() - phi_edges.front());
      const std::size_t cell = row * grid.phi_h.size() + cell_of(phi_edges, phi);
      Colour c;
      if (!grid.observed.empty() && !grid.observed[cell]) {
        c = (px + py) % 8 < 2 ? kHatchDark : kHatchLight;
      } else {
        c = image_detail::colour_map(scale.normalise(grid.values[cell]));
      }
      std::copy(c.begin(), c.end(), &pixels[3 * (static_cast<std::size_t>(py) * w + px)]);
    }
  }
  OIIO::ImageBuf panel(OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT));
  panel.set_pixels(panel.roi(), OIIO::TypeDesc::FLOAT, pixels.data());
  canvas.paste(panel, x0, y0);
  canvas.box(x0 - 1, y0 - 1, x0 + w, y0 + h, image_detail::kBlack);

  const double phi_lo = radians_to_degrees(phi_edges.front()),
               phi_hi = radians_to_degrees(phi_edges.back());
  const double theta_lo = radians_to_degrees(theta_edges.front()),
               theta_hi = radians_to_degrees(theta_edges.back());
  const int fs = style.font_size - 2;
  draw_x_ticks(
      canvas, image_detail::nice_ticks(phi_lo, phi_hi, 5, phi_hi - phi_lo > 180 ? 90.0 : 0.0),
      [&](double v) {
        return x0 + static_cast<int>(std::lround((v - phi_lo) / (phi_hi - phi_lo) * w));
      },
      y0 + h, fs);
  std::vector<double> theta_ticks =
      image_detail::nice_ticks(theta_lo, theta_hi, 6, theta_hi - theta_lo > 45 ? 15.0 : 0.0);
  std::vector<std::string> theta_labels;
  for (const double t : theta_ticks) theta_labels.push_back(image_detail::tick_label(t));
  draw_y_ticks(
      canvas, theta_ticks, theta_labels,
      [&](double v) {
        return y0 + h - static_cast<int>(std::lround((v - theta_lo) / (theta_hi - theta_lo) * h));
      },
      x0, fs);
  canvas.text(x0 + w / 2, y0 + h + 8 + fs + 6, "phi_h (degrees)", style.font_size,
              image_detail::kBlack, Align::centre, Align::start);
  canvas.text(x0 - 60, y0 - 6, "theta_h (degrees)", fs, image_detail::kBlack, Align::start,
              Align::end);
  canvas.text(x0 + w / 2, y0 - 6, title, style.font_size, image_detail::kBlack, Align::centre,
              Align::end);
}

void draw_colour_bar(Canvas& canvas, const ValueScale& scale, int x0, int y0, int height,
                     int font_size) {
  const int w = 18;
  for (int py = 0; py < height; ++py) {
    const double t = 1.0 - (py + 0.5) / height;
    canvas.fill_rect(x0, y0 + py, x0 + w, y0 + py + 1, image_detail::colour_map(t));
  }
  canvas.box(x0 - 1, y0 - 1, x0 + w, y0 + height, image_detail::kBlack);
  std::vector<double> ticks;
  std::vector<std::string> labels;
  scale_ticks(scale, ticks, labels);
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    const int y = y0 + height - static_cast<int>(std::lround(scale.normalise(ticks[i]) * height));
    canvas.line(x0 + w, y, x0 + w + 5, y, image_detail::kBlack);
    canvas.text(x0 + w + 8, y, labels[i], font_size, image_detail::kBlack, Align::start,
                Align::centre);
  }
}

}  // namespace

std::vector<unsigned char> oiio::plot_distribution_png(const DistributionPlotData& data,
                                                       const PlotStyle& style) {
  style.validate();
  data.fitted.validate("fitted distribution f");
  const bool with_observed = !data.observed.empty();
  if (with_observed) {
    data.observed.validate("observed distribution d");
    if (data.observed.theta_h != data.fitted.theta_h || data.observed.phi_h != data.fitted.phi_h) {
      throw InvalidArgument("distribution plot: d and f must share the same (theta_h, phi_h) grid");
    }
  }
  double max_value = 0.0, min_value = std::numeric_limits<double>::infinity();
  auto visit = [&](const HeatMapGrid& grid) {
    for (std::size_t i = 0; i < grid.values.size(); ++i) {
      if (!grid.observed.empty() && !grid.observed[i]) continue;
      max_value = std::max(max_value, grid.values[i]);
      min_value = std::min(min_value, grid.values[i]);
    }
  };
  visit(data.fitted);
  if (with_observed) visit(data.observed);
  const ValueScale scale = make_scale(style, max_value, min_value);

  const int panels = with_observed ? 2 : 1;
  const int left = 80, gap = 70, top = 70, bottom = 90;
  const int bar_x = left + panels * style.panel_width + (panels - 1) * gap + 30;
  Canvas canvas(bar_x + 110, top + style.panel_height + bottom, image_detail::kWhite, style.font);
  if (!data.title.empty()) {
    canvas.text(canvas.width() / 2, 10, data.title, style.font_size + 2, image_detail::kBlack,
                Align::centre, Align::start);
  }
  int x = left;
  if (with_observed) {
    draw_heat_map(canvas, data.observed, scale, x, top, style, "observed d(theta_h, phi_h)");
    x += style.panel_width + gap;
  }
  draw_heat_map(canvas, data.fitted, scale, x, top, style, "fitted f(theta_h, phi_h)");
  draw_colour_bar(canvas, scale, bar_x, top, style.panel_height, style.font_size - 2);
  const int legend_y = top + style.panel_height + 60;
  if (with_observed) {
    for (int py = 0; py < 14; ++py) {
      for (int px = 0; px < 28; ++px) {
        canvas.set_pixel(left + px, legend_y + py, (px + py) % 8 < 2 ? kHatchDark : kHatchLight);
      }
    }
    canvas.text(left + 36, legend_y + 7, "no samples", style.font_size - 2, image_detail::kBlack,
                Align::start, Align::centre);
  }
  canvas.text(bar_x + 110 - 8, legend_y + 7,
              style.scale == PlotScale::logarithmic ? "log colour scale" : "linear colour scale",
              style.font_size - 2, image_detail::kBlack, Align::end, Align::centre);
  return canvas.encode_png();
}

}  // namespace brdfmap
