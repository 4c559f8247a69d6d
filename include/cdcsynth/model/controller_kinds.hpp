#pragma once
// The names of the controllers (spec `controllers:`, `--controller`) and what every layer
// needs to know of each, written once.
#include <string>
#include <vector>

namespace cdcsynth {

/// Every controller the tool builds, in Table II order, and what the other layers need to
/// know of it: the one list of controller names.
enum class ControllerKind { Ctm, CtmDelay, Theorem1, Theorem2, Theorem1Combined, Theorem2Combined };
struct ControllerInfo {
  ControllerKind kind;
  const char* name;    // as written in specs and after --controller
  const char* label;   // in tables and plot titles: "Theorem 1"
  const char* short_label;  // in plot legends: "Thm 1"
  bool ctm;            // computed torque (28): no T_beta
  bool infinity_norm;  // the Theorem 2 family: claims ||s||_inf <= gamma (else ||s|| <= gamma)
  bool combined;       // (46)-(47), (67)-(68): the model evaluated at the measurement
  bool by_default;     // Table II's: run when neither the spec nor an option lists controllers
};
const std::vector<ControllerInfo>& controller_kinds();
/// The controller of this name; throws InputError naming `option` and listing the names.
const ControllerInfo& controller_info(const std::string& name, const std::string& option = "--controller");
const ControllerInfo& controller_info(ControllerKind kind);
/// The names of the controllers run by default (by_default), in order; proposed_only: without CTM.
std::vector<std::string> default_controllers(bool proposed_only = false);
/// "ctm, ctm-delay, theorem1, ..." (proposed_only: the four proposed controllers).
std::string controller_name_list(bool proposed_only = false);
/// The names of controller_kinds(), in order.
const std::vector<std::string>& controller_names();
bool is_ctm(const std::string& name);

}  // namespace cdcsynth
