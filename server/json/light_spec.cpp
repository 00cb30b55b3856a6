#include "json/light_spec.h"

#include <optional>
#include <vector>

#include "formats/number_text.h"
#include "json/front_end_defaults.h"
#include "math/errors.h"

namespace brdfmap {

DirectionalLight parse_light_spec(const std::string& text, double default_solid_angle) {
  std::vector<double> values;
  for (const std::string_view field : split_fields(text, ',')) {
    const std::optional<double> value = parse_real(trim(field));
    if (!value) {
      throw InvalidArgument("'" + excerpt(text, 64) + "': '" + std::string(trim(field)) +
                            "' is not a number; expected THETA,PHI[,R,G,B[,OMEGA]] (degrees)");
    }
    values.push_back(*value);
  }
  if (values.size() != 2 && values.size() != 5 && values.size() != 6) {
    throw InvalidArgument("'" + excerpt(text, 64) + "': expected THETA,PHI[,R,G,B[,OMEGA]] "
                          "(2, 5 or 6 numbers), got " + std::to_string(values.size()));
  }
  const Rgb radiance = values.size() >= 5
                           ? Rgb{values[2], values[3], values[4]}
                           : Rgb{kDefaultLightRadiance, kDefaultLightRadiance, kDefaultLightRadiance};
  const double solid_angle = values.size() == 6 ? values[5] : default_solid_angle;
  return directional_light_from_degrees(values[0], values[1], radiance, solid_angle);
}

}  // namespace brdfmap
