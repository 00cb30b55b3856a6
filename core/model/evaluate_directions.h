// A BRDF evaluated at a list of direction pairs given in degrees (`brdfmap eval`, POST
// /v1/fits/{id}/evaluate).
#pragma once

#include <vector>

#include "formats/direction_csv.h"
#include "table/brdf_function.h"

namespace brdfmap {

/// f_r at every pair (degrees, local frame). Where `brdf` has no value (std::nullopt: below
/// the horizon or outside a table's domain) the value is 0, the BRDF's value by convention.
std::vector<Rgb> evaluate_at_degrees(const BrdfFunction& brdf,
                                     const std::vector<DegreeDirections>& directions);

}  // namespace brdfmap
