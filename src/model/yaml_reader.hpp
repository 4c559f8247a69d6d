#pragma once
// Typed access to a YAML node that remembers where it came from, so that every error
// reads `FILE:LINE: field: what is wrong and what is allowed`. Private to src/model.
#include <yaml-cpp/yaml.h>

#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/robot.hpp"

namespace cdcsynth::yaml {

class Field {
 public:
  Field(std::string file, YAML::Node node, std::string path, int fallback_line)
      : file_(std::move(file)), node_(std::move(node)), path_(std::move(path)),
        fallback_line_(fallback_line) {}

  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  int line() const;  // 1-based
  bool defined() const { return node_.IsDefined() && !node_.IsNull(); }
  // A missing key gives an invalid yaml-cpp node, on which every other call throws.
  bool is_map() const { return node_.IsDefined() && node_.IsMap(); }
  bool is_sequence() const { return node_.IsDefined() && node_.IsSequence(); }
  bool is_scalar() const { return node_.IsDefined() && node_.IsScalar(); }
  const YAML::Node& node() const { return node_; }

  [[noreturn]] void fail(const std::string& message) const;

  /// Child of a map; `child.defined()` is false when the key is absent.
  Field operator[](const std::string& key) const;
  /// Element of a sequence.
  Field at(size_t i) const;
  size_t size() const { return node_.IsDefined() ? node_.size() : 0; }

  /// Rejects keys not in `allowed` (naming the allowed ones), and requires a map.
  void expect_keys(std::initializer_list<const char*> allowed) const;
  void require() const;  // fails with "missing" when not defined

  double real() const;
  double real_or(double fallback) const { return defined() ? real() : fallback; }
  double positive() const;
  double non_negative() const;
  long integer() const;
  std::string text() const;
  std::string text_or(const std::string& fallback) const { return defined() ? text() : fallback; }
  std::string choice(std::initializer_list<const char*> allowed) const;
  std::string choice(const std::vector<std::string>& allowed) const;
  double duration() const;  // "10ms", "0.01 s", 0.01
  std::vector<double> reals() const;            // a sequence of numbers
  std::vector<double> reals(size_t n) const;    // exactly n numbers
  std::vector<double> durations() const;        // a duration or a sequence of them
  VecN vec_n(int n) const;                      // n numbers, or one number broadcast to n
  Vec3 vec3() const;
  Mat3 inertia() const;  // [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] or a 3x3 nested list

 private:
  std::string file_;
  YAML::Node node_;
  std::string path_;
  int fallback_line_;
};

/// A spec's YAML nodes (aliases counted each time used) and bytes, at most.
constexpr long kMaxNodes = 1'000'000;
constexpr size_t kMaxFileBytes = 16'000'000;
constexpr int kMaxDepth = 64;       // [ and { nested
constexpr size_t kMaxIndent = 1000;  // a line's leading blanks and - ? : indicators

/// Parses a YAML file; a syntax error, a non-scalar or duplicate key becomes an InputError
/// with its line.
Field load_file(const std::string& path);
/// The same for text already read (`path` names it in messages).
Field parse_text(const std::string& path, const std::string& text);

}  // namespace cdcsynth::yaml
