// image_io.h without OpenImageIO: PNG previews through the band-parallel encoder of png_writer.h,
// file writing, and EXR / environment maps through the image plug-in (image_backend.h).
#include "image/image_io.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "image/display_pixels.h"
#include "image/image_backend.h"
#include "image/png_writer.h"
#include "math/errors.h"

namespace brdfmap {

namespace {

void check_render(const RenderImage& image) {
  const std::size_t pixels = static_cast<std::size_t>(image.size) * image.size;
  if (image.size < 1 || image.rgb.size() != 3 * pixels || image.on_sphere.size() != pixels ||
      image.hole.size() != pixels) {
    throw InvalidArgument("render image: buffers do not match its size " +
                          std::to_string(image.size));
  }
}

std::string lower_extension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  if (!extension.empty()) extension.erase(0, 1);  // the dot
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return extension;
}

}  // namespace

std::vector<unsigned char> encode_png(const RenderImage& image, const PngOptions& options,
                                      int threads) {
  check_render(image);
  options.validate();
  // The rows are converted by the encoder's threads, band by band, just before they are
  // deflated: no image-sized buffer of display codes, and the conversion runs in parallel.
  return image_detail::encode_png_rgb8(
      image.size, image.size,
      [&image, &options](int row, unsigned char* out) {
        image_detail::render_row_to_srgb8(image, options, row, out);
      },
      threads);
}

std::vector<unsigned char> encode_exr(const RenderImage& image) {
  check_render(image);
  return image_detail::image_backend().encode_exr(image);
}

void write_bytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out)
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error(path + ": cannot write the file");
}

void write_png(const std::string& path, const RenderImage& image, const PngOptions& options,
               int threads) {
  write_bytes(path, encode_png(image, options, threads));
}

void write_exr(const std::string& path, const RenderImage& image) {
  write_bytes(path, encode_exr(image));
}

void write_render(const std::string& path, const RenderImage& image, const PngOptions& options,
                  int threads) {
  const std::string extension = lower_extension(path);
  if (extension == "png") {
    write_png(path, image, options, threads);
  } else if (extension == "exr") {
    write_exr(path, image);
  } else {
    throw InvalidArgument(path + ": expected an output file ending in .png or .exr");
  }
}

LatLongImage read_environment_map(const std::string& path) {
  return image_detail::image_backend().read_environment_map(path);
}

}  // namespace brdfmap
