#include "cdcsynth/model/units.hpp"

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/limits.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace cdcsynth {

std::optional<double> parse_real(const std::string& text) {
  if (text.empty()) return std::nullopt;
  const char* begin = text.c_str();
  char* end = nullptr;
  double v = std::strtod(begin, &end);
  while (*end == ' ') ++end;
  if (end == begin || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<double> parse_duration(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  double v = std::strtod(begin, &end);
  if (end == begin || !std::isfinite(v)) return std::nullopt;
  std::string unit(end);
  while (!unit.empty() && unit.front() == ' ') unit.erase(unit.begin());
  while (!unit.empty() && unit.back() == ' ') unit.pop_back();
  if (unit.empty() || unit == "s") return v;
  if (unit == "ms") return v * 1e-3;
  if (unit == "us" || unit == "\xC2\xB5s") return v * 1e-6;
  if (unit == "min") return v * 60.0;
  return std::nullopt;
}

std::optional<std::vector<double>> parse_real_list(const std::string& text) {
  std::vector<double> out;
  std::string item;
  for (size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == ',') {
      auto v = parse_real(item);
      if (!v) return std::nullopt;
      out.push_back(*v);
      item.clear();
    } else {
      item += text[i];
    }
  }
  return out;
}

std::string format_duration(double seconds) {
  char buf[64];
  double a = std::fabs(seconds);
  if (a != 0 && a < 1e-3)
    std::snprintf(buf, sizeof buf, "%g us", seconds * 1e6);
  else if (a != 0 && a < 1.0)
    std::snprintf(buf, sizeof buf, "%g ms", seconds * 1e3);
  else
    std::snprintf(buf, sizeof buf, "%g s", seconds);
  return buf;
}

std::string tick_period_problem(double period, double talpha) {
  const double ratio = period / talpha;
  const double whole = std::round(ratio);
  if (!(period > 0) || !(whole >= 1) || std::fabs(ratio - whole) > 1e-9 * ratio)
    return format_duration(period) + " is not a positive integer multiple of T_alpha = " + format_duration(talpha);
  return "";
}

TickPeriod tick_period(double period, double talpha, const std::string& option) {
  const std::string problem = tick_period_problem(period, talpha);
  if (!problem.empty()) throw InputError(option, problem);
  return {checked_count(period / talpha, limits::kMaxTicks, option,
                        "the number of T_alpha ticks in " + format_duration(period), 'r'),
          period};
}

}  // namespace cdcsynth
