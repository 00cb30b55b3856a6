#include "image/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "image/oiio_output.h"
#include "math/errors.h"

namespace brdfmap {

void PngOptions::validate() const {
  if (!std::isfinite(exposure_ev) || std::fabs(exposure_ev) > 64.0) {
    throw InvalidArgument("png option exposure_ev: expected a finite value in [-64, 64]");
  }
  if (checker_size < 1) {
    throw InvalidArgument("png option checker_size: expected >= 1, got " +
                          std::to_string(checker_size));
  }
}

namespace {

/// tone_map_to_srgb8 with the exposure already turned into a scale (render_to_display calls it
/// three times per pixel with one exposure).
unsigned char scaled_to_srgb8(double linear, double scale) {
  double v = linear * scale;
  // Display range: negative light does not exist and values above white saturate.
  v = std::clamp(std::isfinite(v) ? v : 0.0, 0.0, 1.0);
  const double encoded = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  return static_cast<unsigned char>(std::lround(std::clamp(encoded, 0.0, 1.0) * 255.0));
}

}  // namespace

unsigned char tone_map_to_srgb8(double linear, double exposure_ev) {
  return scaled_to_srgb8(linear, std::exp2(exposure_ev));
}

namespace image_detail {

std::vector<unsigned char> encode_buffer(const OIIO::ImageBuf& buffer,
                                         const std::string& format_extension,
                                         OIIO::TypeDesc pixel_type) {
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  const std::string name = "memory." + format_extension;
  auto output = OIIO::ImageOutput::create(name, &proxy);
  if (!output) {
    throw std::runtime_error("cannot create a " + format_extension +
                             " writer: " + OIIO::geterror());
  }
  OIIO::ImageSpec spec = buffer.spec();
  spec.set_format(pixel_type);
  if (format_extension == "exr") spec.attribute("compression", "zip");
  // No capture date: OpenImageIO's EXR writer stamps the current time (capDate) unless
  // DateTime is set, so the same image encoded a second later gave other bytes (and another
  // ETag); an empty DateTime writes none.
  spec.attribute("DateTime", "");
  // Why level 1: at OpenImageIO's default (6) zlib took longer than the render of a 512^2
  // preview; level 1 is several times faster for a file a little larger (bench_preview). Plots
  // are served interactively too and take the same level.
  if (format_extension == "png") spec.attribute("png:compressionLevel", 1);
  // The proxy is passed again through the spec so every plugin version picks it up.
  OIIO::Filesystem::IOProxy* proxy_pointer = &proxy;
  spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy_pointer);
  if (!output->open(name, spec) || !buffer.write(output.get()) || !output->close()) {
    throw std::runtime_error("cannot encode " + format_extension + ": " + output->geterror());
  }
  return bytes;
}

OIIO::ImageBuf render_to_display(const RenderImage& image, const PngOptions& options) {
  options.validate();
  OIIO::ImageBuf buffer(OIIO::ImageSpec(image.size, image.size, 3, OIIO::TypeDesc::FLOAT));
  std::vector<float> pixels(3 * static_cast<std::size_t>(image.size) * image.size);
  const double scale = std::exp2(options.exposure_ev);
  for (int row = 0; row < image.size; ++row) {
    for (int column = 0; column < image.size; ++column) {
      const std::size_t i = image.index(row, column);
      float* out = &pixels[3 * i];
      if (!image.on_sphere[i]) {
        std::fill(out, out + 3, kPngBackground / 255.0f);
      } else if (image.hole[i]) {
        const bool magenta = hole_checker_is_magenta(row, column, options.checker_size);
        out[0] = magenta ? 1.0f : 0.0f;
        out[1] = 0.0f;
        out[2] = magenta ? 1.0f : 0.0f;
      } else {
        for (int c = 0; c < 3; ++c) {
          out[c] = scaled_to_srgb8(image.rgb[3 * i + c], scale) / 255.0f;
        }
      }
    }
  }
  buffer.set_pixels(buffer.roi(), OIIO::TypeDesc::FLOAT, pixels.data());
  return buffer;
}

}  // namespace image_detail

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
  std::string extension = OIIO::Filesystem::extension(path, false);
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return extension;
}

}  // namespace

std::vector<unsigned char> encode_png(const RenderImage& image, const PngOptions& options) {
  check_render(image);
  return image_detail::encode_buffer(image_detail::render_to_display(image, options), "png",
                                     OIIO::TypeDesc::UINT8);
}

std::vector<unsigned char> encode_exr(const RenderImage& image) {
  check_render(image);
  OIIO::ImageSpec spec(image.size, image.size, 5, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"R", "G", "B", "A", "hole"};
  spec.alpha_channel = 3;
  OIIO::ImageBuf buffer(spec);
  std::vector<float> pixels(5 * static_cast<std::size_t>(image.size) * image.size);
  for (std::size_t i = 0; i < image.on_sphere.size(); ++i) {
    for (int c = 0; c < 3; ++c) pixels[5 * i + c] = image.rgb[3 * i + c];
    pixels[5 * i + 3] = image.on_sphere[i] ? 1.0f : 0.0f;
    pixels[5 * i + 4] = image.hole[i] ? 1.0f : 0.0f;
  }
  buffer.set_pixels(buffer.roi(), OIIO::TypeDesc::FLOAT, pixels.data());
  return image_detail::encode_buffer(buffer, "exr", OIIO::TypeDesc::FLOAT);
}

void write_bytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out)
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error(path + ": cannot write the file");
}

void write_png(const std::string& path, const RenderImage& image, const PngOptions& options) {
  write_bytes(path, encode_png(image, options));
}

void write_exr(const std::string& path, const RenderImage& image) {
  write_bytes(path, encode_exr(image));
}

void write_render(const std::string& path, const RenderImage& image, const PngOptions& options) {
  const std::string extension = lower_extension(path);
  if (extension == "png") {
    write_png(path, image, options);
  } else if (extension == "exr") {
    write_exr(path, image);
  } else {
    throw InvalidArgument(path + ": expected an output file ending in .png or .exr");
  }
}

LatLongImage read_environment_map(const std::string& path) {
  auto input = OIIO::ImageInput::open(path);
  if (!input) {
    throw std::runtime_error(path + ": cannot read the environment map: " + OIIO::geterror());
  }
  const OIIO::ImageSpec& spec = input->spec();
  if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1 || spec.depth != 1) {
    throw FormatError(path + ": expected a 2-D image with at least one channel, got " +
                      std::to_string(spec.width) + " x " + std::to_string(spec.height) + " x " +
                      std::to_string(spec.nchannels) + " channels");
  }
  const int channels = std::min(spec.nchannels, 3);
  std::vector<float> data(static_cast<std::size_t>(spec.width) * spec.height * channels);
  if (!input->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, data.data())) {
    throw std::runtime_error(path + ": cannot read the pixels: " + input->geterror());
  }
  LatLongImage map;
  map.width = spec.width;
  map.height = spec.height;
  map.rgb.resize(3 * static_cast<std::size_t>(spec.width) * spec.height);
  const std::size_t pixel_count = map.rgb.size() / 3;
  for (std::size_t i = 0; i < pixel_count; ++i) {
    for (int c = 0; c < 3; ++c) {
      // Fewer than three channels: the image is grey, every channel repeats the first.
      map.rgb[3 * i + c] = data[i * channels + (channels == 3 ? c : 0)];
    }
  }
  return map;
}

}  // namespace brdfmap
