// libFuzzer target: the JSON table reader (server/json/table_json.h through read_table).
#include "fuzz_common.h"
#include "json/table_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  brdfmap::ReadOptions options;
  options.format = brdfmap::TableFormat::json;
  BRDFMAP_FUZZ_EXPECTED(brdfmap::fuzz::check_table(
      brdfmap::read_table(brdfmap::fuzz::bytes_view(data, size), "fuzz.json", options)));
  return 0;
}
