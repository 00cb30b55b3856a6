// ASTM E1392-style goniometer text files (.astm), angles in RADIANS.
//
//   # optional comment lines
//   SAMPLE_NAME brushed aluminium        (any KEY value lines; kept as metadata "astm.KEY")
//   NUM_POINTS 3                         (required: the number of data rows)
//   VARS theta_i,phi_i,theta_s,phi_s,R,G,B   (required: column names, comma or space separated)
//
//   0.5235987755982988,0,0.5235987755982988,3.141592653589793,0.12,0.10,0.08
//   ...
//
// The header runs to the first data row (a line that starts like a number); blank lines and
// '#' comment lines inside it are skipped, and keys may come in any order. Line endings may be
// \n or \r\n. VARS names 4 angle columns followed by the value columns:
//   * 1 value column (one channel) or 3 (R, G, B in file order);
//   * or any number named by wavelength (465nm,525nm,630nm): a spectrum per row, reduced to
//     linear sRGB (formats/spectral_to_rgb.h); metadata "channel_mapping" says so.
// ChannelMode (formats/channel_mode.h) chooses between these; `auto` decides from the names.
//
// One inference, recorded in metadata "columns_inferred": goniometer software writes
//   VARS theta_i,phi_i,theta_s,465nm,525nm,630nm
// while every row carries 7 fields (phi_s omitted from VARS). When VARS starts with
// theta_i, phi_i, theta_s (theta_o / theta_r accepted) followed by a non-angle name and the
// first data row has exactly one field more, the columns are read as theta_i, phi_i, theta_s,
// phi_s, values. Any other disagreement between VARS and the first data row is a FormatError
// that quotes both (with their line numbers).
//
// Validation: NUM_POINTS is a positive integer equal to the number of data rows; each key
// appears once; every row has exactly the column count of the first row (VARS, or VARS + 1
// when phi_s was inferred); wavelength columns lie in 360-830 nm and differ; every field is a
// finite number (no NaN anywhere: goniometers write only measured points, so the format has
// no "missing");
// theta in [0, pi/2] (values up to 1e-9 beyond pi/2, from printing pi/2 with few digits, are
// clamped to pi/2) and phi in [-2 pi, 2 pi] (wrapped into [0, 2 pi)). Rows stay scattered in
// file order unless they form a regular grid (find_regular_grid), like CSV.
#pragma once

#include <string>
#include <string_view>

#include "formats/channel_mode.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// Parses an ASTM-style table from memory. Throws FormatError naming the line and field (and
/// for a Git LFS pointer, saying so: formats/pointer_file.h).
BrdfTable read_astm_table(std::string_view data, const std::string& source_name,
                          ChannelMode channels = ChannelMode::automatic);

/// read_astm_table on the bytes of a file (std::runtime_error when it cannot be read).
BrdfTable read_astm_table_file(const std::string& path);

/// Writes the observed samples (the format has no missing marker, so missing samples are left
/// out), NUM_POINTS, VARS, and metadata keys "astm.KEY" back as header lines. Angles and values
/// print as shortest round-trip text: observed samples round trip bit for bit.
/// Throws InvalidArgument when the table has no observed sample.
std::string write_astm_table(const BrdfTable& table);

}  // namespace brdfmap
