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

/// Formats seconds with a readable unit: 0.01 -> "10 ms", 2 -> "2 s".
std::string format_duration(double seconds);

}  // namespace cdcsynth
