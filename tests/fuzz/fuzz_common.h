// Shared by the libFuzzer targets: the exceptions a reader may throw for bad input. Anything
// else escaping a target (std::bad_alloc, std::length_error, std::out_of_range, ...) is a
// finding: libFuzzer reports the uncaught exception as a crash, and so do the sanitizers for
// memory errors and undefined behaviour.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "math/errors.h"
#include "table/brdf_table.h"

namespace brdfmap::fuzz {

/// The bytes as a string_view.
inline std::string_view bytes_view(const std::uint8_t* data, std::size_t size) {
  return std::string_view(reinterpret_cast<const char*>(data), size);
}

/// Properties every successfully read table must have: angles in range, observed samples
/// finite, missing samples NaN. A violation aborts (a finding).
inline void check_table(const BrdfTable& table) {
  if (table.channel_count != 1 && table.channel_count != 3) std::abort();
  if (table.grid && table.grid->size() != table.samples.size()) std::abort();
  for (const BrdfSample& s : table.samples) {
    const bool angles_ok = s.theta_i >= 0.0 && s.theta_i <= 1.5707963267948966 + 1e-12 &&
                           s.theta_o >= 0.0 && s.theta_o <= 1.5707963267948966 + 1e-12 &&
                           std::isfinite(s.phi_i) && std::isfinite(s.phi_o);
    if (!angles_ok) std::abort();
    for (int c = 0; c < 3; ++c) {
      if (!s.missing && !std::isfinite(s.value[c])) std::abort();
    }
  }
  if (table.observed_count() > table.samples.size()) std::abort();
}

}  // namespace brdfmap::fuzz

/// Runs `body`, swallowing the documented exceptions for bad input.
#define BRDFMAP_FUZZ_EXPECTED(body)          \
  try {                                      \
    body;                                    \
  } catch (const brdfmap::FormatError&) {    \
  } catch (const brdfmap::InvalidArgument&) { \
  }
