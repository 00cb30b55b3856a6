// Typed exceptions thrown by the core library. The core never exits the process and never
// logs; callers (CLI, service) turn these into exit codes or HTTP problem documents.
#pragma once

#include <stdexcept>
#include <string>

namespace brdfmap {

/// A file or buffer does not have the form its format requires. The message names the file
/// (or "<upload>"), the line or byte offset or field, and what was expected.
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A caller passed an option or argument outside its documented domain.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A long computation was stopped because its progress callback asked for it.
class Cancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace brdfmap
