#include "render/environment_lights.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "math/errors.h"

namespace brdfmap {

Vec3 latlong_direction(double u, double v) {
  const double theta = kPi * v;
  const double psi = kTwoPi * u - kPi;
  const double sin_theta = std::sin(theta);
  return {sin_theta * std::sin(psi), std::cos(theta), -sin_theta * std::cos(psi)};
}

double latlong_pixel_solid_angle(int row, int width, int height) {
  const double theta_top = kPi * row / height;
  const double theta_bottom = kPi * (row + 1) / height;
  return (kTwoPi / width) * (std::cos(theta_top) - std::cos(theta_bottom));
}

namespace {

double luminance(double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }

/// Negative radiance cannot be emitted; see the header for why it is clamped rather than refused.
double clamp_radiance(float value) { return value > 0.0f ? static_cast<double>(value) : 0.0; }

void validate_map(const LatLongImage& map) {
  if (map.width < 1 || map.height < 1) {
    throw InvalidArgument("environment map: expected width and height >= 1, got " +
                          std::to_string(map.width) + " x " + std::to_string(map.height));
  }
  const std::size_t expected = 3 * static_cast<std::size_t>(map.width) * map.height;
  if (map.rgb.size() != expected) {
    throw InvalidArgument("environment map: expected " + std::to_string(expected) +
                          " floats (3 x width x height), got " + std::to_string(map.rgb.size()));
  }
  for (std::size_t i = 0; i < map.rgb.size(); ++i) {
    if (!std::isfinite(map.rgb[i])) {
      const std::size_t pixel = i / 3;
      throw InvalidArgument("environment map: pixel (column " + std::to_string(pixel % map.width) +
                            ", row " + std::to_string(pixel / map.width) + ") channel " +
                            std::to_string(i % 3) + " is not finite");
    }
  }
}

/// Half-open pixel rectangle [column_begin, column_end) x [row_begin, row_end).
struct Region {
  int column_begin = 0, column_end = 0, row_begin = 0, row_end = 0;
  double power = 0.0;  ///< sum of luminance x solid angle
  int pixel_count() const { return (column_end - column_begin) * (row_end - row_begin); }
};

/// Summed-area table of the weight w = luminance x pixel solid angle.
class WeightTable {
 public:
  WeightTable(const LatLongImage& map)
      : width_(map.width), sums_((map.width + 1) * static_cast<std::size_t>(map.height + 1), 0.0) {
    for (int r = 0; r < map.height; ++r) {
      const double omega = latlong_pixel_solid_angle(r, map.width, map.height);
      double row_sum = 0.0;
      for (int c = 0; c < map.width; ++c) {
        const std::size_t i = 3 * (static_cast<std::size_t>(r) * map.width + c);
        row_sum += omega * luminance(clamp_radiance(map.rgb[i]), clamp_radiance(map.rgb[i + 1]),
                                     clamp_radiance(map.rgb[i + 2]));
        at(r + 1, c + 1) = at(r, c + 1) + row_sum;
      }
    }
  }
  double sum(int column_begin, int column_end, int row_begin, int row_end) const {
    return at(row_end, column_end) - at(row_begin, column_end) - at(row_end, column_begin) +
           at(row_begin, column_begin);
  }

 private:
  double& at(int row, int column) {
    return sums_[static_cast<std::size_t>(row) * (width_ + 1) + column];
  }
  double at(int row, int column) const {
    return sums_[static_cast<std::size_t>(row) * (width_ + 1) + column];
  }
  int width_;
  std::vector<double> sums_;
};

/// Cuts `region` in two per step 2 of the scheme; both halves are non-empty.
std::pair<Region, Region> split_region(const Region& region, const WeightTable& weights, int width,
                                       int height) {
  const int columns = region.column_end - region.column_begin;
  const int rows = region.row_end - region.row_begin;
  const double middle_theta = kPi * 0.5 * (region.row_begin + region.row_end) / height;
  const double angular_width = columns * (kTwoPi / width) * std::sin(middle_theta);
  const double angular_height = rows * (kPi / height);
  const bool cut_columns = rows < 2 || (columns >= 2 && angular_width >= angular_height);
  const int begin = cut_columns ? region.column_begin : region.row_begin;
  const int end = cut_columns ? region.column_end : region.row_end;
  auto power_before = [&](int cut) {
    return cut_columns ? weights.sum(region.column_begin, cut, region.row_begin, region.row_end)
                       : weights.sum(region.column_begin, region.column_end, region.row_begin, cut);
  };
  int best_cut = begin + (end - begin) / 2;
  double best_imbalance = std::fabs(2.0 * power_before(best_cut) - region.power);
  for (int cut = begin + 1; cut < end; ++cut) {
    const double imbalance = std::fabs(2.0 * power_before(cut) - region.power);
    if (imbalance < best_imbalance) {
      best_imbalance = imbalance;
      best_cut = cut;
    }
  }
  Region first = region, second = region;
  if (cut_columns) {
    first.column_end = best_cut;
    second.column_begin = best_cut;
  } else {
    first.row_end = best_cut;
    second.row_begin = best_cut;
  }
  first.power = weights.sum(first.column_begin, first.column_end, first.row_begin, first.row_end);
  second.power = region.power - first.power;
  return {first, second};
}

/// Step 3 of the scheme: the light that carries the region's power.
DirectionalLight region_light(const LatLongImage& map, const Region& region) {
  Rgb power{0.0, 0.0, 0.0};
  double solid_angle = 0.0;
  Vec3 weighted_direction;
  for (int r = region.row_begin; r < region.row_end; ++r) {
    const double omega = latlong_pixel_solid_angle(r, map.width, map.height);
    const double v = (r + 0.5) / map.height;
    for (int c = region.column_begin; c < region.column_end; ++c) {
      const std::size_t i = 3 * (static_cast<std::size_t>(r) * map.width + c);
      const Rgb value{clamp_radiance(map.rgb[i]), clamp_radiance(map.rgb[i + 1]),
                      clamp_radiance(map.rgb[i + 2])};
      for (int k = 0; k < 3; ++k) power[k] += value[k] * omega;
      solid_angle += omega;
      const double w = omega * luminance(value[0], value[1], value[2]);
      weighted_direction = weighted_direction + latlong_direction((c + 0.5) / map.width, v) * w;
    }
  }
  DirectionalLight light;
  // A region whose weighted directions cancel (e.g. the whole of a uniform map) has no mean
  // direction; its centre is the documented fallback.
  if (weighted_direction.length() > 1e-12 * std::max(region.power, 1e-300)) {
    light.direction = weighted_direction.normalized();
  } else {
    light.direction = latlong_direction(0.5 * (region.column_begin + region.column_end) / map.width,
                                        0.5 * (region.row_begin + region.row_end) / map.height);
  }
  light.solid_angle = solid_angle;
  for (int k = 0; k < 3; ++k) light.radiance[k] = power[k] / solid_angle;
  return light;
}

}  // namespace

Rgb latlong_total_power(const LatLongImage& map) {
  validate_map(map);
  Rgb total{0.0, 0.0, 0.0};
  for (int r = 0; r < map.height; ++r) {
    const double omega = latlong_pixel_solid_angle(r, map.width, map.height);
    for (int c = 0; c < map.width; ++c) {
      const std::size_t i = 3 * (static_cast<std::size_t>(r) * map.width + c);
      for (int k = 0; k < 3; ++k) total[k] += clamp_radiance(map.rgb[i + k]) * omega;
    }
  }
  return total;
}

std::vector<DirectionalLight> reduce_environment_median_cut(const LatLongImage& map,
                                                            int light_count) {
  if (light_count < 1 || light_count > 4096) {
    throw InvalidArgument("environment lights: expected a light count in 1..4096, got " +
                          std::to_string(light_count));
  }
  validate_map(map);
  const WeightTable weights(map);
  std::vector<Region> regions(1);
  regions[0] = Region{0, map.width, 0, map.height, weights.sum(0, map.width, 0, map.height)};
  while (static_cast<int>(regions.size()) < light_count) {
    int chosen = -1;
    for (std::size_t i = 0; i < regions.size(); ++i) {
      if (regions[i].pixel_count() < 2) continue;
      if (chosen < 0 || regions[i].power > regions[static_cast<std::size_t>(chosen)].power) {
        chosen = static_cast<int>(i);
      }
    }
    // Every region is a single pixel: the map cannot be cut further.
    if (chosen < 0) break;
    const auto halves =
        split_region(regions[static_cast<std::size_t>(chosen)], weights, map.width, map.height);
    regions[static_cast<std::size_t>(chosen)] = halves.first;
    regions.push_back(halves.second);
  }
  std::vector<DirectionalLight> lights;
  lights.reserve(regions.size());
  for (const Region& region : regions) {
    DirectionalLight light = region_light(map, region);
    const double power = light.radiance[0] + light.radiance[1] + light.radiance[2];
    if (power > 0.0) lights.push_back(light);
  }
  return lights;
}

}  // namespace brdfmap
