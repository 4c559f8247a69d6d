#include "c_emitter.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "cdcsynth/io/errors.hpp"

namespace cdcsynth::codegen {

const char* CEmitter::type() const {
  switch (scalar_) {
    case ExportScalar::Double: return "double";
    case ExportScalar::Float: return "float";
    case ExportScalar::Fixed: return "int32_t";
  }
  return "double";
}

std::string CEmitter::lit(double v) const {
  if (!std::isfinite(v)) throw NumericalError("export: a constant of the generated code is not finite");
  if (fixed()) {
    const double q = std::nearbyint(std::ldexp(v, frac_));
    if (!(std::fabs(q) <= 2147483647.0))
      throw InputError("--scalar", "fixed: the constant " + std::to_string(v) + " does not fit the Q" +
                       std::to_string(31 - frac_) + "." + std::to_string(frac_) + " format");
    return "((cdc_real)" + std::to_string(static_cast<long long>(q)) + "L)";
  }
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

std::string CEmitter::sqrt(const std::string& a) {
  ++ops_->sqrt;
  switch (scalar_) {
    case ExportScalar::Double: return "sqrt(" + a + ")";
    case ExportScalar::Float: return "sqrtf(" + a + ")";
    case ExportScalar::Fixed: return "cdc_sqrt(" + a + ")";
  }
  return "";
}

std::string CEmitter::tick_fraction(const std::string& k, const std::string& K, double inv_K) {
  if (!fixed()) return mul("(cdc_real)" + k, lit(inv_K));
  ++ops_->div;
  return "cdc_tick_fraction(" + k + ", " + K + ")";
}

std::string CEmitter::fixed_helpers(bool with_sqrt) const {
  std::string h =
      "/* Q" + std::to_string(31 - frac_) + "." + std::to_string(frac_) +
      " fixed point in int32_t: x = value * 2^CDC_FRAC. Every operation saturates at\n"
      " * INT32_MIN..INT32_MAX; products round to nearest; quotients truncate. Right shifts of\n"
      " * negative values are arithmetic (as gcc, clang and avr-gcc define them). CDC_COUNT is an\n"
      " * instrumentation hook (cdcsynth's op-count test), empty by default. */\n"
      "#ifndef CDC_COUNT\n#define CDC_COUNT(op) ((void)0)\n#endif\n"
      "/* On an AVR the 64-bit arithmetic inlined at every call does not fit the flash beside a\n"
      " * 6-joint table (measured: puma560, ATmega328P); called, it does. */\n"
      "#if defined(__AVR__) && defined(__GNUC__)\n#define CDC_HELPER __attribute__((noinline)) static\n#else\n"
      "#define CDC_HELPER static\n#endif\n"
      "static cdc_real cdc_sat(int64_t x) {\n"
      "  return x > INT32_MAX ? INT32_MAX : x < INT32_MIN ? INT32_MIN : (cdc_real)x;\n}\n"
      "CDC_HELPER cdc_real cdc_add(cdc_real a, cdc_real b) { CDC_COUNT(add); return cdc_sat((int64_t)a + b); }\n"
      "CDC_HELPER cdc_real cdc_sub(cdc_real a, cdc_real b) { CDC_COUNT(add); return cdc_sat((int64_t)a - b); }\n"
      "CDC_HELPER cdc_real cdc_mul(cdc_real a, cdc_real b) {\n  CDC_COUNT(mul);\n"
      "  return cdc_sat(((int64_t)a * b + ((int64_t)1 << (CDC_FRAC - 1))) >> CDC_FRAC);\n}\n"
      "CDC_HELPER cdc_real cdc_div(cdc_real a, cdc_real b) {\n  CDC_COUNT(div);\n"
      "  if (b == 0) return a >= 0 ? INT32_MAX : INT32_MIN;\n"
      "  return cdc_sat((int64_t)a * ((int64_t)1 << CDC_FRAC) / b);\n}\n"
      "/* k / K for ticks 0 <= k <= K: exact to the last bit (1/K has no exact Q value). */\n"
      "CDC_HELPER cdc_real cdc_tick_fraction(long k, long K) {\n  CDC_COUNT(div);\n"
      "  return (cdc_real)(((int64_t)k << CDC_FRAC) / K);\n}\n";
  if (with_sqrt)
    h += "/* sqrt of a Q value by the bitwise integer square root of a 2^CDC_FRAC (no libm). */\n"
         "CDC_HELPER cdc_real cdc_sqrt(cdc_real a) {\n  uint64_t x, r = 0, bit = (uint64_t)1 << 62;\n"
         "  CDC_COUNT(sqrt);\n  if (a <= 0) return 0;\n  x = (uint64_t)a << CDC_FRAC;\n"
         "  while (bit > x) bit >>= 2;\n  while (bit) {\n    if (x >= r + bit) {\n      x -= r + bit;\n"
         "      r = (r >> 1) + bit;\n    } else {\n      r >>= 1;\n    }\n    bit >>= 2;\n  }\n"
         "  return (cdc_real)r;\n}\n";
  return h + "\n";
}

}  // namespace cdcsynth::codegen
