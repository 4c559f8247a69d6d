// cdcsynth: synthesis, checking and validation of the composite discrete/continuous
// controller of paper.md. This file only dispatches; each command lives in cmd_*.cpp.
#include <algorithm>
#include <iostream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/units.hpp"
#include "cdcsynth/io/output.hpp"
#include "command.hpp"

namespace {

void print_help() {
  using namespace cdcsynth::cli;
  std::vector<Command> cmds = registry();
  std::sort(cmds.begin(), cmds.end(), [](auto& a, auto& b) { return a.order < b.order; });
  std::cout << "cdcsynth " << CDCSYNTH_VERSION
            << " - composite discrete/continuous robot control: synthesis, checks, simulation\n\n"
               "Usage: cdcsynth <command> SPEC [options]\n\nCommands:\n";
  for (const auto& c : cmds) {
    std::string name = c.name;
    name.resize(12, ' ');
    std::cout << "  " << name << c.summary << "\n";
  }
  std::cout << "\n`cdcsynth <command> --help` lists a command's options. Exit codes: 0 success "
               "(check: certified),\n1 check: not certified, 2 bad input or usage, 3 numerical "
               "failure.\n";
}

}  // namespace

namespace {

// The command's exit code, unless standard output could not be written (a full disk, a
// closed descriptor): then 2 and the reason, since the user did not get the result.
int finish(int code) {
  std::string why;
  if (!cdcsynth::flush_stdout(&why)) {
    std::cerr << "error: writing standard output failed: " << why << "\n";
    return code == 0 || code == 1 ? 2 : code;
  }
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cdcsynth;
  install_signal_cleanup();  // SIGINT/SIGTERM: no temporary file stays, exit 128 + signo
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_help();
    return finish(args.empty() ? 2 : 0);
  }
  if (args[0] == "--version") {
    std::cout << "cdcsynth " << CDCSYNTH_VERSION << "\n";
    return finish(0);
  }
  for (const auto& c : cli::registry()) {
    if (c.name != args[0]) continue;
    try {
      return finish(c.run(std::vector<std::string>(args.begin() + 1, args.end())));
    } catch (const InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return finish(2);
    } catch (const NumericalError& e) {
      std::cerr << "numerical failure: " << e.what() << "\n";
      return finish(3);
    } catch (const std::exception& e) {
      std::cerr << "internal error: " << e.what() << "\n";
      return finish(3);
    }
  }
  std::cerr << "error: unknown command '" << args[0] << "'; run cdcsynth --help\n";
  return 2;
}
