#pragma once
// A symbolic scalar for generating robot-specialised dynamics (issue 14, --feedforward
// online): cdcsynth's own templated RNEA and CRBA (dynamics/algorithms.hxx) run once on Sym,
// and every operation on a value that is not a constant becomes one C statement on the
// Tape, written through the counting CEmitter. Constants fold: x*0 = 0, x*1 = x, x+0 = x,
// and any operation on two constants is computed here, so the zeros and ones of a DH or
// URDF frame, and the rigid bodies' constant products, cost nothing at run time.
#include <Eigen/Core>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "c_emitter.hpp"

namespace cdcsynth::codegen {

class Tape;

struct Sym {
  double c = 0;  // the value, when a constant
  int id = -1;   // the temporary t<id>, or -1 for a constant
  Sym() = default;
  Sym(double v) : c(v) {}  // NOLINT: Eigen builds S(0), S(1)
  bool constant() const { return id < 0; }
  bool is(double v) const { return constant() && c == v; }
};

/// Where Sym operations write: one function body at a time (one active tape per thread).
/// Statements are kept with what they read, so that finish() writes only those the outputs
/// need (no unused temporaries) and counts only their operations.
class Tape {
 public:
  explicit Tape(CEmitter& em);
  ~Tape();
  static Tape& active();
  /// A new temporary holding `expr` (C text, just counted by the emitter), reading a and b.
  Sym define(const std::string& expr, const Sym& a, const Sym& b = Sym(), bool trig = false);
  /// An input of the function (q[i], ...): a name, not a constant.
  Sym input(const std::string& name);
  std::string text(const Sym& s) const;  // the C text of a value
  CEmitter& em() { return em_; }
  /// The function body: the statements the outputs need, then `target = value;` for each.
  /// `ops` and `sin_cos` receive what those statements cost.
  std::string finish(const std::vector<std::pair<std::string, Sym>>& outputs, OpCount& ops, long& sin_cos);

 private:
  struct Stmt {
    std::string name, expr;  // expr empty: an input
    int a = -1, b = -1;
    OpCount ops;
    bool trig = false;
  };
  CEmitter& em_;
  OpCount pending_;
  std::vector<Stmt> stmts_;
  Tape* previous_;
};

Sym operator+(const Sym& a, const Sym& b);
Sym operator-(const Sym& a, const Sym& b);
Sym operator*(const Sym& a, const Sym& b);
Sym operator/(const Sym& a, const Sym& b);
Sym operator-(const Sym& a);
inline Sym& operator+=(Sym& a, const Sym& b) { return a = a + b; }
inline Sym& operator-=(Sym& a, const Sym& b) { return a = a - b; }
inline Sym& operator*=(Sym& a, const Sym& b) { return a = a * b; }
inline Sym& operator/=(Sym& a, const Sym& b) { return a = a / b; }
Sym sqrt(const Sym& a);
Sym sin(const Sym& a);
Sym cos(const Sym& a);

}  // namespace cdcsynth::codegen

namespace Eigen {
template <>
struct NumTraits<cdcsynth::codegen::Sym> : NumTraits<double> {
  using Real = cdcsynth::codegen::Sym;
  using NonInteger = cdcsynth::codegen::Sym;
  using Nested = cdcsynth::codegen::Sym;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 1,
         AddCost = 1, MulCost = 1 };
};
}  // namespace Eigen
