// Whole-file reads and writes for the table formats. Readers work on bytes in memory (the
// service parses uploads without touching the disk); these are the path conveniences.
#pragma once

#include <string>
#include <string_view>

namespace brdfmap {

/// The bytes of a file. Throws std::runtime_error naming the path when it cannot be read
/// (an I/O failure, not a format error: the CLI maps it to exit code 4).
std::string read_file_bytes(const std::string& path);

/// Writes `bytes` to `path`, replacing it. Throws std::runtime_error naming the path on failure.
void write_file_bytes(const std::string& path, std::string_view bytes);

}  // namespace brdfmap
