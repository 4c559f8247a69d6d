#include "symbolic.hpp"

#include <cmath>
#include <stdexcept>

namespace cdcsynth::codegen {
namespace {
thread_local Tape* g_active = nullptr;
}

Tape::Tape(CEmitter& em) : em_(em), previous_(g_active) {
  g_active = this;
  em_.count_into(&pending_);
}
Tape::~Tape() { g_active = previous_; }

Tape& Tape::active() {
  if (!g_active) throw std::logic_error("codegen: a Sym operation outside a Tape");
  return *g_active;
}

Sym Tape::define(const std::string& expr, const Sym& a, const Sym& b, bool trig) {
  Stmt st;
  st.name = "t" + std::to_string(stmts_.size());
  st.expr = expr;
  st.a = a.id, st.b = b.id;
  st.ops = pending_;
  st.trig = trig;
  pending_ = OpCount();
  Sym s;
  s.id = static_cast<int>(stmts_.size());
  stmts_.push_back(st);
  return s;
}

Sym Tape::input(const std::string& name) {
  Stmt st;
  st.name = name;
  Sym s;
  s.id = static_cast<int>(stmts_.size());
  stmts_.push_back(st);
  return s;
}

std::string Tape::text(const Sym& s) const { return s.constant() ? em_.lit(s.c) : stmts_.at(s.id).name; }

std::string Tape::finish(const std::vector<std::pair<std::string, Sym>>& outputs, OpCount& ops, long& sin_cos) {
  std::vector<bool> live(stmts_.size(), false);
  std::vector<int> todo;
  for (const auto& o : outputs)
    if (!o.second.constant()) todo.push_back(o.second.id);
  while (!todo.empty()) {
    const int i = todo.back();
    todo.pop_back();
    if (i < 0 || live[i]) continue;
    live[i] = true;
    todo.push_back(stmts_[i].a);
    todo.push_back(stmts_[i].b);
  }
  std::ostringstream body;
  for (size_t i = 0; i < stmts_.size(); ++i) {
    if (!live[i] || stmts_[i].expr.empty()) continue;
    body << "  const cdc_real " << stmts_[i].name << " = " << stmts_[i].expr << ";\n";
    ops += stmts_[i].ops;
    sin_cos += stmts_[i].trig;
  }
  for (const auto& o : outputs) body << "  " << o.first << " = " << text(o.second) << ";\n";
  return body.str();
}

Sym operator+(const Sym& a, const Sym& b) {
  if (a.constant() && b.constant()) return a.c + b.c;
  if (a.is(0)) return b;
  if (b.is(0)) return a;
  Tape& t = Tape::active();
  return t.define(t.em().add(t.text(a), t.text(b)), a, b);
}

Sym operator-(const Sym& a) {
  if (a.constant()) return -a.c;
  Tape& t = Tape::active();
  return t.define("-" + t.text(a), a);  // a sign flip, not counted
}

Sym operator-(const Sym& a, const Sym& b) {
  if (a.constant() && b.constant()) return a.c - b.c;
  if (b.is(0)) return a;
  if (a.is(0)) return -b;
  Tape& t = Tape::active();
  return t.define(t.em().sub(t.text(a), t.text(b)), a, b);
}

Sym operator*(const Sym& a, const Sym& b) {
  if (a.constant() && b.constant()) return a.c * b.c;
  if (a.is(0) || b.is(0)) return 0.0;
  if (a.is(1)) return b;
  if (b.is(1)) return a;
  if (a.is(-1)) return -b;
  if (b.is(-1)) return -a;
  Tape& t = Tape::active();
  return t.define(t.em().mul(t.text(a), t.text(b)), a, b);
}

Sym operator/(const Sym& a, const Sym& b) {
  if (a.constant() && b.constant()) return a.c / b.c;
  if (a.is(0)) return 0.0;
  if (b.is(1)) return a;
  Tape& t = Tape::active();
  return t.define(t.em().div(t.text(a), t.text(b)), a, b);
}

Sym sqrt(const Sym& a) {
  if (a.constant()) return std::sqrt(a.c);
  Tape& t = Tape::active();
  return t.define(t.em().sqrt(t.text(a)), a);
}

Sym sin(const Sym& a) {
  if (a.constant()) return std::sin(a.c);
  Tape& t = Tape::active();
  return t.define(std::string(t.em().type()) == "float" ? "sinf(" + t.text(a) + ")" : "sin(" + t.text(a) + ")", a,
                  Sym(), true);
}

Sym cos(const Sym& a) {
  if (a.constant()) return std::cos(a.c);
  Tape& t = Tape::active();
  return t.define(std::string(t.em().type()) == "float" ? "cosf(" + t.text(a) + ")" : "cos(" + t.text(a) + ")", a,
                  Sym(), true);
}

}  // namespace cdcsynth::codegen
