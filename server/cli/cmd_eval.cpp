// PLACEHOLDER: replaced by the real implementation of 'brdfmap eval'.
#include <iostream>

#include "cli/commands.h"
#include "cli/args.h"

namespace brdfmap::cli {

int cmd_eval(const Args&) {
  std::cerr << "brdfmap eval: not implemented yet\n";
  return kExitFailure;
}

}  // namespace brdfmap::cli
