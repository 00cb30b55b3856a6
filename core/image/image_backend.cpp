// The loader of the image plug-in (image_backend.h) and the public image functions that go
// through it.
#include "image/image_backend.h"

#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <system_error>

namespace brdfmap {
namespace image_detail {

namespace {

std::atomic<const ImageBackend*> loaded_backend{nullptr};
std::mutex load_mutex;

/// The plug-in paths to try, in the order of image_backend.h.
std::vector<std::string> candidate_paths() {
  if (const char* named = std::getenv("BRDFMAP_IMAGE_PLUGIN"); named && *named) return {named};
  std::vector<std::string> paths;
  std::error_code error;
  const std::filesystem::path executable = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    paths.push_back(
        (executable.parent_path().parent_path() / "lib" / "brdfmap" / kImageBackendFile).string());
  }
  paths.push_back(BRDFMAP_IMAGE_PLUGIN_BUILD_PATH);
  return paths;
}

/// Opens one candidate; nullptr with `why` filled in when it cannot be used.
const ImageBackend* open_backend(const std::string& path, std::string& why) {
  // RTLD_LOCAL: the plug-in's symbols (and OpenImageIO's) stay out of the global namespace.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* message = dlerror();
    why = message ? message : "dlopen failed";
    return nullptr;
  }
  using Entry = const ImageBackend* (*)();
  const auto entry = reinterpret_cast<Entry>(dlsym(handle, kImageBackendEntry));
  const ImageBackend* backend = entry ? entry() : nullptr;
  if (!backend) {
    why = std::string("no entry point ") + kImageBackendEntry;
  } else if (image_backend_layout() != backend->layout) {
    why = "built for another brdfmap (layout " + std::string(backend->layout) + ", expected " +
          image_backend_layout() + ")";
    backend = nullptr;
  }
  // Why the handle is never closed: a loaded plug-in stays for the process, and one that did not
  // fit is left mapped rather than unloaded under code that may have run its initialisers.
  return backend;
}

}  // namespace

const ImageBackend& image_backend() {
  if (const ImageBackend* backend = loaded_backend.load(std::memory_order_acquire)) return *backend;
  std::lock_guard<std::mutex> lock(load_mutex);
  if (const ImageBackend* backend = loaded_backend.load(std::memory_order_acquire)) return *backend;
  std::string tried;
  for (const std::string& path : candidate_paths()) {
    std::string why;
    if (const ImageBackend* backend = open_backend(path, why)) {
      loaded_backend.store(backend, std::memory_order_release);
      return *backend;
    }
    // dlopen's own message usually starts with the path already.
    tried += (tried.empty() ? "" : "; ") + (why.find(path) == 0 ? why : path + ": " + why);
  }
  throw std::runtime_error(
      "image support is not available: cannot load the image plug-in " +
      std::string(kImageBackendFile) + " (tried " + tried + "); install it as ../lib/brdfmap/" +
      kImageBackendFile +
      " next to the executable's directory, or name it with BRDFMAP_IMAGE_PLUGIN");
}

bool image_backend_loaded() { return loaded_backend.load(std::memory_order_acquire) != nullptr; }

}  // namespace image_detail

std::vector<unsigned char> plot_distribution_png(const DistributionPlotData& data,
                                                 const PlotStyle& style) {
  return image_detail::image_backend().plot_distribution_png(data, style);
}

std::vector<unsigned char> plot_lines_png(const std::vector<LinePlot>& panels,
                                          const PlotStyle& style) {
  return image_detail::image_backend().plot_lines_png(panels, style);
}

std::vector<LinePlot> distribution_slices(const DistributionPlotData& data,
                                          const std::vector<double>& phi_h_values,
                                          const std::vector<double>& theta_h_values) {
  return image_detail::image_backend().distribution_slices(data, phi_h_values, theta_h_values);
}

std::vector<unsigned char> comparison_sheet_png(const std::vector<ComparisonRow>& rows,
                                                const PngOptions& png, const PlotStyle& style) {
  return image_detail::image_backend().comparison_sheet_png(rows, png, style);
}

}  // namespace brdfmap
