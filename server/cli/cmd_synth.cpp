// PLACEHOLDER: replaced by the real implementation of 'brdfmap synth'.
#include <iostream>

#include "cli/commands.h"
#include "cli/args.h"

namespace brdfmap::cli {

int cmd_synth(const Args&) {
  std::cerr << "brdfmap synth: not implemented yet\n";
  return kExitFailure;
}

}  // namespace brdfmap::cli
