// libFuzzer target: the UTIA .bin reader (core/formats/utia_format.h). UTIA files have one
// size (1,990,656 bytes), so the input is read twice: as it is (the size checks), and written
// over a valid file at an offset the input chooses (the value decoding: NaN, infinities,
// negatives, denormals, every encoding).
#include <cstring>
#include <string>

#include "formats/utia_format.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace brdfmap;
  static std::string file = [] {
    std::string bytes(kUtiaFileBytes, '\0');
    for (std::size_t i = 0; i < kUtiaFileBytes / 8; ++i) {
      const double v = 0.01 * static_cast<double>(i % 97);
      std::memcpy(&bytes[i * 8], &v, 8);
    }
    return bytes;
  }();
  BRDFMAP_FUZZ_EXPECTED(fuzz::check_table(read_utia_table(fuzz::bytes_view(data, size), "raw.bin")));
  if (size < 5) return 0;
  const UtiaEncoding encodings[] = {UtiaEncoding::linear, UtiaEncoding::srgb, UtiaEncoding::utia_scaled};
  const UtiaEncoding encoding = encodings[data[0] % 3];
  std::uint32_t where = 0;
  std::memcpy(&where, data + 1, 4);
  const std::size_t payload = std::min<std::size_t>(size - 5, kUtiaFileBytes);
  const std::size_t offset = where % (kUtiaFileBytes - payload + 1);
  const std::string saved = file.substr(offset, payload);
  std::memcpy(&file[offset], data + 5, payload);
  BRDFMAP_FUZZ_EXPECTED(fuzz::check_table(read_utia_table(file, "patched.bin", encoding)));
  std::memcpy(&file[offset], saved.data(), payload);  // restore for the next input
  return 0;
}
