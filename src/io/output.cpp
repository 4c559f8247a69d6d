#include "cdcsynth/io/output.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "cdcsynth/io/errors.hpp"

namespace cdcsynth {

void write_file_atomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path tmp = target.parent_path() /
                       ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError("output", "cannot write " + path + " (is the folder there and writable?)");
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InputError("output", "writing " + path + " failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError("output", "cannot move the finished file into " + path);
  }
}

namespace {
// Round-off below 1e-13 of the largest entry prints as 0 (it is not information).
double clean(double x, double scale) { return std::fabs(x) < 1e-13 * scale ? 0.0 : x; }
}  // namespace

std::string format_vector(const Eigen::Ref<const Eigen::VectorXd>& v, int digits) {
  const double scale = v.size() ? v.cwiseAbs().maxCoeff() : 0.0;
  std::ostringstream os;
  os.precision(digits);
  os << "[";
  for (int i = 0; i < v.size(); ++i) os << (i ? ", " : "") << clean(v[i], scale);
  os << "]";
  return os.str();
}

std::string format_matrix(const Eigen::Ref<const Eigen::MatrixXd>& m, int digits, const std::string& indent) {
  const double scale = m.size() ? m.cwiseAbs().maxCoeff() : 0.0;
  std::ostringstream os;
  for (int i = 0; i < m.rows(); ++i) {
    os << indent;
    for (int j = 0; j < m.cols(); ++j) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%*.*g", digits + 8, digits, clean(m(i, j), scale));
      os << buf;
    }
    os << "\n";
  }
  return os.str();
}

std::string format_number(double value, int digits) {
  std::ostringstream o;
  o.precision(digits);
  o << value;
  return o.str();
}

void markdown_row(std::ostream& o, const std::vector<std::string>& cells) {
  o << "|";
  for (const std::string& c : cells) o << " " << c << " |";
  o << "\n";
}

void markdown_table_head(std::ostream& o, const std::vector<std::string>& cells) {
  markdown_row(o, cells);
  o << "|";
  for (size_t i = 0; i < cells.size(); ++i) o << "---|";
  o << "\n";
}

}  // namespace cdcsynth
