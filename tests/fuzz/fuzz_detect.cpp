// libFuzzer target: format auto-detection and dispatch (read_table without a format), as
// the service and the CLI use it for uploads of unknown kind.
#include "formats/table_format.h"
#include "fuzz_common.h"
#include "json/table_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = brdfmap::fuzz::bytes_view(data, size);
  for (const char* name : {"upload", "fuzz.csv", "fuzz.bin", "fuzz.binary", "fuzz.astm"}) {
    BRDFMAP_FUZZ_EXPECTED(brdfmap::detect_table_format(bytes, name));
  }
  BRDFMAP_FUZZ_EXPECTED(brdfmap::fuzz::check_table(brdfmap::read_table(bytes, "upload")));
  return 0;
}
