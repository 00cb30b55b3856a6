// The few GLSL types and built-in functions the BRDF Explorer shaders use, in C++ (double
// precision), so a shader translated by brdf_explorer_fixtures.cpp compiles and runs as C++.
// Semantics as in the GLSL 3.30 specification (component-wise operators, mod = x - y floor(x/y),
// atan(y, x) the two-argument arc tangent).
#pragma once

#include <algorithm>
#include <cmath>

namespace brdfmap::test::glsl {

struct vec2 {
  double x = 0.0, y = 0.0;
  vec2() = default;
  vec2(double a, double b) : x(a), y(b) {}
};

struct ivec2 {
  int x = 0, y = 0;
};

struct vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
  vec3() = default;
  explicit vec3(double a) : x(a), y(a), z(a) {}
  vec3(double a, double b, double c) : x(a), y(b), z(c) {}
  vec3& operator+=(const vec3& o) {
    x += o.x, y += o.y, z += o.z;
    return *this;
  }
};

inline vec3 operator+(const vec3& a, const vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline vec3 operator-(const vec3& a, const vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline vec3 operator*(const vec3& a, const vec3& b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline vec3 operator*(const vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline vec3 operator*(double s, const vec3& a) { return a * s; }
inline vec3 operator/(const vec3& a, double s) { return {a.x / s, a.y / s, a.z / s}; }

inline double dot(const vec3& a, const vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double length(const vec2& a) { return std::sqrt(a.x * a.x + a.y * a.y); }
inline double length(const vec3& a) { return std::sqrt(dot(a, a)); }
inline vec3 normalize(const vec3& a) { return a / length(a); }
inline double max(double a, double b) { return a > b ? a : b; }
inline vec3 max(const vec3& a, const vec3& b) { return {max(a.x, b.x), max(a.y, b.y), max(a.z, b.z)}; }
inline int min(int a, int b) { return a < b ? a : b; }
inline double clamp(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }
inline int clamp(int x, int lo, int hi) { return std::min(std::max(x, lo), hi); }
inline double sqrt(double x) { return std::sqrt(x); }
inline double exp(double x) { return std::exp(x); }
inline double log(double x) { return std::log(x); }
inline double acos(double x) { return std::acos(x); }
inline double atan(double y, double x) { return std::atan2(y, x); }
inline double mod(double x, double y) { return x - y * std::floor(x / y); }

}  // namespace brdfmap::test::glsl
