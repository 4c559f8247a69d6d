#pragma once
// Error types shared by every layer. The CLI maps them to exit codes:
// InputError -> 2 (bad input or usage), NumericalError -> 3.
#include <stdexcept>
#include <string>

namespace cdcsynth {

/// Bad input. what() reads `FILE:LINE: field: what is wrong and what is allowed`;
/// file and line are omitted when the input did not come from a file (a command-line option).
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, std::string field, std::string message);
  InputError(std::string field, std::string message);  // no file (command-line option)
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int line_ = 0;
  std::string field_;
  std::string message_;
};

/// A numerical failure: a diverged simulation, a failed optimisation, a singular matrix.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cdcsynth
