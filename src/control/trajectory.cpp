#include "cdcsynth/control/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/units.hpp"

namespace cdcsynth {

namespace {

constexpr double kPi = 3.14159265358979323846;

class PointToPoint : public Trajectory {
 public:
  enum class Shape { Cycloidal, Quintic };
  PointToPoint(Shape shape, const VecN& qi, const VecN& qf, double T)
      : shape_(shape), qi_(qi), dq_(qf - qi), T_(T) {}
  TrajectoryPoint at(double t) const override {
    const double u = std::min(std::max(t / T_, 0.0), 1.0);
    double s, ds, dds;  // profile and its derivatives with respect to t
    if (shape_ == Shape::Cycloidal) {
      double sn, cs;
      ::sincos(2 * kPi * u, &sn, &cs);  // one call for the three terms
      s = u - sn / (2 * kPi);
      ds = (1 - cs) / T_;
      dds = 2 * kPi * sn / (T_ * T_);
    } else {
      s = u * u * u * (10 - 15 * u + 6 * u * u);
      ds = 30 * u * u * (1 - u) * (1 - u) / T_;
      dds = 60 * u * (1 - 3 * u + 2 * u * u) / (T_ * T_);
    }
    if (t >= T_ || t <= 0) {
      ds = 0;
      dds = 0;
    }
    return {qi_ + s * dq_, ds * dq_, dds * dq_};
  }
  double duration() const override { return T_; }
  int dof() const override { return static_cast<int>(qi_.size()); }

 private:
  Shape shape_;
  VecN qi_, dq_;
  double T_;
};

// Natural cubic splines through (t_k, q_k), one per joint.
class SplineTrajectory : public Trajectory {
 public:
  SplineTrajectory(std::vector<double> times, std::vector<VecN> values) {
    k_.t = std::move(times), k_.q = std::move(values);
    const std::vector<double>& ts = k_.t;
    const std::vector<VecN>& qs = k_.q;
    const size_t m = ts.size();
    const int n = static_cast<int>(qs[0].size());
    k_.m2.assign(m, VecN::Zero(n));  // second derivatives at the knots
    // Tridiagonal solve (Thomas algorithm) with natural end conditions.
    std::vector<double> c(m, 0.0);
    std::vector<VecN> d(m, VecN::Zero(n));
    for (size_t k = 1; k + 1 < m; ++k) {
      const double h0 = ts[k] - ts[k - 1], h1 = ts[k + 1] - ts[k];
      const double a = h0 / 6, b = (h0 + h1) / 3, cc = h1 / 6;
      const VecN r = (qs[k + 1] - qs[k]) / h1 - (qs[k] - qs[k - 1]) / h0;
      const double denom = b - a * c[k - 1];
      c[k] = cc / denom;
      d[k] = (r - a * d[k - 1]) / denom;
    }
    for (size_t k = m - 2; k >= 1; --k) {
      k_.m2[k] = d[k] - c[k] * k_.m2[k + 1];
      if (k == 1) break;
    }
  }
  TrajectoryPoint at(double t) const override {
    const std::vector<double>& ts = k_.t;
    const std::vector<VecN>& qs = k_.q;
    const std::vector<VecN>& m2 = k_.m2;
    const size_t m = ts.size();
    if (t <= ts.front()) return {qs.front(), slope(0), VecN::Zero(qs[0].size())};
    if (t > ts.back()) {  // after the duration: at rest (at t = T itself, the last segment)
      const int n = static_cast<int>(qs[0].size());
      return {qs.back(), VecN::Zero(n), VecN::Zero(n)};
    }
    size_t k = std::upper_bound(ts.begin(), ts.end(), t) - ts.begin() - 1;
    if (k >= m - 1) k = m - 2;
    const double h = ts[k + 1] - ts[k], A = (ts[k + 1] - t) / h, B = (t - ts[k]) / h;
    TrajectoryPoint p;
    p.q = A * qs[k] + B * qs[k + 1] + ((A * A * A - A) * m2[k] + (B * B * B - B) * m2[k + 1]) * h * h / 6;
    p.qd = (qs[k + 1] - qs[k]) / h - (3 * A * A - 1) / 6 * h * m2[k] + (3 * B * B - 1) / 6 * h * m2[k + 1];
    p.qdd = A * m2[k] + B * m2[k + 1];
    return p;
  }
  double duration() const override { return k_.t.back(); }
  int dof() const override { return static_cast<int>(k_.q[0].size()); }
  const SplineKnots* spline() const override { return &k_; }

 private:
  VecN slope(size_t k) const {
    const double h = k_.t[k + 1] - k_.t[k];
    return (k_.q[k + 1] - k_.q[k]) / h - h / 6 * (2 * k_.m2[k] + k_.m2[k + 1]);
  }
  SplineKnots k_;
};

std::unique_ptr<Trajectory> load_csv(const std::string& path, int dof) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "trajectory.file", "cannot open the file");
  std::vector<double> ts;
  std::vector<VecN> qs;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    auto vals = parse_real_list(line);
    if (!vals) {
      if (ts.empty()) continue;  // a header row
      throw InputError(path, lineno, "trajectory.file", "expected t, q1, ..., q" + std::to_string(dof) + " as numbers");
    }
    if (static_cast<int>(vals->size()) != dof + 1)
      throw InputError(path, lineno, "trajectory.file", "expected " + std::to_string(dof + 1) +
                                                            " columns (t in s, then q in rad), got " +
                                                            std::to_string(vals->size()));
    if (!ts.empty() && !((*vals)[0] > ts.back()))
      throw InputError(path, lineno, "trajectory.file", "times must increase strictly");
    ts.push_back((*vals)[0]);
    VecN q(dof);
    for (int i = 0; i < dof; ++i) q[i] = (*vals)[i + 1];
    qs.push_back(q);
  }
  if (ts.size() < 3) throw InputError(path, lineno, "trajectory.file", "needs at least 3 rows");
  if (ts.front() != 0.0) throw InputError(path, 1, "trajectory.file", "the first time must be 0 s");
  return std::make_unique<SplineTrajectory>(ts, qs);
}

}  // namespace

std::unique_ptr<Trajectory> cycloidal(const VecN& q_init, const VecN& q_final, double T) {
  return std::make_unique<PointToPoint>(PointToPoint::Shape::Cycloidal, q_init, q_final, T);
}

std::unique_ptr<Trajectory> quintic(const VecN& q_init, const VecN& q_final, double T) {
  return std::make_unique<PointToPoint>(PointToPoint::Shape::Quintic, q_init, q_final, T);
}

std::unique_ptr<Trajectory> make_trajectory(const TrajectorySpec& spec, int dof) {
  if (spec.type == "csv") return load_csv(spec.file, dof);
  if (spec.type == "quintic") return quintic(spec.q_init, spec.q_final, spec.duration);
  return cycloidal(spec.q_init, spec.q_final, spec.duration);
}

}  // namespace cdcsynth
