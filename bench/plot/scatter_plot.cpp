#include "plot/scatter_plot.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace brdfmap::bench {
namespace {

namespace ibuf = OIIO::ImageBufAlgo;
constexpr const char* kFont = "DejaVuSans";

struct Axis {
  double lo = 0.0, hi = 1.0;
  bool log = true;
  int pixel_lo = 0, pixel_hi = 1;  // pixel of lo and of hi
  double transform(double v) const { return log ? std::log10(v) : v; }
  int pixel(double v) const {
    const double t = (transform(v) - transform(lo)) / (transform(hi) - transform(lo));
    return static_cast<int>(std::lround(pixel_lo + t * (pixel_hi - pixel_lo)));
  }
};

/// Data range of one axis, padded; log axes get whole-decade-friendly padding.
void fit_range(Axis& axis, const std::vector<double>& values) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : values) {
    if (!std::isfinite(v) || (axis.log && v <= 0.0)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!std::isfinite(lo)) { lo = axis.log ? 1.0 : 0.0; hi = axis.log ? 10.0 : 1.0; }
  if (axis.log) {
    // Why: a single value (or a very narrow range) still needs a visible span.
    double llo = std::log10(lo), lhi = std::log10(hi);
    if (lhi - llo < 0.3) { llo -= 0.15; lhi += 0.15; }
    const double pad = 0.06 * (lhi - llo);
    axis.lo = std::pow(10.0, llo - pad);
    axis.hi = std::pow(10.0, lhi + pad);
  } else {
    if (hi - lo < 1e-12) { lo -= 0.5; hi += 0.5; }
    const double pad = 0.06 * (hi - lo);
    axis.lo = lo - pad;
    axis.hi = hi + pad;
  }
}

std::string tick_label(double v) {
  char buf[32];
  if (v != 0.0 && (std::fabs(v) >= 1e5 || std::fabs(v) < 1e-3)) {
    std::snprintf(buf, sizeof buf, "%.0e", v);
  } else {
    std::snprintf(buf, sizeof buf, "%g", v);
  }
  return buf;
}

std::vector<double> ticks(const Axis& axis) {
  std::vector<double> out;
  if (axis.log) {
    const int first = static_cast<int>(std::floor(std::log10(axis.lo)));
    const int last = static_cast<int>(std::ceil(std::log10(axis.hi)));
    const double decades = std::log10(axis.hi / axis.lo);
    // Why: a narrow log range needs intermediate ticks to be readable at all.
    const std::vector<double> mantissas =
        decades < 1.0 ? std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9}
                      : (last - first <= 3 ? std::vector<double>{1, 2, 5} : std::vector<double>{1});
    for (int e = first; e <= last; ++e) {
      for (double m : mantissas) {
        const double v = m * std::pow(10.0, e);
        if (v >= axis.lo && v <= axis.hi) out.push_back(v);
      }
    }
  } else {
    const double span = axis.hi - axis.lo;
    const double raw = span / 6.0;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (double m : {1.0, 2.0, 5.0, 10.0}) {
      if (m * mag >= raw) { step = m * mag; break; }
    }
    for (double v = std::ceil(axis.lo / step) * step; v <= axis.hi; v += step) out.push_back(v);
  }
  return out;
}

void text(OIIO::ImageBuf& image, int x, int y, const std::string& s, int size,
          OIIO::ImageBufAlgo::TextAlignX ax = OIIO::ImageBufAlgo::TextAlignX::Left,
          OIIO::ImageBufAlgo::TextAlignY ay = OIIO::ImageBufAlgo::TextAlignY::Baseline,
          std::array<float, 3> colour = {0.f, 0.f, 0.f}) {
  if (!ibuf::render_text(image, x, y, s, size, kFont, colour, ax, ay)) {
    throw std::runtime_error("plot: cannot render text with font " + std::string(kFont) + ": " +
                             image.geterror());
  }
}

}  // namespace

std::array<float, 3> palette_colour(int index) {
  static const std::array<std::array<float, 3>, 10> colours{{{0.12f, 0.47f, 0.71f},
                                                             {1.00f, 0.50f, 0.05f},
                                                             {0.17f, 0.63f, 0.17f},
                                                             {0.84f, 0.15f, 0.16f},
                                                             {0.58f, 0.40f, 0.74f},
                                                             {0.55f, 0.34f, 0.29f},
                                                             {0.89f, 0.47f, 0.76f},
                                                             {0.50f, 0.50f, 0.50f},
                                                             {0.74f, 0.74f, 0.13f},
                                                             {0.09f, 0.75f, 0.81f}}};
  return colours[static_cast<std::size_t>(index) % colours.size()];
}

void write_plot_png(const std::string& path, const PlotSpec& spec) {
  using ibuf::TextAlignX;
  using ibuf::TextAlignY;
  OIIO::ImageSpec image_spec(spec.width, spec.height, 3, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf image(image_spec);
  ibuf::fill(image, {1.0f, 1.0f, 1.0f});

  const int left = 90, right = 230, top = 70, bottom = 70;
  Axis ax, ay;
  ax.log = spec.log_x;
  ay.log = spec.log_y;
  std::vector<double> xs, ys;
  for (const PlotSeries& s : spec.series) {
    xs.insert(xs.end(), s.x.begin(), s.x.end());
    ys.insert(ys.end(), s.y.begin(), s.y.end());
  }
  fit_range(ax, xs);
  fit_range(ay, ys);
  ax.pixel_lo = left;
  ax.pixel_hi = spec.width - right;
  ay.pixel_lo = spec.height - bottom;
  ay.pixel_hi = top;

  const std::array<float, 3> grid{0.88f, 0.88f, 0.88f}, black{0.f, 0.f, 0.f};
  for (double v : ticks(ax)) {
    const int px = ax.pixel(v);
    ibuf::render_line(image, px, ay.pixel_hi, px, ay.pixel_lo, grid);
    text(image, px, ay.pixel_lo + 20, tick_label(v), 14, TextAlignX::Center);
  }
  for (double v : ticks(ay)) {
    const int py = ay.pixel(v);
    ibuf::render_line(image, ax.pixel_lo, py, ax.pixel_hi, py, grid);
    text(image, ax.pixel_lo - 6, py, tick_label(v), 14, TextAlignX::Right, TextAlignY::Center);
  }
  ibuf::render_box(image, ax.pixel_lo, ay.pixel_hi, ax.pixel_hi, ay.pixel_lo, black, false);
  text(image, spec.width / 2, 26, spec.title, 18, TextAlignX::Center);
  text(image, (ax.pixel_lo + ax.pixel_hi) / 2, spec.height - 20,
       spec.x_label + (spec.log_x ? " (log)" : ""), 15, TextAlignX::Center);
  text(image, 8, top - 14, spec.y_label + (spec.log_y ? " (log)" : ""), 15);

  auto usable = [&](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) && (!ax.log || x > 0.0) && (!ay.log || y > 0.0);
  };
  int legend_y = top + 10;
  for (const PlotSeries& s : spec.series) {
    bool have_previous = false;
    int px0 = 0, py0 = 0;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!usable(s.x[i], s.y[i])) continue;
      const int px = ax.pixel(s.x[i]), py = ay.pixel(s.y[i]);
      if (s.line && have_previous) ibuf::render_line(image, px0, py0, px, py, s.colour);
      if (s.marker_size > 0) {
        ibuf::render_box(image, px - s.marker_size, py - s.marker_size, px + s.marker_size,
                         py + s.marker_size, s.colour, true);
      }
      if (i < s.labels.size() && !s.labels[i].empty()) {
        text(image, px + s.marker_size + 4, py - s.marker_size - 2, s.labels[i], 13,
             TextAlignX::Left, TextAlignY::Baseline, s.colour);
      }
      px0 = px;
      py0 = py;
      have_previous = true;
    }
    const int lx = spec.width - right + 15;
    ibuf::render_box(image, lx, legend_y - 5, lx + 10, legend_y + 5, s.colour, true);
    text(image, lx + 16, legend_y, s.name, 13, TextAlignX::Left, TextAlignY::Center);
    legend_y += 20;
  }
  if (!image.write(path, OIIO::TypeDesc::UINT8)) {
    throw std::runtime_error("plot: cannot write " + path + ": " + image.geterror());
  }
}

}  // namespace brdfmap::bench
