// PLACEHOLDER: replaced by the real implementation of 'brdfmap info'.
#include <iostream>

#include "cli/commands.h"
#include "cli/args.h"

namespace brdfmap::cli {

int cmd_info(const Args&) {
  std::cerr << "brdfmap info: not implemented yet\n";
  return kExitFailure;
}

}  // namespace brdfmap::cli
