// One entry point for reading and writing BRDF tables in every format brdfmap knows
// (CSV, JSON, UTIA .bin, MERL .binary, ASTM text). The CLI and the HTTP service use these.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "formats/channel_mode.h"
#include "formats/table_format.h"
#include "formats/utia_format.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// How read_table interprets its input.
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
};

/// How write_table encodes its output.
struct WriteOptions {
  /// Value encoding written to UTIA files (the writer applies the inverse). Default linear.
  UtiaEncoding utia_encoding = UtiaEncoding::linear;
};

/// Parses a table held in memory. `source_name` (a path or "<upload>") names the input in
/// error messages. Throws FormatError for malformed input (a Git LFS pointer says so).
BrdfTable read_table(std::string_view data, const std::string& source_name,
                     const ReadOptions& options = {});

/// read_table on the bytes of a file. Throws std::runtime_error when it cannot be read.
BrdfTable read_table_file(const std::string& path, const ReadOptions& options = {});

/// The bytes of `table` in `format`: csv, json, utia or astm. Throws InvalidArgument for merl
/// (read only) or for a table the format cannot hold (UTIA needs the UTIA grid; ASTM needs an
/// observed sample).
std::string write_table(const BrdfTable& table, TableFormat format,
                        const WriteOptions& options = {});

/// write_table to a file. The format defaults to the one implied by the path's extension
/// (InvalidArgument when there is none). Throws std::runtime_error when the file cannot be
/// written.
void write_table_file(const BrdfTable& table, const std::string& path,
                      std::optional<TableFormat> format = std::nullopt,
                      const WriteOptions& options = {});

}  // namespace brdfmap
