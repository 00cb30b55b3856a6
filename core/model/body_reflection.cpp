// Names and validation of the body reflection (body_reflection.h).
#include "model/body_reflection.h"

#include <cmath>

#include "math/errors.h"

namespace brdfmap {

const char* to_string(BodyKind kind) {
  switch (kind) {
    case BodyKind::lambert: return "lambert";
    case BodyKind::coated: return "coated";
    case BodyKind::shadowed: return "shadowed";
  }
  return "?";
}

BodyKind parse_body_kind(const std::string& text) {
  if (text == "lambert") return BodyKind::lambert;
  if (text == "coated") return BodyKind::coated;
  if (text == "shadowed") return BodyKind::shadowed;
  throw InvalidArgument("body kind '" + text + "': expected one of lambert, coated, shadowed");
}

void validate_body(const BodyReflection& body) {
  if (!(std::isfinite(body.grazing) && body.grazing >= 0.0 && body.grazing <= 1.0)) {
    throw InvalidArgument("body grazing strength must be a number in [0, 1], got " + std::to_string(body.grazing));
  }
}

}  // namespace brdfmap
