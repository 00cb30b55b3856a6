#include "image/png_writer.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <thread>

#include "math/errors.h"
#include "math/work_threads.h"

namespace brdfmap::image_detail {

namespace {

/// Filtered bytes per band (see the file comment). Why 64 KiB: a 512-pixel preview makes 13
/// bands, enough for two threads to finish together although the rows through the sphere's
/// middle cost more than those above and below it, and a band's bytes stay in the cache
/// between filtering and deflating; each band costs a sync flush (5 bytes) and the start of a
/// new deflate block.
constexpr std::size_t kBandBytes = 64 * 1024;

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

/// One band's share of the zlib stream: its raw deflate bytes and the Adler-32 of its input.
struct DeflatedBand {
  std::vector<unsigned char> bytes;
  uLong adler = 0;
  std::size_t input_size = 0;
};

/// A raw deflate stream (no zlib header or trailer) reset for every band of one thread.
class BandDeflater {
 public:
  BandDeflater() {
    if (deflateInit2(&stream_, Z_BEST_SPEED, Z_DEFLATED, -15, 8, Z_RLE) != Z_OK) {
      throw std::runtime_error("PNG encoding: zlib deflateInit2 failed");
    }
  }
  ~BandDeflater() { deflateEnd(&stream_); }
  BandDeflater(const BandDeflater&) = delete;
  BandDeflater& operator=(const BandDeflater&) = delete;

  /// Deflates `size` bytes into `band.bytes`, ending with a sync flush (the stream goes on in
  /// the next band) or, for the last band, with the stream's final block.
  void deflate_band(const unsigned char* input, std::size_t size, bool last, DeflatedBand& band) {
    if (deflateReset(&stream_) != Z_OK) throw std::runtime_error("PNG encoding: zlib reset failed");
    const int flush = last ? Z_FINISH : Z_SYNC_FLUSH;
    // deflateBound covers Z_FINISH in one call; the sync flush adds an empty stored block.
    band.bytes.resize(deflateBound(&stream_, static_cast<uLong>(size)) + 16);
    stream_.next_in = const_cast<Bytef*>(input);
    stream_.avail_in = static_cast<uInt>(size);
    std::size_t used = 0;
    for (;;) {
      stream_.next_out = band.bytes.data() + used;
      stream_.avail_out = static_cast<uInt>(band.bytes.size() - used);
      const int status = deflate(&stream_, flush);
      used = band.bytes.size() - stream_.avail_out;
      if (status == Z_STREAM_ERROR) throw std::runtime_error("PNG encoding: zlib deflate failed");
      const bool done = last ? status == Z_STREAM_END : stream_.avail_out != 0;
      if (done) break;
      // Why a loop at all: the bound is not promised for a sync flush; grow and go on.
      band.bytes.resize(band.bytes.size() + 4096);
    }
    band.bytes.resize(used);
    band.adler = adler32(adler32(0L, Z_NULL, 0), input, static_cast<uInt>(size));
    band.input_size = size;
  }

 private:
  z_stream stream_{};
};

/// Filters row `row` of `width` pixels from `source` into `out` (1 + 3 * width bytes).
void filter_sub(const unsigned char* source, std::size_t row_bytes, unsigned char* out) {
  out[0] = 1;  // filter type Sub
  for (std::size_t i = 0; i < 3 && i < row_bytes; ++i) out[1 + i] = source[i];
  for (std::size_t i = 3; i < row_bytes; ++i) {
    out[1 + i] = static_cast<unsigned char>(source[i] - source[i - 3]);
  }
}

/// The bands of the image, deflated on `thread_count` threads.
std::vector<DeflatedBand> deflate_bands(int width, int height, const PngRowSource& rows,
                                        int thread_count) {
  const std::size_t row_bytes = 3 * static_cast<std::size_t>(width);
  const int band_rows = png_band_rows(width);
  const int band_count = (height + band_rows - 1) / band_rows;
  std::vector<DeflatedBand> bands(static_cast<std::size_t>(band_count));
  std::atomic<int> next_band{0};
  std::atomic<bool> stop{false};
  run_on_threads(std::clamp(thread_count, 1, band_count), stop, [&](const std::atomic<bool>& stopped) {
    BandDeflater deflater;
    std::vector<unsigned char> source(row_bytes);
    std::vector<unsigned char> filtered((1 + row_bytes) * static_cast<std::size_t>(band_rows));
    for (;;) {
      if (stopped.load()) return;
      const int band = next_band.fetch_add(1);
      if (band >= band_count) return;
      const int first = band * band_rows;
      const int end = std::min(height, first + band_rows);
      for (int row = first; row < end; ++row) {
        rows(row, source.data());
        filter_sub(source.data(), row_bytes,
                   filtered.data() + static_cast<std::size_t>(row - first) * (1 + row_bytes));
      }
      deflater.deflate_band(filtered.data(), static_cast<std::size_t>(end - first) * (1 + row_bytes),
                            band + 1 == band_count, bands[static_cast<std::size_t>(band)]);
    }
  });
  return bands;
}

}  // namespace

int png_band_rows(int width) {
  const std::size_t filtered_row = 1 + 3 * static_cast<std::size_t>(std::max(width, 1));
  return static_cast<int>(std::max<std::size_t>(1, kBandBytes / filtered_row));
}

std::vector<unsigned char> encode_png_rgb8(int width, int height, const PngRowSource& rows,
                                           int threads) {
  // Why 65535: PNG allows 2^31 - 1, but no image of brdfmap comes near it and the bound keeps
  // every size product below overflow.
  if (width < 1 || height < 1 || width > 65535 || height > 65535) {
    throw InvalidArgument("PNG encoding: expected a size in 1..65535, got " +
                          std::to_string(width) + " x " + std::to_string(height));
  }
  if (threads < 0 || threads > 256) {
    throw InvalidArgument("PNG encoding: expected 0..256 threads, got " + std::to_string(threads));
  }
  if (threads == 0) threads = static_cast<int>(std::thread::hardware_concurrency());
  const std::vector<DeflatedBand> bands = deflate_bands(width, height, rows, threads);

  std::size_t deflated = 0;
  for (const DeflatedBand& band : bands) deflated += band.bytes.size();
  std::vector<unsigned char> out;
  out.reserve(deflated + 128);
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

  chunk = open_chunk(out, "IDAT");
  // zlib header: deflate with a 32 KiB window, fastest level (0x78 0x01, a multiple of 31).
  out.insert(out.end(), {0x78, 0x01});
  uLong adler = adler32(0L, Z_NULL, 0);
  for (const DeflatedBand& band : bands) {
    out.insert(out.end(), band.bytes.begin(), band.bytes.end());
    adler = adler32_combine(adler, band.adler, static_cast<z_off_t>(band.input_size));
  }
  append_u32(out, static_cast<std::uint32_t>(adler));
  close_chunk(out, chunk);
  close_chunk(out, open_chunk(out, "IEND"));
  return out;
}

std::vector<unsigned char> encode_png_rgb8(const unsigned char* pixels, int width, int height,
                                           int threads) {
  const std::size_t row_bytes = 3 * static_cast<std::size_t>(std::max(width, 0));
  return encode_png_rgb8(
      width, height,
      [pixels, row_bytes](int row, unsigned char* out) {
        std::copy_n(pixels + static_cast<std::size_t>(row) * row_bytes, row_bytes, out);
      },
      threads);
}

}  // namespace brdfmap::image_detail
