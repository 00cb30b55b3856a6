// PLACEHOLDER: replaced by the real implementation of 'brdfmap plot'.
#include <iostream>

#include "cli/commands.h"
#include "cli/args.h"

namespace brdfmap::cli {

int cmd_plot(const Args&) {
  std::cerr << "brdfmap plot: not implemented yet\n";
  return kExitFailure;
}

}  // namespace brdfmap::cli
