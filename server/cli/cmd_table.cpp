// PLACEHOLDER: replaced by the real implementation of 'brdfmap table'.
#include <iostream>

#include "cli/commands.h"
#include "cli/args.h"

namespace brdfmap::cli {

int cmd_table(const Args&) {
  std::cerr << "brdfmap table: not implemented yet\n";
  return kExitFailure;
}

}  // namespace brdfmap::cli
