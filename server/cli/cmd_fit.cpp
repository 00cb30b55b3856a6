// PLACEHOLDER: replaced by the real implementation of 'brdfmap fit'.
#include <iostream>

#include "cli/commands.h"
#include "cli/args.h"

namespace brdfmap::cli {

int cmd_fit(const Args&) {
  std::cerr << "brdfmap fit: not implemented yet\n";
  return kExitFailure;
}

}  // namespace brdfmap::cli
