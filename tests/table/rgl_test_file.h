// A valid little RGL .bsdf file in the database's layout, built in memory field by field so a
// test can spoil one thing: one phi_i, theta_i 0 and 0.5 rad (the second slice the padding of
// the first), ndf = sigma = 1, a constant 3 x 3 vndf, 4 x 4 luminance and rgb 0.5. Shared by
// the RGL reader's tests (tests/table), its fuzz target (tests/fuzz/fuzz_rgl.cpp, which patches
// the file's bytes) and the reader regressions (tests/hostile), whose byte offsets are those of
// this file.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "export/rgl_writer.h"
#include "formats/tensor_file.h"
#include "synth/analytic_brdfs.h"

namespace brdfmap::test {

/// A glossy isotropic GGX (alpha 0.2, rho_d 0.3 / 0.2 / 0.1) written by the RGL writer as a small
/// tensor file (8 theta_i nodes, a 24 x 24 value grid), described "a test GGX": what the CLI and
/// service tests read, convert and fit (the writer's own tests check its values).
inline std::string small_ggx_bsdf() {
  GgxParameters ggx;
  ggx.alpha_x = ggx.alpha_y = 0.2;
  ggx.rho_d = {0.3, 0.2, 0.1};
  RglWriteOptions options;
  options.theta_i_nodes = 8;
  options.grid_nodes = 24;
  return rgl_bytes(AnisotropicGgx(ggx), true, "a test GGX", options);
}

struct RglTestFile {
  std::vector<TensorFieldBytes> fields;

  /// `description` is the file's description field (4 bytes keep every offset as it is).
  explicit RglTestFile(const std::string& description = "test") {
    const auto floats = [](std::size_t n, float v) { return float32_bytes(std::vector<float>(n, v)); };
    fields = {
        {"description", TensorType::uint8, {description.size()}, description},
        {"phi_i", TensorType::float32, {1}, floats(1, 0.0f)},
        {"theta_i", TensorType::float32, {2}, float32_bytes({0.0f, 0.5f})},
        {"sigma", TensorType::float32, {2, 3}, floats(6, 1.0f)},
        {"ndf", TensorType::float32, {2, 3}, floats(6, 1.0f)},
        {"vndf", TensorType::float32, {1, 2, 3, 3}, floats(18, 1.0f)},
        {"luminance", TensorType::float32, {1, 2, 4, 4}, floats(32, 1.0f)},
        {"rgb", TensorType::float32, {1, 2, 3, 4, 4}, floats(96, 0.5f)},
        {"jacobian", TensorType::uint8, {1}, std::string(1, '\1')},
    };
  }

  /// The field called `name` (a test's typo is a logic error, not a silent no-op).
  TensorFieldBytes& operator[](const std::string& name) {
    for (TensorFieldBytes& f : fields) {
      if (f.name == name) return f;
    }
    throw std::logic_error("no field " + name);
  }

  /// The file's bytes (tensor_file_bytes of the fields).
  std::string bytes() const { return tensor_file_bytes(fields); }
};

}  // namespace brdfmap::test
