// Reading a BRDF table in any format brdfmap knows: format detection and dispatch to the
// readers of core/formats. JSON is the one format whose parser is not in core (core has no
// JSON library); callers that accept JSON pass its reader in (server/json/table_io.h does).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "formats/channel_mode.h"
#include "formats/table_format.h"
#include "formats/utia_format.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// How read_any_table interprets its input.
struct ReadOptions {
  /// The format; std::nullopt (the default) detects it by content and size
  /// (detect_table_format in formats/table_format.h).
  std::optional<TableFormat> format;
  /// Value encoding of UTIA files (ignored by the other formats). Default linear.
  UtiaEncoding utia_encoding = UtiaEncoding::linear;
  /// How value columns become channels (formats/channel_mode.h). Only ASTM files name their
  /// value columns; `spectral` on any other format is an InvalidArgument, `as-is` a no-op.
  ChannelMode channels = ChannelMode::automatic;
  /// The caller knows the material is isotropic: sets BrdfTable::isotropic. Tables with one
  /// phi_i get the flag either way (table/table_isotropy.h).
  bool isotropic = false;
  /// Samples with theta_i or theta_o above this (degrees) are read as missing: goniometer
  /// software tapers its values towards 0 near the horizon (a Mini-Diff above 75 deg), which no
  /// BRDF does. std::nullopt (the default): the limit is detected (below), else every sample as
  /// it is.
  std::optional<double> theta_max_deg;
  /// Without theta_max_deg: detect a horizon taper from the values (table/horizon_taper.h) and
  /// read the ramp as missing, saying so in the metadata entry "horizon_taper". An explicit
  /// theta_max_deg (90 keeps every sample) always wins.
  bool detect_horizon_taper = true;
};

/// Parses a JSON table (server/json/table_json.h provides one).
using JsonTableReader = BrdfTable (*)(std::string_view data, const std::string& source_name);

/// Parses a table held in memory. `source_name` (a path or "<upload>") names the input in
/// error messages. Throws FormatError for malformed input (a Git LFS pointer says so), and
/// InvalidArgument for a JSON table when `json` is null.
BrdfTable read_any_table(std::string_view data, const std::string& source_name,
                         const ReadOptions& options = {}, JsonTableReader json = nullptr);

/// read_any_table on the bytes of a file. Throws std::runtime_error when it cannot be read.
BrdfTable read_any_table_file(const std::string& path, const ReadOptions& options = {},
                              JsonTableReader json = nullptr);

}  // namespace brdfmap
