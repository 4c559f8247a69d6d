#include "cdcsynth/model/controller_kinds.hpp"

#include <stdexcept>

#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {

const std::vector<ControllerInfo>& controller_kinds() {
  using K = ControllerKind;
  static const std::vector<ControllerInfo> kinds{
      // kind, name, label, short label, ctm, infinity_norm, combined, by_default
      {K::Ctm, "ctm", "CTM", "CTM", true, false, false, true},
      {K::CtmDelay, "ctm-delay", "ctm-delay", "ctm-delay", true, false, false, false},
      {K::Theorem1, "theorem1", "Theorem 1", "Thm 1", false, false, false, true},
      {K::Theorem2, "theorem2", "Theorem 2", "Thm 2", false, true, false, true},
      {K::Theorem1Combined, "theorem1-combined", "theorem1-combined", "theorem1-combined", false, false, true, false},
      {K::Theorem2Combined, "theorem2-combined", "theorem2-combined", "theorem2-combined", false, true, true, false}};
  return kinds;
}

std::string controller_name_list(bool proposed_only) {
  std::string out;
  for (const ControllerInfo& c : controller_kinds())
    if (!proposed_only || !c.ctm) out += (out.empty() ? "" : ", ") + std::string(c.name);
  return out;
}

const ControllerInfo& controller_info(const std::string& name, const std::string& option) {
  for (const ControllerInfo& c : controller_kinds())
    if (name == c.name) return c;
  throw InputError(option, "'" + name + "' is not a controller; use one of " + controller_name_list());
}

const ControllerInfo& controller_info(ControllerKind kind) {
  for (const ControllerInfo& c : controller_kinds())
    if (c.kind == kind) return c;
  throw std::logic_error("controller_info: a ControllerKind without a row in controller_kinds()");
}

std::vector<std::string> default_controllers(bool proposed_only) {
  std::vector<std::string> out;
  for (const ControllerInfo& c : controller_kinds())
    if (c.by_default && (!proposed_only || !c.ctm)) out.push_back(c.name);
  return out;
}

const std::vector<std::string>& controller_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const ControllerInfo& c : controller_kinds()) out.push_back(c.name);
    return out;
  }();
  return names;
}

bool is_ctm(const std::string& name) { return controller_info(name).ctm; }

}  // namespace cdcsynth
