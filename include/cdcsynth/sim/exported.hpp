#pragma once
// Software in the loop for `cdcsynth export` (issue 14): the generated C of an export
// folder compiled with the system C compiler (`$CC`, else `cc`) into a shared object in a
// temporary folder, loaded with dlopen and run as a DiscreteController on the simulation's
// plant. The C code counts its own ticks and latches its own feedforward every T_beta
// (cdc_step does both), so the controller declares no T_beta event to run_tick.
#include <memory>
#include <string>

#include "cdcsynth/control/controllers.hpp"

namespace cdcsynth {

/// What an export folder's cdc_controller.h declares.
struct ExportedInfo {
  std::string dir;
  std::string controller;  // theorem1 | theorem2
  std::string scalar;      // double | float
  int dof = 0;
  double talpha = 0, tbeta = 0;  // s
  bool certified = false;        // check certified the gains when they were exported
};

/// Reads DIR/cdc_controller.h. Throws InputError naming `option` when DIR holds no export
/// or its header lacks a definition.
ExportedInfo read_exported(const std::string& dir, const std::string& option = "--controller");

/// Compiles and loads DIR's code for a run of `dof` joints at `talpha` (s): the export must
/// have the same joint count and T_alpha, else InputError.
/// Throws InputError naming the compiler when none is found or the compilation fails.
std::unique_ptr<DiscreteController> make_exported_controller(const std::string& dir, int dof, double talpha);

}  // namespace cdcsynth
