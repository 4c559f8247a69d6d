#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {

namespace {
std::string format(const std::string& file, int line, const std::string& field,
                   const std::string& message) {
  std::string out;
  if (!file.empty()) out += file + ":" + (line > 0 ? std::to_string(line) + ":" : "") + " ";
  if (!field.empty()) out += field + ": ";
  return out + message;
}
}  // namespace

InputError::InputError(std::string file, int line, std::string field, std::string message)
    : std::runtime_error(format(file, line, field, message)),
      file_(std::move(file)), line_(line), field_(std::move(field)), message_(std::move(message)) {}

InputError::InputError(std::string field, std::string message)
    : InputError(std::string(), 0, std::move(field), std::move(message)) {}

}  // namespace cdcsynth
