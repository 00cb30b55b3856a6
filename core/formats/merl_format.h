// MERL BRDF database files (.binary), docs/method.md section 4. Read only.
//
// Header: 3 x int32 little-endian, which must be 90, 90, 180 (theta_h, theta_d, phi_d bins);
// then 3 planes (R, G, B) of 1,458,000 float64 little-endian values: 34,992,012 bytes in all.
// Cell index = i_phi_d + 180 * (i_theta_d + 90 * i_theta_h), parameters are Rusinkiewicz's
// half/difference angles with theta_h warped: theta_h = (i_theta_h / 90)^2 * pi/2.
//
// Conversion: every cell becomes one sample at the cell CENTRE, theta_h = ((i + 0.5) / 90)^2 *
// pi/2, theta_d = (j + 0.5) / 90 * pi/2, phi_d = (k + 0.5) / 180 * pi, with phi_h = 0 (the data
// are isotropic, so any phi_h gives the same value); (theta_i, phi_i, theta_o, phi_o) follow
// from rotating the difference vector into the half-vector frame. Cells whose incident or
// outgoing direction lies below the horizon are not reflection samples and are left out
// (their count goes to metadata["below_horizon_cells"]). Values are multiplied by the channel
// scales R 1/1500, G 1.15/1500, B 1.66/1500. A negative value in any channel means "no data":
// the sample is missing. The table is isotropic = true and scattered (grid unset).
//
// Validation: header dimensions, exact size, every value finite (NaN or infinity is a
// FormatError naming the byte offset; MERL marks missing data with negative values).
#pragma once

#include <string>
#include <string_view>

#include "table/brdf_table.h"

namespace brdfmap {

/// The MERL layout: theta_h (warped), theta_d and phi_d bins, cells per channel, and the
/// per-channel scale from stored doubles to reflectance (shared by the reader and the writer).
constexpr int kMerlThetaHBins = 90;
constexpr int kMerlThetaDBins = 90;
constexpr int kMerlPhiDBins = 180;
constexpr std::size_t kMerlCells = 1458000;
constexpr double kMerlChannelScale[3] = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};

/// Size of a MERL .binary file in bytes (12 + 3 * 1458000 * 8).
constexpr std::size_t kMerlFileBytes = 34992012;

/// Parses MERL bytes from memory. Throws FormatError.
BrdfTable read_merl_table(std::string_view data, const std::string& source_name);

/// read_merl_table on the bytes of a file (std::runtime_error when it cannot be read).
BrdfTable read_merl_table_file(const std::string& path);

/// The incident and outgoing directions of Rusinkiewicz half/difference angles (radians).
/// k1 = R_z(phi_h) R_y(theta_h) d(theta_d, phi_d); k2 is k1 mirrored about the half vector.
void directions_from_half_difference(double theta_h, double phi_h, double theta_d, double phi_d,
                                     Vec3& k1, Vec3& k2);

}  // namespace brdfmap
