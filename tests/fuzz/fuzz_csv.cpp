// libFuzzer target: the CSV table reader (core/formats/csv_format.h).
#include "formats/csv_format.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  BRDFMAP_FUZZ_EXPECTED(brdfmap::fuzz::check_table(
      brdfmap::read_csv_table(brdfmap::fuzz::bytes_view(data, size), "fuzz.csv")));
  return 0;
}
