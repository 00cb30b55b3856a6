// render_sphere_png (image_io.h): the render on the caller's thread(s), the PNG encoder on its
// own, each band of rows encoded once the render reports its rows done (RenderOptions::row_done).
#include <algorithm>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "image/display_pixels.h"
#include "image/image_io.h"
#include "image/png_writer.h"
#include "math/errors.h"

namespace brdfmap {

namespace {

/// How far the render has come, for the encoder's threads to wait on: the rows done so far
/// from the top without a gap. A waiter waits for a whole band of rows, and the render wakes
/// waiters only when that prefix completes a band: waking them row by row (a sleep and a wake
/// per row and thread) cost more CPU than the encoding it let run early.
class RowGate {
 public:
  RowGate(int rows, int band_rows)
      : done_(static_cast<std::size_t>(rows), 0), rows_(rows), band_rows_(band_rows) {}

  void open(int row) {
    bool band_completed = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_[static_cast<std::size_t>(row)] = 1;
      const int before = prefix_;
      while (prefix_ < rows_ && done_[static_cast<std::size_t>(prefix_)] != 0) ++prefix_;
      band_completed =
          prefix_ != before && (prefix_ == rows_ || before / band_rows_ != prefix_ / band_rows_);
    }
    if (band_completed) changed_.notify_all();
  }

  /// The render stopped (failed or cancelled): every waiter gives up.
  void abandon() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      abandoned_ = true;
    }
    changed_.notify_all();
  }

  /// Returns once every row of the band of `row` is done; throws Cancelled when the render was
  /// abandoned first.
  void wait_for_band_of(int row) {
    const int end = std::min(rows_, (row / band_rows_ + 1) * band_rows_);
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return abandoned_ || prefix_ >= end; });
    if (prefix_ < end) {
      throw Cancelled("PNG encoding: the render stopped before row " + std::to_string(row));
    }
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<char> done_;
  const int rows_, band_rows_;
  int prefix_ = 0;  ///< rows 0 .. prefix_ - 1 are done
  bool abandoned_ = false;
};

}  // namespace

RenderedPng render_sphere_png(const BrdfFunction& brdf, const std::vector<DirectionalLight>& lights,
                              const RenderOptions& options, const PngOptions& png_options,
                              int encode_threads) {
  options.validate();
  png_options.validate();
  if (encode_threads < 0 || encode_threads > 256) {
    throw InvalidArgument("PNG encoding: expected 0..256 threads, got " +
                          std::to_string(encode_threads));
  }
  RenderedPng result;
  RowGate gate(options.size, image_detail::png_band_rows(options.size));
  RenderOptions render = options;
  render.row_done = [&gate, &options](int row) {
    if (options.row_done) options.row_done(row);
    gate.open(row);
  };
  std::exception_ptr encode_failure;
  std::thread encoder([&] {
    try {
      result.png = image_detail::encode_png_rgb8(
          options.size, options.size,
          [&](int row, unsigned char* out) {
            gate.wait_for_band_of(row);
            // The row's pixels were written before the gate opened (under its mutex).
            image_detail::render_row_to_srgb8(result.image, png_options, row, out);
          },
          encode_threads);
    } catch (...) {
      encode_failure = std::current_exception();
    }
  });
  try {
    render_sphere_into(brdf, lights, render, result.image);
  } catch (...) {
    gate.abandon();
    encoder.join();
    throw;
  }
  encoder.join();
  if (encode_failure) std::rethrow_exception(encode_failure);
  return result;
}

}  // namespace brdfmap
