// cdcsynth: synthesis, checking and validation of the composite discrete/continuous
// controller of paper.md. This file only dispatches; each command lives in cmd_*.cpp.
#include <algorithm>
#include <iostream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/units.hpp"
#include "command.hpp"

namespace cdcsynth::cli {

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

bool parse_options(const std::string& command, const std::string& usage,
                   po::options_description& options, const std::vector<std::string>& args,
                   po::variables_map& vm, std::string* spec) {
  options.add_options()("help,h", "show this help");
  po::options_description all;
  all.add(options);
  po::positional_options_description pos;
  if (spec) {
    all.add_options()("spec", po::value<std::string>(), "spec file");
    pos.add("spec", 1);
  }
  try {
    po::store(po::command_line_parser(args).options(all).positional(pos).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw InputError("cdcsynth " + command, std::string(e.what()) +
                                                " (see cdcsynth " + command + " --help)");
  }
  if (vm.count("help")) {
    std::cout << "Usage: cdcsynth " << command << " " << usage << "\n\n" << options << "\n";
    return false;
  }
  if (spec) {
    if (!vm.count("spec"))
      throw InputError("cdcsynth " + command, "missing SPEC (a robot spec file, e.g. "
                                              "specs/paper3dof.yaml); see cdcsynth " +
                                                  command + " --help");
    *spec = vm["spec"].as<std::string>();
  }
  return true;
}

double duration_option(const std::string& option, const std::string& text) {
  auto v = parse_duration(text);
  if (!v || !(*v > 0))
    throw InputError(option, "'" + text + "' is not a positive duration; write e.g. 10ms, 0.05s");
  return *v;
}

std::vector<double> list_option(const std::string& option, const std::string& text, size_t n) {
  auto v = parse_real_list(text);
  if (!v) throw InputError(option, "'" + text + "' is not a comma-separated list of numbers");
  if (n && v->size() != n)
    throw InputError(option, "expected " + std::to_string(n) + " comma-separated numbers, got " +
                                 std::to_string(v->size()));
  return *v;
}

}  // namespace cdcsynth::cli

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

int main(int argc, char** argv) {
  using namespace cdcsynth;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_help();
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    std::cout << "cdcsynth " << CDCSYNTH_VERSION << "\n";
    return 0;
  }
  for (const auto& c : cli::registry()) {
    if (c.name != args[0]) continue;
    try {
      return c.run(std::vector<std::string>(args.begin() + 1, args.end()));
    } catch (const InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    } catch (const NumericalError& e) {
      std::cerr << "numerical failure: " << e.what() << "\n";
      return 3;
    } catch (const std::exception& e) {
      std::cerr << "internal error: " << e.what() << "\n";
      return 3;
    }
  }
  std::cerr << "error: unknown command '" << args[0] << "'; run cdcsynth --help\n";
  return 2;
}
