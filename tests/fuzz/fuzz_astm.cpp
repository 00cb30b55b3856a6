// libFuzzer target: the ASTM E1392-style text reader (core/formats/astm_format.h), in every
// channel mode (auto decides from the VARS names, spectral requires wavelength columns and
// reduces them to RGB, as-is takes 1 or 3 columns in file order).
#include "formats/astm_format.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (const brdfmap::ChannelMode mode : {brdfmap::ChannelMode::automatic,
                                          brdfmap::ChannelMode::spectral,
                                          brdfmap::ChannelMode::as_is}) {
    BRDFMAP_FUZZ_EXPECTED(brdfmap::fuzz::check_table(
        brdfmap::read_astm_table(brdfmap::fuzz::bytes_view(data, size), "fuzz.astm", mode)));
  }
  return 0;
}
