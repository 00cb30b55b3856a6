// The text form of a directional light, `THETA,PHI[,R,G,B[,OMEGA]]`, shared by
// `brdfmap render --light` and the preview's `?light=` so both read it the same way.
#pragma once

#include <string>

#include "render/scene_light.h"

namespace brdfmap {

/// Parses `THETA,PHI[,R,G,B[,OMEGA]]`: scene angles in degrees (render/scene_light.h), RGB
/// radiance (default kDefaultLightRadiance in each channel, json/front_end_defaults.h) and
/// solid angle in steradians (default `default_solid_angle`). Fields may be padded with
/// spaces. Throws InvalidArgument saying what is wrong; the caller names the option.
DirectionalLight parse_light_spec(const std::string& text, double default_solid_angle);

}  // namespace brdfmap
