#pragma once
// The one place the C generator writes arithmetic: every multiplication, addition,
// subtraction, division and square root of the generated code goes through CEmitter, which
// counts it in the OpCount of the function being written. Counting the code as it is
// written (rather than from a formula) is what issue 14 asks for; the tests recount by
// running the compiled code with a counting scalar (float, double) or counting hooks (fixed).
//
// double and float are written with C's operators; fixed point (one Q format, int32_t,
// `frac` fractional bits) through the saturating helpers cdc_add, cdc_sub, cdc_mul, cdc_div,
// cdc_sqrt that fixed_helpers() writes into the generated file.
#include <string>

#include "cdcsynth/codegen/export.hpp"

namespace cdcsynth::codegen {

class CEmitter {
 public:
  explicit CEmitter(ExportScalar scalar, int frac = 0) : scalar_(scalar), frac_(frac) {}
  /// Subsequent operations are counted in `ops` (the function now being written).
  void count_into(OpCount* ops) { ops_ = ops; }

  bool fixed() const { return scalar_ == ExportScalar::Fixed; }
  /// A literal of the scalar type: for double and float one that round-trips (17 digits, or
  /// 9 and an `f` suffix), for fixed the nearest Q value (InputError when it does not fit).
  std::string lit(double v) const;
  const char* type() const;

  // Each returns the C text of one operation and counts it. For double and float the
  // operands are written as given (callers parenthesise sums used as factors with par()).
  std::string mul(const std::string& a, const std::string& b) { return op(ops_->mul, "cdc_mul", a, " * ", b); }
  std::string add(const std::string& a, const std::string& b) { return op(ops_->add, "cdc_add", a, " + ", b); }
  std::string sub(const std::string& a, const std::string& b) { return op(ops_->add, "cdc_sub", a, " - ", b); }
  std::string div(const std::string& a, const std::string& b) { return op(ops_->div, "cdc_div", a, " / ", b); }
  std::string sqrt(const std::string& a);
  /// k / K as the scalar, for the integer tick k and a constant integer K (the trajectory's
  /// phase u = t_k / T): one multiplication by 1/K for double and float, one exact division
  /// for fixed (1/K has no exact Q value).
  std::string tick_fraction(const std::string& k, const std::string& K, double inv_K_literal_value);
  static std::string par(const std::string& a) { return "(" + a + ")"; }

  /// The saturating Q-format helpers (fixed only): C text for the top of the .c file.
  std::string fixed_helpers(bool with_sqrt) const;

 private:
  std::string op(long& count, const char* fn, const std::string& a, const char* sym, const std::string& b) {
    ++count;
    return fixed() ? std::string(fn) + "(" + a + ", " + b + ")" : a + sym + b;
  }
  ExportScalar scalar_;
  int frac_;
  OpCount scratch_;
  OpCount* ops_ = &scratch_;
};

}  // namespace cdcsynth::codegen
