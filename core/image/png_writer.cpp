#include "image/png_writer.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "math/errors.h"

namespace brdfmap::image_detail {

namespace {

void append_u32(std::vector<unsigned char>& out, std::uint32_t value) {
  for (int shift = 24; shift >= 0; shift -= 8) {
    out.push_back(static_cast<unsigned char>((value >> shift) & 0xffu));
  }
}

/// Writes the 4-byte big-endian length at `length_at` and appends the CRC of the chunk's type
/// and data (everything after the length field).
void close_chunk(std::vector<unsigned char>& out, std::size_t length_at) {
  const std::size_t data_length = out.size() - length_at - 8;
  for (int b = 0; b < 4; ++b) {
    out[length_at + b] = static_cast<unsigned char>((data_length >> (24 - 8 * b)) & 0xffu);
  }
  const unsigned char* type_and_data = out.data() + length_at + 4;
  const uLong crc = crc32(crc32(0L, Z_NULL, 0), type_and_data, static_cast<uInt>(data_length + 4));
  append_u32(out, static_cast<std::uint32_t>(crc));
}

/// Starts a chunk of type `type`: a length placeholder and the type; returns the length's offset.
std::size_t open_chunk(std::vector<unsigned char>& out, const char* type) {
  const std::size_t length_at = out.size();
  append_u32(out, 0);
  out.insert(out.end(), type, type + 4);
  return length_at;
}

/// Deflates `input` into `out` (growing it), with `flush` Z_NO_FLUSH or Z_FINISH.
void deflate_into(z_stream& stream, const unsigned char* input, std::size_t size, int flush,
                  std::vector<unsigned char>& out) {
  stream.next_in = const_cast<Bytef*>(input);
  stream.avail_in = static_cast<uInt>(size);
  int status = Z_OK;
  do {
    // Room for at least a row's worth of output each round.
    const std::size_t room = std::max<std::size_t>(size + 64, 1 << 14);
    const std::size_t used = out.size();
    out.resize(used + room);
    stream.next_out = out.data() + used;
    stream.avail_out = static_cast<uInt>(room);
    status = deflate(&stream, flush);
    out.resize(used + (room - stream.avail_out));
    if (status == Z_STREAM_ERROR) throw std::runtime_error("PNG encoding: zlib deflate failed");
  } while (stream.avail_out == 0 || (flush == Z_FINISH && status != Z_STREAM_END));
}

}  // namespace

std::vector<unsigned char> encode_png_rgb8(const unsigned char* pixels, int width, int height) {
  // Why 65535: PNG allows 2^31 - 1, but no image of brdfmap comes near it and the bound keeps
  // every size product below overflow.
  if (width < 1 || height < 1 || width > 65535 || height > 65535) {
    throw InvalidArgument("PNG encoding: expected a size in 1..65535, got " +
                          std::to_string(width) + " x " + std::to_string(height));
  }
  const std::size_t row_bytes = 3 * static_cast<std::size_t>(width);
  std::vector<unsigned char> out;
  // A preview compresses to about a tenth of its raw size; start at a quarter.
  out.reserve(64 + row_bytes * static_cast<std::size_t>(height) / 4);
  static constexpr std::array<unsigned char, 8> kSignature{0x89, 'P',  'N',  'G',
                                                           '\r', '\n', 0x1a, '\n'};
  out.insert(out.end(), kSignature.begin(), kSignature.end());

  std::size_t chunk = open_chunk(out, "IHDR");
  append_u32(out, static_cast<std::uint32_t>(width));
  append_u32(out, static_cast<std::uint32_t>(height));
  // Bit depth 8, colour type 2 (RGB), compression 0, filter method 0, no interlace.
  out.insert(out.end(), {8, 2, 0, 0, 0});
  close_chunk(out, chunk);
  chunk = open_chunk(out, "sRGB");
  out.push_back(0);  // rendering intent: perceptual
  close_chunk(out, chunk);

  z_stream stream{};
  if (deflateInit2(&stream, Z_BEST_SPEED, Z_DEFLATED, 15, 8, Z_RLE) != Z_OK) {
    throw std::runtime_error("PNG encoding: zlib deflateInit2 failed");
  }
  chunk = open_chunk(out, "IDAT");
  std::vector<unsigned char> row(1 + row_bytes);
  row[0] = 1;  // filter type Sub
  try {
    for (int y = 0; y < height; ++y) {
      const unsigned char* source = pixels + static_cast<std::size_t>(y) * row_bytes;
      for (std::size_t i = 0; i < 3 && i < row_bytes; ++i) row[1 + i] = source[i];
      for (std::size_t i = 3; i < row_bytes; ++i) {
        row[1 + i] = static_cast<unsigned char>(source[i] - source[i - 3]);
      }
      deflate_into(stream, row.data(), row.size(), y + 1 == height ? Z_FINISH : Z_NO_FLUSH, out);
    }
  } catch (...) {
    deflateEnd(&stream);
    throw;
  }
  deflateEnd(&stream);
  close_chunk(out, chunk);
  close_chunk(out, open_chunk(out, "IEND"));
  return out;
}

}  // namespace brdfmap::image_detail
