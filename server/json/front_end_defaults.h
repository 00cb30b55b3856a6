// Defaults that the CLI and the HTTP service must agree on, in one place so they cannot
// drift apart again.
#pragma once

#include "math/conventions.h"

namespace brdfmap {

/// Radiance of a light given without R,G,B (render --light, preview ?light=), and of the
/// default light. Why pi: with the default solid angle of 1 sr, a light at normal incidence
/// delivers an irradiance of pi, and a white Lambertian surface (albedo 1, f_r = 1/pi) then
/// reflects a radiance of exactly 1: the brightest point of a white diffuse sphere is a full
/// white pixel at exposure 0.
inline constexpr double kDefaultLightRadiance = kPi;

/// Solid angle of a light given without OMEGA (steradians).
inline constexpr double kDefaultLightSolidAngle = 1.0;

/// Grid of a reconstructed table when no step is given (`brdfmap table`, GET .../table), in
/// degrees. Why these: the UTIA measurement grid's theta step and range, where measured
/// tables have data; 20,736 samples, a small enough answer for a default.
inline constexpr double kDefaultTableThetaStepDeg = 15.0;
inline constexpr double kDefaultTablePhiStepDeg = 15.0;
inline constexpr double kDefaultTableThetaMaxDeg = 75.0;

/// The fixed UTIA grid, the only one format utia can hold (degrees).
inline constexpr double kUtiaThetaStepDeg = 15.0;
inline constexpr double kUtiaPhiStepDeg = 7.5;
inline constexpr double kUtiaThetaMaxDeg = 75.0;

}  // namespace brdfmap
