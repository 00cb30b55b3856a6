// PLACEHOLDER: replaced by the real implementation of 'brdfmap convert'.
#include <iostream>

#include "cli/commands.h"
#include "cli/args.h"

namespace brdfmap::cli {

int cmd_convert(const Args&) {
  std::cerr << "brdfmap convert: not implemented yet\n";
  return kExitFailure;
}

}  // namespace brdfmap::cli
