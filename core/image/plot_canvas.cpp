#include "image/plot_canvas.h"

#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "image/oiio_output.h"
#include "image/png_writer.h"

namespace brdfmap::image_detail {

Canvas::Canvas(int width, int height, const Colour& background, std::string font)
    : width_(width),
      height_(height),
      font_(std::move(font)),
      buffer_(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT)) {
  OIIO::ImageBufAlgo::fill(buffer_, background);
  // Fail early and clearly: render_text's default font does not load on minimal installs.
  if (!OIIO::ImageBufAlgo::text_size("Ag", 12, font_).defined()) {
    throw std::runtime_error("plot font '" + font_ +
                             "' cannot be loaded (install fonts-dejavu-core)");
  }
}

void Canvas::fill_rect(int x0, int y0, int x1, int y1, const Colour& colour) {
  x0 = std::max(x0, 0), y0 = std::max(y0, 0);
  x1 = std::min(x1, width_), y1 = std::min(y1, height_);
  if (x0 >= x1 || y0 >= y1) return;
  OIIO::ImageBufAlgo::fill(buffer_, colour, OIIO::ROI(x0, x1, y0, y1, 0, 1, 0, 3));
}

void Canvas::box(int x0, int y0, int x1, int y1, const Colour& colour) {
  OIIO::ImageBufAlgo::render_box(buffer_, x0, y0, x1, y1, colour, false);
}

void Canvas::line(int x0, int y0, int x1, int y1, const Colour& colour, int thickness) {
  thickness = std::clamp(thickness, 1, 3);
  // Thick lines are parallel 1-pixel lines offset across the dominant direction.
  const bool steep = std::abs(y1 - y0) > std::abs(x1 - x0);
  for (int offset = 0; offset < thickness; ++offset) {
    const int dx = steep ? offset - thickness / 2 : 0;
    const int dy = steep ? 0 : offset - thickness / 2;
    OIIO::ImageBufAlgo::render_line(buffer_, x0 + dx, y0 + dy, x1 + dx, y1 + dy, colour);
  }
}

void Canvas::text(int x, int y, const std::string& text, int font_size, const Colour& colour,
                  Align align_x, Align align_y) {
  const OIIO::ImageBufAlgo::TextAlignX ax =
      align_x == Align::start    ? OIIO::ImageBufAlgo::TextAlignX::Left
      : align_x == Align::centre ? OIIO::ImageBufAlgo::TextAlignX::Center
                                 : OIIO::ImageBufAlgo::TextAlignX::Right;
  const OIIO::ImageBufAlgo::TextAlignY ay =
      align_y == Align::start    ? OIIO::ImageBufAlgo::TextAlignY::Top
      : align_y == Align::centre ? OIIO::ImageBufAlgo::TextAlignY::Center
                                 : OIIO::ImageBufAlgo::TextAlignY::Bottom;
  if (!OIIO::ImageBufAlgo::render_text(buffer_, x, y, text, font_size, font_, colour, ax, ay)) {
    throw std::runtime_error("cannot draw plot text '" + text + "': " + buffer_.geterror());
  }
}

void Canvas::paste(const OIIO::ImageBuf& image, int x, int y) {
  OIIO::ImageBufAlgo::paste(buffer_, x, y, 0, 0, image);
}

void Canvas::set_pixel(int x, int y, const Colour& colour) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
  buffer_.setpixel(x, y, colour.data(), 3);
}

std::vector<unsigned char> Canvas::encode_png() const {
  std::vector<unsigned char> pixels(3 * static_cast<std::size_t>(width_) * height_);
  if (!buffer_.get_pixels(buffer_.roi(), OIIO::TypeDesc::UINT8, pixels.data())) {
    throw std::runtime_error("cannot read the plot's pixels: " + buffer_.geterror());
  }
  return encode_png_rgb8(pixels.data(), width_, height_);
}

std::vector<double> nice_ticks(double low, double high, int target, double fixed_step) {
  std::vector<double> ticks;
  if (!(high > low)) return {low};
  double step = fixed_step;
  if (step <= 0.0) {
    const double raw = (high - low) / std::max(target, 1);
    const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    step = 10.0 * magnitude;
    for (const double m : {1.0, 2.0, 2.5, 5.0}) {
      if (m * magnitude >= raw) {
        step = m * magnitude;
        break;
      }
    }
  }
  // The small slack keeps end points that rounding puts a hair outside the range.
  const double slack = 1e-9 * (high - low);
  for (double t = std::ceil((low - slack) / step) * step; t <= high + slack; t += step) {
    ticks.push_back(std::fabs(t) < slack ? 0.0 : t);
  }
  return ticks;
}

std::string tick_label(double value) {
  char text[32];
  const double magnitude = std::fabs(value);
  if (magnitude != 0.0 && (magnitude < 1e-2 || magnitude >= 1e5)) {
    std::snprintf(text, sizeof text, "%.0e", value);
  } else {
    std::snprintf(text, sizeof text, "%.3g", value);
  }
  return text;
}

Colour colour_map(double t) {
  // Control points sampled from the viridis colour map (van der Walt and Smith, matplotlib).
  static const Colour kStops[] = {
      {0.267f, 0.005f, 0.329f}, {0.283f, 0.141f, 0.458f}, {0.254f, 0.265f, 0.530f},
      {0.207f, 0.372f, 0.553f}, {0.164f, 0.471f, 0.558f}, {0.128f, 0.567f, 0.551f},
      {0.135f, 0.659f, 0.518f}, {0.267f, 0.749f, 0.441f}, {0.478f, 0.821f, 0.318f},
      {0.741f, 0.873f, 0.150f}, {0.993f, 0.906f, 0.144f}};
  constexpr int kLast = static_cast<int>(sizeof kStops / sizeof kStops[0]) - 1;
  // Out-of-range and NaN inputs saturate at the ends of the scale.
  const double clamped = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  const double position = clamped * kLast;
  const int i = std::min(static_cast<int>(position), kLast - 1);
  const float w = static_cast<float>(position - i);
  Colour c;
  for (int k = 0; k < 3; ++k) c[k] = (1.0f - w) * kStops[i][k] + w * kStops[i + 1][k];
  return c;
}

Colour series_colour(int i) {
  static const Colour kSeries[] = {{0.12f, 0.47f, 0.71f}, {0.84f, 0.15f, 0.16f},
                                   {0.17f, 0.63f, 0.17f}, {0.58f, 0.40f, 0.74f},
                                   {1.00f, 0.50f, 0.05f}, {0.55f, 0.34f, 0.29f}};
  return kSeries[static_cast<std::size_t>(i) % (sizeof kSeries / sizeof kSeries[0])];
}

}  // namespace brdfmap::image_detail
