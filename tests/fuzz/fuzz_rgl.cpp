// libFuzzer target: the RGL .bsdf reader (core/formats/rgl_format.h). The input as it is
// (the tensor header's bounds), then written over a valid small file at an offset the input
// chooses (header entries, shapes, offsets and float values).
#include <cstring>
#include <string>

#include "formats/rgl_format.h"
#include "fuzz_common.h"
#include "table/rgl_test_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace brdfmap;
  // The RGL reader tests' small valid file, described as "fuzz" like the regression tests of
  // this target's findings (tests/hostile/test_reader_regressions.cpp), so offsets agree.
  static std::string file = test::RglTestFile("fuzz").bytes();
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
