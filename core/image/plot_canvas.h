// Internal to brdfmap_image: a small drawing surface for the plots, built on ImageBufAlgo
// (fill, render_line, render_text, paste). Colours are display values (sRGB codes / 255).
#pragma once

#include <OpenImageIO/imagebuf.h>

#include <array>
#include <string>
#include <vector>

namespace brdfmap::image_detail {

/// Display colour, 3 floats in [0, 1].
using Colour = std::array<float, 3>;

constexpr Colour kWhite{1.0f, 1.0f, 1.0f};
constexpr Colour kBlack{0.0f, 0.0f, 0.0f};
constexpr Colour kGrey{0.55f, 0.55f, 0.55f};

enum class Align { start, centre, end };

/// An RGB float image with drawing helpers. Coordinates are pixels, y down, (0, 0) top left.
class Canvas {
 public:
  /// Throws std::runtime_error when the font cannot be loaded (the message names it).
  Canvas(int width, int height, const Colour& background, std::string font);

  int width() const { return width_; }
  int height() const { return height_; }

  /// Fills the half-open rectangle [x0, x1) x [y0, y1), clipped to the canvas.
  void fill_rect(int x0, int y0, int x1, int y1, const Colour& colour);
  /// Outline of the rectangle with corners (x0, y0) and (x1, y1), inclusive.
  void box(int x0, int y0, int x1, int y1, const Colour& colour);
  /// Line from (x0, y0) to (x1, y1), `thickness` pixels wide (1..3), clipped.
  void line(int x0, int y0, int x1, int y1, const Colour& colour, int thickness = 1);
  /// UTF-8 text; the anchor is (x, y) aligned horizontally by `align_x` and vertically by
  /// `align_y` (start = top).
  void text(int x, int y, const std::string& text, int font_size, const Colour& colour,
            Align align_x = Align::start, Align align_y = Align::start);
  /// Copies `image` (3 channels) with its top-left corner at (x, y).
  void paste(const OIIO::ImageBuf& image, int x, int y);
  /// Writes one pixel, ignoring coordinates off the canvas.
  void set_pixel(int x, int y, const Colour& colour);

  const OIIO::ImageBuf& buffer() const { return buffer_; }
  /// PNG bytes (8-bit).
  std::vector<unsigned char> encode_png() const;

 private:
  int width_;
  int height_;
  std::string font_;
  OIIO::ImageBuf buffer_;
};

/// "Nice" tick values covering [low, high] with about `target` ticks (1, 2, 2.5, 5 x 10^k
/// steps), or the multiples of `fixed_step` when it is > 0.
std::vector<double> nice_ticks(double low, double high, int target, double fixed_step = 0.0);

/// Short label of a tick value ("0.25", "1e-03", "120").
std::string tick_label(double value);

/// Perceptually ordered colour map (viridis-like) of t in [0, 1].
Colour colour_map(double t);

/// Distinct line colours for curve index i.
Colour series_colour(int i);

}  // namespace brdfmap::image_detail
