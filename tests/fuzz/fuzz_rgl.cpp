// libFuzzer target: the RGL .bsdf reader (core/formats/rgl_format.h). The input as it is
// (the tensor header's bounds), then written over a valid small file at an offset the input
// chooses (header entries, shapes, offsets and float values).
#include <cstring>
#include <string>
#include <vector>

#include "formats/rgl_format.h"
#include "formats/tensor_file.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace brdfmap;
  static std::string file = [] {
    const auto floats = [](std::size_t n, float v) { return float32_bytes(std::vector<float>(n, v)); };
    return tensor_file_bytes({
        {"description", TensorType::uint8, {4}, "fuzz"},
        {"phi_i", TensorType::float32, {1}, floats(1, 0.0f)},
        {"theta_i", TensorType::float32, {2}, float32_bytes({0.0f, 0.5f})},
        {"sigma", TensorType::float32, {2, 3}, floats(6, 1.0f)},
        {"ndf", TensorType::float32, {2, 3}, floats(6, 1.0f)},
        {"vndf", TensorType::float32, {1, 2, 3, 3}, floats(18, 1.0f)},
        {"luminance", TensorType::float32, {1, 2, 4, 4}, floats(32, 1.0f)},
        {"rgb", TensorType::float32, {1, 2, 3, 4, 4}, floats(96, 0.5f)},
        {"jacobian", TensorType::uint8, {1}, std::string(1, '\1')},
    });
  }();
  BRDFMAP_FUZZ_EXPECTED(fuzz::check_table(read_rgl_table(fuzz::bytes_view(data, size), "raw.bsdf")));
  if (size < 2) return 0;
  const std::size_t offset = data[0] % file.size();
  const std::size_t payload = std::min<std::size_t>(size - 1, file.size() - offset);
  const std::string saved = file.substr(offset, payload);
  std::memcpy(&file[offset], data + 1, payload);
  BRDFMAP_FUZZ_EXPECTED(fuzz::check_table(read_rgl_table(file, "patched.bsdf")));
  std::memcpy(&file[offset], saved.data(), payload);
  return 0;
}
