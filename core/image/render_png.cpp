// render_sphere_png (image_io.h): the render on the caller's thread(s), the PNG encoder on its
// own, each band of rows encoded once the render reports its rows done (RenderOptions::row_done).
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

/// Which rows of the render are done, for the encoder's threads to wait on.
class RowGate {
 public:
  explicit RowGate(int rows) : done_(static_cast<std::size_t>(rows), 0) {}

  void open(int row) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_[static_cast<std::size_t>(row)] = 1;
    }
    changed_.notify_all();
  }

  /// The render stopped (failed or cancelled): every waiter gives up.
  void abandon() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      abandoned_ = true;
    }
    changed_.notify_all();
  }

  /// Returns once `row` is done; throws Cancelled when the render was abandoned first.
  void wait(int row) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return abandoned_ || done_[static_cast<std::size_t>(row)] != 0; });
    if (done_[static_cast<std::size_t>(row)] == 0) {
      throw Cancelled("PNG encoding: the render stopped before row " + std::to_string(row));
    }
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<char> done_;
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
  RowGate gate(options.size);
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
            gate.wait(row);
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
