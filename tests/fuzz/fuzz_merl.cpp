// libFuzzer target: the MERL .binary reader (core/formats/merl_format.h). Like fuzz_utia:
// the input as it is (header and size checks), then written over a valid 34,992,012-byte file
// at an offset the input chooses (offset 0 patches the header dimensions).
#include <cstring>
#include <string>

#include "formats/merl_format.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace brdfmap;
  static std::string file = [] {
    std::string bytes(kMerlFileBytes, '\0');
    const std::int32_t dims[3] = {90, 90, 180};
    std::memcpy(&bytes[0], dims, 12);
    for (std::size_t i = 0; i < (kMerlFileBytes - 12) / 8; ++i) {
      const double v = (i % 13 == 0) ? -1.0 : 0.001 * static_cast<double>(i % 101);
      std::memcpy(&bytes[12 + i * 8], &v, 8);
    }
    return bytes;
  }();
  BRDFMAP_FUZZ_EXPECTED(fuzz::check_table(read_merl_table(fuzz::bytes_view(data, size), "raw.binary")));
  if (size < 4) return 0;
  std::uint32_t where = 0;
  std::memcpy(&where, data, 4);
  const std::size_t payload = std::min<std::size_t>(size - 4, 4096);
  // Half the inputs patch the header region, the others anywhere.
  const std::size_t span = (where & 1u) ? 64 : kMerlFileBytes - payload + 1;
  const std::size_t offset = std::min<std::size_t>((where >> 1) % span, kMerlFileBytes - payload);
  const std::string saved = file.substr(offset, payload);
  std::memcpy(&file[offset], data + 4, payload);
  BRDFMAP_FUZZ_EXPECTED(fuzz::check_table(read_merl_table(file, "patched.binary")));
  std::memcpy(&file[offset], saved.data(), payload);
  return 0;
}
