#include "c_emitter.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "cdcsynth/io/errors.hpp"

namespace cdcsynth::codegen {

std::string CEmitter::lit(double v) const {
  if (!std::isfinite(v)) throw NumericalError("export: a constant of the generated code is not finite");
  char buf[64];
  if (scalar_ == ExportScalar::Double)
    std::snprintf(buf, sizeof buf, "%.17g", v);
  else
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(static_cast<float>(v)));
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  if (scalar_ == ExportScalar::Float) s += "f";
  return v < 0 ? "(" + s + ")" : s;
}

}  // namespace cdcsynth::codegen
