// The OpenImageIO half of image_io.h, inside the image plug-in: EXR encoding, environment map
// reading and the in-memory encoder the plots use.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <stdexcept>

#include "image/display_pixels.h"
#include "image/oiio_output.h"
#include "math/errors.h"

namespace brdfmap::image_detail {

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
  // The proxy is passed again through the spec so every plugin version picks it up.
  OIIO::Filesystem::IOProxy* proxy_pointer = &proxy;
  spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy_pointer);
  if (!output->open(name, spec) || !buffer.write(output.get()) || !output->close()) {
    throw std::runtime_error("cannot encode " + format_extension + ": " + output->geterror());
  }
  return bytes;
}

OIIO::ImageBuf render_to_display(const RenderImage& image, const PngOptions& options) {
  const std::vector<unsigned char> codes = render_to_srgb8(image, options);
  OIIO::ImageBuf buffer(OIIO::ImageSpec(image.size, image.size, 3, OIIO::TypeDesc::FLOAT));
  buffer.set_pixels(buffer.roi(), OIIO::TypeDesc::UINT8, codes.data());
  return buffer;
}

}  // namespace brdfmap::image_detail

namespace brdfmap::oiio {

std::vector<unsigned char> encode_exr(const RenderImage& image) {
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

}  // namespace brdfmap::oiio
