#pragma once
// Quantities with units on the command line and in spec files: "10ms", "0.01s", "2 s", "5us".
#include <optional>
#include <string>
#include <vector>

#include "cdcsynth/io/output.hpp"  // format_number

namespace cdcsynth {

/// Parses a duration; a bare number is in seconds. Returns nullopt when the text is not
/// a number followed by one of s, ms, us (µs), min.
std::optional<double> parse_duration(const std::string& text);

/// Parses a plain real number (the whole text must be consumed).
std::optional<double> parse_real(const std::string& text);

/// "0.4,-0.1,0.2" -> {0.4, -0.1, 0.2}; nullopt on any malformed element.
std::optional<std::vector<double>> parse_real_list(const std::string& text);

/// A period of the multi-rate schedule (T_beta, T_gamma, a duration) as a whole number of
/// feedback ticks T_alpha.
struct TickPeriod {
  long ticks = 1;
  double seconds = 0.0;
};

/// What is wrong with `period` as a positive integer multiple of T_alpha (to 1e-9
/// relative), or "" when nothing is: the one wording of this check, whichever option or
/// spec field the period came from.
std::string tick_period_problem(double period, double talpha);

/// T / T_alpha as an integer; throws InputError naming `option` (the spec field or the
/// command-line option the period came from) when tick_period_problem() finds a problem.
TickPeriod tick_period(double period, double talpha, const std::string& option);

/// Formats seconds with a readable unit: 0.01 -> "10 ms", 2 -> "2 s".
std::string format_duration(double seconds);

}  // namespace cdcsynth
