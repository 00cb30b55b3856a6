// Files that stand in for data without holding it: Git LFS pointers. A repository cloned
// without `git lfs pull` holds, in place of a 35 MB MERL or 2 MB UTIA file, a ~130-byte text:
//
//   version https://git-lfs.github.com/spec/v1
//   oid sha256:4d7a2146...
//   size 34992012
//
// Read as binary it gives nonsense ("header holds dimensions 1936876918 ..."), so every reader
// checks for it first and says what the file is.
#pragma once

#include <string>
#include <string_view>

namespace brdfmap {

/// Throws FormatError naming `source_name` (and the pointer's recorded size when it has one)
/// when `data` is a Git LFS pointer: its text starts with "version https://git-lfs".
void reject_pointer_file(std::string_view data, const std::string& source_name);

}  // namespace brdfmap
