#include "cdcsynth/model/controller_kinds.hpp"

#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {

const std::vector<ControllerInfo>& controller_kinds() {
  using K = ControllerKind;
  static const std::vector<ControllerInfo> kinds{
      {K::Ctm, "ctm", true, false, false},
      {K::CtmDelay, "ctm-delay", true, false, false},
      {K::Theorem1, "theorem1", false, false, false},
      {K::Theorem2, "theorem2", false, true, false},
      {K::Theorem1Combined, "theorem1-combined", false, false, true},
      {K::Theorem2Combined, "theorem2-combined", false, true, true}};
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
