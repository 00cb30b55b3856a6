// brdfmap: command-line front end of the core library.
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/commands.h"
#include "math/errors.h"

namespace {

struct Command {
  const char* name;
  int (*run)(const brdfmap::cli::Args&);
  const char* summary;
};

const Command kCommands[] = {
    {"info", brdfmap::cli::cmd_info, "describe a BRDF table file"},
    {"convert", brdfmap::cli::cmd_convert, "convert a table between formats"},
    {"synth", brdfmap::cli::cmd_synth, "sample an analytic BRDF into a table"},
    {"fit", brdfmap::cli::cmd_fit, "fit the semi-parametric model, write fit.json"},
    {"eval", brdfmap::cli::cmd_eval, "evaluate a fit at directions read from a CSV"},
    {"table", brdfmap::cli::cmd_table, "write a reconstructed table from a fit"},
    {"render", brdfmap::cli::cmd_render, "render a sphere preview (PNG or EXR)"},
    {"plot", brdfmap::cli::cmd_plot, "plot the observed and fitted distributions"},
    {"export", brdfmap::cli::cmd_export, "write a fit for renderers (Mitsuba, pbrt, MaterialX, MERL)"},
};

void print_usage(std::ostream& out) {
  out << "usage: brdfmap COMMAND [ARGS...]   (brdfmap COMMAND --help for details)\n\ncommands:\n";
  for (const auto& c : kCommands) {
    std::string name = c.name;
    name.resize(10, ' ');
    out << "  " << name << c.summary << "\n";
  }
  out << "\nexit codes: 0 ok, 1 operation failed, 2 usage error, 3 bad input, 4 I/O error\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace brdfmap::cli;
  if (argc < 2) {
    print_usage(std::cerr);
    return kExitUsage;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_usage(std::cout);
    return kExitOk;
  }
  if (name == "--version") {
    std::cout << "brdfmap " << BRDFMAP_VERSION << "\n";
    return kExitOk;
  }
  const Args args(argv + 2, argv + argc);
  for (const auto& c : kCommands) {
    if (name != c.name) continue;
    try {
      return c.run(args);
    } catch (const UsageError& e) {
      std::cerr << "brdfmap " << name << ": " << e.what() << "\n";
      return kExitUsage;
    } catch (const brdfmap::FormatError& e) {
      std::cerr << "brdfmap " << name << ": " << e.what() << "\n";
      return kExitBadInput;
    } catch (const brdfmap::InvalidArgument& e) {
      std::cerr << "brdfmap " << name << ": " << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "brdfmap " << name << ": " << e.what() << "\n";
      return kExitIo;
    }
  }
  std::cerr << "brdfmap: unknown command '" << name << "'\n";
  print_usage(std::cerr);
  return kExitUsage;
}
