// libFuzzer target: the ASTM E1392-style text reader (core/formats/astm_format.h).
#include "formats/astm_format.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  BRDFMAP_FUZZ_EXPECTED(brdfmap::fuzz::check_table(
      brdfmap::read_astm_table(brdfmap::fuzz::bytes_view(data, size), "fuzz.astm")));
  return 0;
}
