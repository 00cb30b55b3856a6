// Image files of brdfmap: sphere renders to PNG and EXR (to a file or to memory, for HTTP
// responses) and lat-long environment maps from EXR / HDR. This target (brdfmap_image) is the
// only code that links OpenImageIO; the numerical core never sees an image library.
//
// PNG (8-bit sRGB, 3 channels, opaque):
//   * on-sphere pixel: v = linear * 2^exposure_ev, clamped to [0, 1], then the sRGB transfer
//     curve (12.92 v below 0.0031308, else 1.055 v^(1/2.4) - 0.055), rounded to 8 bits;
//   * HOLE pixel (no data for a lit direction, sphere_renderer.h): a checkerboard of magenta
//     (255, 0, 255) and black (0, 0, 0) squares of `checker_size` pixels, aligned to the image
//     origin (square (i, j) = (column / checker_size, row / checker_size) is magenta when
//     i + j is even). Magenta never occurs in a grey or naturally tinted render;
//   * off-sphere pixel: the constant background grey (40, 40, 40).
// EXR (32-bit float, ZIP compression, 5 channels in this order):
//   R, G, B  linear radiance as rendered (0 at holes and off the sphere),
//   A        coverage: 1 on the sphere, 0 off it (ImageSpec alpha channel),
//   hole     1 at holes, 0 elsewhere.
// Errors: an output or input that cannot be opened, read or written throws std::runtime_error
// naming the file and OpenImageIO's message; an unknown extension throws InvalidArgument; an
// environment map with an unusable layout throws FormatError.
#pragma once

#include <string>
#include <vector>

#include "render/environment_lights.h"
#include "render/sphere_renderer.h"

namespace brdfmap {

/// Tone mapping and hole drawing of PNG output (see the file comment).
struct PngOptions {
  double exposure_ev = 0.0;  ///< exposure in stops: linear values are scaled by 2^exposure_ev
  int checker_size = 8;      ///< side of the hole checkerboard squares, pixels (>= 1)

  /// Throws InvalidArgument when exposure_ev is not finite or outside [-64, 64], or
  /// checker_size < 1.
  void validate() const;
};

/// Background grey of off-sphere PNG pixels (8-bit sRGB value, all three channels).
constexpr unsigned char kPngBackground = 40;

/// The display value (8-bit sRGB code) of one linear value after exposure (see above).
unsigned char tone_map_to_srgb8(double linear, double exposure_ev);

/// True when pixel (row, column) of a hole lies on a magenta square of the checkerboard.
inline bool hole_checker_is_magenta(int row, int column, int checker_size) {
  return ((row / checker_size) + (column / checker_size)) % 2 == 0;
}

/// PNG bytes of a render, converted to display codes and deflated on `threads` threads (0 = all
/// cores; the bytes are the same for every thread count).
std::vector<unsigned char> encode_png(const RenderImage& image, const PngOptions& options = {},
                                      int threads = 1);
/// A render and its PNG bytes (render_sphere_png).
struct RenderedPng {
  RenderImage image;
  std::vector<unsigned char> png;
};

/// render_sphere() and encode_png() at once: the encoder's `encode_threads` threads (0 = all
/// cores) convert and deflate each band of rows as soon as the render has shaded its rows, so
/// with a free core the encoding hides behind the render instead of following it (the service
/// renders a preview on one thread). The same image and the same PNG bytes as the two calls
/// one after the other. Throws what render_sphere() and encode_png() throw (a cancelled render
/// stops the encoder too).
RenderedPng render_sphere_png(const BrdfFunction& brdf, const std::vector<DirectionalLight>& lights,
                              const RenderOptions& options, const PngOptions& png_options,
                              int encode_threads);

/// EXR bytes of a render.
std::vector<unsigned char> encode_exr(const RenderImage& image);
/// Writes a render as PNG (encode_png on `threads` threads).
void write_png(const std::string& path, const RenderImage& image, const PngOptions& options = {},
               int threads = 1);
/// Writes a render as EXR.
void write_exr(const std::string& path, const RenderImage& image);
/// Writes PNG or EXR chosen by the extension of `path` (".png" / ".exr", any case);
/// InvalidArgument for any other extension. `threads` as for encode_png (PNG only).
void write_render(const std::string& path, const RenderImage& image, const PngOptions& options = {},
                  int threads = 1);

/// Writes `bytes` to `path` (binary); std::runtime_error naming the file on failure.
void write_bytes(const std::string& path, const std::vector<unsigned char>& bytes);

/// Reads a lat-long environment map (any format OpenImageIO reads; EXR and Radiance HDR are
/// the intended ones) as linear float RGB, first subimage. 1- or 2-channel images are taken as
/// grey (first channel); with 3 or more channels the first three are R, G, B. Values are used
/// as stored (no colour-space conversion: EXR and HDR are linear). Throws std::runtime_error
/// when the file cannot be read, FormatError when it has no pixels.
LatLongImage read_environment_map(const std::string& path);

}  // namespace brdfmap
