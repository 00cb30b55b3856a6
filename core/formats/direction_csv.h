// The direction-list CSV that `brdfmap eval` and POST /v1/fits/{id}/evaluate read, and the
// value CSV both write: one parser and one writer so the two front ends accept and print
// the same thing.
//
//   theta_i,phi_i,theta_o,phi_o          header (any case, spaces allowed)
//   30,0,30,180                          one pair per row, degrees; theta in [0, 90]
// Blank lines and '#' comments are skipped.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "math/conventions.h"
#include "math/errors.h"

namespace brdfmap {

/// A direction pair in degrees: theta_i, phi_i, theta_o, phi_o.
using DegreeDirections = std::array<double, 4>;

/// More rows than the caller allows (a request limit, not a malformed file).
class TooManyDirections : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

/// Parses the direction CSV. Throws FormatError naming `source_name` and the line, and
/// TooManyDirections as soon as a row beyond `max_rows` is read.
std::vector<DegreeDirections> parse_direction_csv(
    std::string_view text, const std::string& source_name,
    std::size_t max_rows = std::numeric_limits<std::size_t>::max());

/// theta_i,phi_i,theta_o,phi_o,r,g,b: one row per direction pair and its value (9
/// significant digits).
std::string write_direction_values_csv(const std::vector<DegreeDirections>& directions,
                                       const std::vector<Rgb>& values);

}  // namespace brdfmap
