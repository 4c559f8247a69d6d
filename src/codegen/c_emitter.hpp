#pragma once
// The one place the C generator writes arithmetic: every multiplication, addition,
// subtraction, division and square root of the generated code goes through CEmitter, which
// counts it in the OpCount of the function being written. Counting the code as it is
// written (rather than from a formula) is what issue 14 asks for; the test recounts by
// running the compiled code with a counting scalar.
#include <string>

#include "cdcsynth/codegen/export.hpp"

namespace cdcsynth::codegen {

class CEmitter {
 public:
  explicit CEmitter(ExportScalar scalar) : scalar_(scalar) {}
  /// Subsequent operations are counted in `ops` (the function now being written).
  void count_into(OpCount* ops) { ops_ = ops; }

  /// A literal of the scalar type that round-trips (17 digits for double, 9 and an `f`
  /// suffix for float), always with a decimal point or exponent.
  std::string lit(double v) const;
  const char* type() const { return scalar_ == ExportScalar::Double ? "double" : "float"; }
  const char* sqrt_name() const { return scalar_ == ExportScalar::Double ? "sqrt" : "sqrtf"; }

  // Each returns the C text of one operation (operands as given, result parenthesised
  // where precedence needs it) and counts it.
  std::string mul(const std::string& a, const std::string& b) { return count(ops_->mul), a + " * " + b; }
  std::string add(const std::string& a, const std::string& b) { return count(ops_->add), a + " + " + b; }
  std::string sub(const std::string& a, const std::string& b) { return count(ops_->add), a + " - " + b; }
  std::string div(const std::string& a, const std::string& b) { return count(ops_->div), a + " / " + b; }
  std::string sqrt(const std::string& a) { return count(ops_->sqrt), std::string(sqrt_name()) + "(" + a + ")"; }
  static std::string par(const std::string& a) { return "(" + a + ")"; }

 private:
  static void count(long& c) { ++c; }
  ExportScalar scalar_;
  OpCount scratch_;
  OpCount* ops_ = &scratch_;
};

}  // namespace cdcsynth::codegen
