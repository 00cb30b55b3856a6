// PLACEHOLDER: replaced by the real implementation of 'brdfmap render'.
#include <iostream>

#include "cli/commands.h"
#include "cli/args.h"

namespace brdfmap::cli {

int cmd_render(const Args&) {
  std::cerr << "brdfmap render: not implemented yet\n";
  return kExitFailure;
}

}  // namespace brdfmap::cli
