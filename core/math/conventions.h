// brdfmap conventions, stated once for the whole project.
//
//  * Local shading frame: the surface normal n is +z, the tangent t is +x, the bitangent +y.
//    Azimuth phi is measured from +x towards +y; elevation theta from +z.
//  * Directions point AWAY from the surface: k1 points to the light (incident, "i"),
//    k2 points to the viewer (outgoing, "o"). h = (k1 + k2) / |k1 + k2| is the half vector.
//  * Angles are radians everywhere inside the code. Degrees appear only at the edges:
//    file formats that store degrees (CSV, JSON tables) and command-line / HTTP options.
//  * theta lies in [0, pi/2] on the reflection hemisphere; phi is wrapped into [0, 2 pi).
//  * A BRDF value f_r(k1, k2) is the plain BRDF (1/sr), never f_r * cos(theta_i). Renderers
//    multiply by cos(theta_i) themselves (docs/method.md section 3).
//  * Colour values are linear RGB, channel order R, G, B.
#pragma once

#include <array>
#include <cmath>

namespace brdfmap {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kHalfPi = 0.5 * kPi;

/// Linear RGB triple (or three spectral channels), channel order R, G, B.
using Rgb = std::array<double, 3>;

inline constexpr double degrees_to_radians(double degrees) { return degrees * (kPi / 180.0); }
inline constexpr double radians_to_degrees(double radians) { return radians * (180.0 / kPi); }

/// Wraps an azimuth into [0, period).
inline double wrap_angle(double phi, double period = kTwoPi) {
  double wrapped = std::fmod(phi, period);
  if (wrapped < 0.0) wrapped += period;
  // fmod of a tiny negative number can round to exactly `period`.
  if (wrapped >= period) wrapped = 0.0;
  return wrapped;
}

/// A 3-vector in the local shading frame (see the conventions above).
struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;

  constexpr Vec3() = default;
  constexpr Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}

  constexpr Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  constexpr double dot(const Vec3& o) const { return x * o.x + y * o.y + z * o.z; }
  constexpr Vec3 cross(const Vec3& o) const {
    return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x};
  }
  double length() const { return std::sqrt(dot(*this)); }
  /// Unit vector in the same direction; the zero vector stays zero.
  Vec3 normalized() const {
    const double len = length();
    return len > 0.0 ? (*this) * (1.0 / len) : Vec3{};
  }
};

/// Unit direction for elevation theta and azimuth phi (radians) in the local frame.
inline Vec3 direction_from_spherical(double theta, double phi) {
  const double sin_theta = std::sin(theta);
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), std::cos(theta)};
}

/// Spherical angles of a direction. Needs |k| > 0; theta in [0, pi], phi in [0, 2 pi).
struct Spherical {
  double theta = 0.0;
  double phi = 0.0;
};

inline Spherical spherical_from_direction(const Vec3& k) {
  const Vec3 unit = k.normalized();
  // Clamp: rounding can push |z| a hair past 1 and acos would return NaN.
  const double z = unit.z > 1.0 ? 1.0 : (unit.z < -1.0 ? -1.0 : unit.z);
  Spherical s;
  s.theta = std::acos(z);
  s.phi = wrap_angle(std::atan2(unit.y, unit.x));
  return s;
}

/// Half vector of two directions that point away from the surface (unnormalised inputs allowed).
inline Vec3 half_vector(const Vec3& k1, const Vec3& k2) { return (k1 + k2).normalized(); }

}  // namespace brdfmap
