#include "formats/merl_format.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "formats/file_bytes.h"
#include "formats/little_endian.h"
#include "formats/pointer_file.h"
#include "math/errors.h"

namespace brdfmap {

void directions_from_half_difference(double theta_h, double phi_h, double theta_d, double phi_d,
                                     Vec3& k1, Vec3& k2) {
  const Vec3 d = direction_from_spherical(theta_d, phi_d);
  // Rotate about the bitangent (y) by theta_h, then about the normal (z) by phi_h.
  const double ct = std::cos(theta_h), st = std::sin(theta_h);
  const Vec3 tilted{d.x * ct + d.z * st, d.y, -d.x * st + d.z * ct};
  const double cp = std::cos(phi_h), sp = std::sin(phi_h);
  k1 = Vec3{tilted.x * cp - tilted.y * sp, tilted.x * sp + tilted.y * cp, tilted.z};
  const Vec3 h = direction_from_spherical(theta_h, phi_h);
  k2 = h * (2.0 * k1.dot(h)) - k1;
}

BrdfTable read_merl_table(std::string_view data, const std::string& source_name) {
  reject_pointer_file(data, source_name);
  if (data.size() < 12) {
    throw FormatError(source_name +
                      ": a MERL .binary file starts with a 12-byte header "
                      "(int32 90, 90, 180); got only " +
                      std::to_string(data.size()) + " bytes");
  }
  const std::int32_t dims[3] = {read_int32_le(data.data()), read_int32_le(data.data() + 4),
                                read_int32_le(data.data() + 8)};
  if (dims[0] != kMerlThetaHBins || dims[1] != kMerlThetaDBins || dims[2] != kMerlPhiDBins) {
    throw FormatError(source_name + ": header (bytes 0-11) holds dimensions " +
                      std::to_string(dims[0]) + " " + std::to_string(dims[1]) + " " +
                      std::to_string(dims[2]) + ", expected 90 90 180");
  }
  if (data.size() != kMerlFileBytes) {
    throw FormatError(source_name +
                      ": a MERL .binary file has exactly 34992012 bytes "
                      "(12-byte header + 3 x 1458000 float64), got " +
                      std::to_string(data.size()) +
                      (data.size() < kMerlFileBytes ? " (truncated?)" : ""));
  }
  BrdfTable table;
  table.channel_count = 3;
  table.isotropic = true;
  table.samples.reserve(kMerlCells);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t below_horizon = 0;
  for (int i_theta_h = 0; i_theta_h < kMerlThetaHBins; ++i_theta_h) {
    const double warped = (i_theta_h + 0.5) / kMerlThetaHBins;
    const double theta_h = warped * warped * kHalfPi;
    for (int i_theta_d = 0; i_theta_d < kMerlThetaDBins; ++i_theta_d) {
      const double theta_d = (i_theta_d + 0.5) / kMerlThetaDBins * kHalfPi;
      for (int i_phi_d = 0; i_phi_d < kMerlPhiDBins; ++i_phi_d) {
        const double phi_d = (i_phi_d + 0.5) / kMerlPhiDBins * kPi;
        const std::size_t cell = static_cast<std::size_t>(i_phi_d) +
                                 kMerlPhiDBins * (static_cast<std::size_t>(i_theta_d) +
                                                  kMerlThetaDBins * static_cast<std::size_t>(i_theta_h));
        BrdfSample s;
        bool no_data = false;
        for (std::size_t c = 0; c < 3; ++c) {
          const std::size_t offset = 12 + (c * kMerlCells + cell) * 8;
          const double stored = read_float64_le(data.data() + offset);
          if (!std::isfinite(stored)) {
            throw FormatError(source_name + ": byte offset " + std::to_string(offset) +
                              " (channel " + std::to_string(c) + ", cell " + std::to_string(cell) +
                              "): " + (std::isnan(stored) ? "NaN" : "infinite") +
                              " value, expected a finite number (MERL marks no data with "
                              "negative values)");
          }
          if (stored < 0.0) no_data = true;
          s.value[c] = stored * kMerlChannelScale[c];
        }
        Vec3 k1, k2;
        directions_from_half_difference(theta_h, 0.0, theta_d, phi_d, k1, k2);
        // Why skip: a direction below the horizon is not a reflection sample; the table's
        // theta lives on [0, pi/2] (core/math/conventions.h).
        if (k1.z <= 0.0 || k2.z <= 0.0) {
          ++below_horizon;
          continue;
        }
        const Spherical incident = spherical_from_direction(k1);
        const Spherical outgoing = spherical_from_direction(k2);
        s.theta_i = incident.theta;
        s.phi_i = incident.phi;
        s.theta_o = outgoing.theta;
        s.phi_o = outgoing.phi;
        if (no_data) {
          s.missing = true;
          s.value = {nan, nan, nan};
        }
        table.samples.push_back(s);
      }
    }
  }
  table.metadata["source_format"] = "merl";
  table.metadata["source_file"] = source_name;
  table.metadata["below_horizon_cells"] = std::to_string(below_horizon);
  return table;
}

BrdfTable read_merl_table_file(const std::string& path) {
  return read_merl_table(read_file_bytes(path), path);
}

}  // namespace brdfmap
