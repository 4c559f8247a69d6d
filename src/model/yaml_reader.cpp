#include "yaml_reader.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "cdcsynth/model/units.hpp"

namespace cdcsynth::yaml {

int Field::line() const {
  if (node_.IsDefined() && node_.Mark().line >= 0) return node_.Mark().line + 1;
  return fallback_line_;
}

void Field::fail(const std::string& message) const {
  throw InputError(file_, line(), path_, message);
}

Field Field::operator[](const std::string& key) const {
  const std::string child_path = path_.empty() ? key : path_ + "." + key;
  if (!is_map()) return Field(file_, YAML::Node(YAML::NodeType::Undefined), child_path, line());
  YAML::Node child = node_[key];
  return Field(file_, child, child_path, line());
}

Field Field::at(size_t i) const {
  return Field(file_, node_[i], path_ + "[" + std::to_string(i) + "]", line());
}

void Field::require() const {
  if (!defined()) fail("missing (required)");
}

void Field::expect_keys(std::initializer_list<const char*> allowed) const {
  if (!is_map()) fail("expected a map of key: value");
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();  // scalar: load_file() checked every key
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      const std::string where = path_.empty() ? key : path_ + "." + key;
      throw InputError(file_, it->first.Mark().line + 1, where,
                       "unknown key; allowed here: " + list);
    }
  }
}

std::string Field::text() const {
  require();
  if (!is_scalar()) fail("expected a single value");
  return node_.Scalar();
}

double Field::real() const {
  const std::string t = text();
  auto v = parse_real(t);
  if (!v) fail("'" + t + "' is not a number");
  return *v;
}

double Field::positive() const {
  const double v = real();
  if (!(v > 0.0)) fail("must be > 0, got " + text());
  return v;
}

double Field::non_negative() const {
  const double v = real();
  if (v < 0.0) fail("must be >= 0, got " + text());
  return v;
}

long Field::integer() const {
  const double v = real();
  if (v != std::floor(v) || std::fabs(v) > 1e15) fail("must be an integer, got " + text());
  return static_cast<long>(v);
}

std::string Field::choice(std::initializer_list<const char*> allowed) const {
  const std::string t = text();
  std::string list;
  for (const char* a : allowed) {
    if (t == a) return t;
    list += (list.empty() ? "" : ", ") + std::string(a);
  }
  fail("'" + t + "' is not allowed; use one of: " + list);
}

std::string Field::choice(const std::vector<std::string>& allowed) const {
  const std::string t = text();
  std::string list;
  for (const std::string& a : allowed) {
    if (t == a) return t;
    list += (list.empty() ? "" : ", ") + a;
  }
  fail("'" + t + "' is not allowed; use one of: " + list);
}

double Field::duration() const {
  const std::string t = text();
  auto v = parse_duration(t);
  if (!v) fail("'" + t + "' is not a duration; write e.g. 10ms, 0.01s or 0.01 (seconds)");
  if (!(*v > 0.0)) fail("must be a positive duration, got " + t);
  return *v;
}

std::vector<double> Field::reals() const {
  require();
  if (!node_.IsSequence()) fail("expected a list of numbers, e.g. [0.4, -0.1, 0.2]");
  std::vector<double> out;
  for (size_t i = 0; i < node_.size(); ++i) out.push_back(at(i).real());
  return out;
}

std::vector<double> Field::reals(size_t n) const {
  std::vector<double> v = reals();
  if (v.size() != n)
    fail("expected " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
  return v;
}

std::vector<double> Field::durations() const {
  require();
  std::vector<double> out;
  if (node_.IsSequence()) {
    for (size_t i = 0; i < node_.size(); ++i) out.push_back(at(i).duration());
    if (out.empty()) fail("expected at least one duration");
  } else {
    out.push_back(duration());
  }
  return out;
}

VecN Field::vec_n(int n) const {
  require();
  VecN v(n);
  if (node_.IsScalar()) {
    v.setConstant(real());
    return v;
  }
  const std::vector<double> r = reals(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) v[i] = r[i];
  return v;
}

Vec3 Field::vec3() const {
  const std::vector<double> r = reals(3);
  return Vec3(r[0], r[1], r[2]);
}

Mat3 Field::inertia() const {
  require();
  if (!node_.IsSequence())
    fail("expected [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] or a 3x3 list, in kg m^2");
  Mat3 I;
  if (node_.size() == 6) {
    const std::vector<double> r = reals(6);
    I << r[0], r[3], r[4], r[3], r[1], r[5], r[4], r[5], r[2];
  } else if (node_.size() == 3 && node_[0].IsSequence()) {
    for (int i = 0; i < 3; ++i) {
      const std::vector<double> row = at(i).reals(3);
      for (int j = 0; j < 3; ++j) I(i, j) = row[j];
    }
    if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + I.cwiseAbs().maxCoeff()))
      fail("the inertia tensor must be symmetric");
  } else {
    fail("expected [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] or a 3x3 list, in kg m^2; got " +
         std::to_string(node_.size()) + " elements");
  }
  Eigen::SelfAdjointEigenSolver<Mat3> es(I);
  const double lmin = es.eigenvalues().minCoeff();
  if (lmin < -1e-12 * (1.0 + I.cwiseAbs().maxCoeff())) {
    std::ostringstream os;
    os << "the inertia tensor is not positive semi-definite (smallest eigenvalue " << lmin
       << " kg m^2); an inertia about the centre of mass has eigenvalues >= 0";
    fail(os.str());
  }
  return I;
}

namespace {

// Every map key is a scalar and appears once (yaml-cpp keeps duplicates and its lookup
// returns the first: two `gains:` maps would silently drop the second). Aliased nodes are
// visited each time they are used, so `visited` caps the work an alias bomb can cause.
void check_keys(const std::string& file, const YAML::Node& node, const std::string& path, long& visited) {
  if (++visited > kMaxNodes)
    throw InputError(file, node.Mark().line + 1, path,
                     "more than " + std::to_string(kMaxNodes) + " YAML nodes (aliases included); a spec is much smaller");
  if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i) check_keys(file, node[i], path + "[" + std::to_string(i) + "]", visited);
  } else if (node.IsMap()) {
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const int line = it->first.Mark().line + 1;
      if (!it->first.IsScalar())
        throw InputError(file, line, path, "a key must be a plain name (a scalar), not a list or a map");
      const std::string key = it->first.Scalar();
      const std::string where = path.empty() ? key : path + "." + key;
      if (!seen.insert(key).second)
        throw InputError(file, line, where, "duplicate key; each key may appear once in a map");
      check_keys(file, it->second, where, visited);
    }
  }
}

// yaml-cpp parses flow collections recursively: `[[[[...` a million deep overflows the
// stack. Every [ and { is counted before parsing, quoted or not (an over-count only
// refuses a spec whose text holds dozens of unbalanced brackets).
void check_nesting(const std::string& file, const std::string& text) {
  int depth = 0, line = 1;
  size_t prefix = 0;  // block nesting: indentation and `- `, `? `, `: ` indicators opening the line
  bool in_prefix = true;
  for (const char c : text) {
    if (c == '\n') ++line, prefix = 0, in_prefix = true;
    else if (in_prefix && (c == ' ' || c == '\t' || c == '-' || c == '?' || c == ':')) {
      if (++prefix > kMaxIndent)
        throw InputError(file, line, "", "indented or nested deeper than " + std::to_string(kMaxIndent) + " columns");
    } else {
      in_prefix = false;
    }
    if (c == '[' || c == '{') {
      if (++depth > kMaxDepth)
        throw InputError(file, line, "", "lists and maps nested deeper than " + std::to_string(kMaxDepth) + " levels");
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

}  // namespace

Field load_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (ss.str().size() > kMaxFileBytes)
    throw InputError(path, 0, "", "larger than " + std::to_string(kMaxFileBytes / 1000000) + " MB; not a spec");
  return parse_text(path, ss.str());
}

Field parse_text(const std::string& path, const std::string& text) {
  check_nesting(path, text);
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) throw InputError(path, 1, "", "a spec must be a YAML map of key: value");
    long visited = 0;
    check_keys(path, root, "", visited);
    return Field(path, root, "", 1);
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
}

}  // namespace cdcsynth::yaml
