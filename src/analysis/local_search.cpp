#include "local_search.hpp"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <nlopt.hpp>

namespace cdcsynth {
namespace {

// Ipopt 3.11 with MUMPS is not thread-safe (MUMPS keeps global state): every Ipopt call in
// the program runs under this one mutex. Sampling and NLopt run in parallel around it.
std::mutex& ipopt_mutex() {
  static std::mutex m;
  return m;
}

// The objective as the optimisers call it: counted, scaled to values of order 1, and
// tracking the best feasible point it has seen.
struct Tracked {
  Objective& objective;
  const NormalisedSet& space;
  double scale;
  long max_evals, evals = 0;
  std::vector<double> best_z;
  double best = -1;

  double operator()(const double* z) {
    ++evals;
    const double v = objective.value(z);
    if (v > best && space.feasible(z)) {
      best = v;
      best_z.assign(z, z + space.free());
    }
    return v / scale;
  }
};

class BallProblem : public Ipopt::TNLP {
 public:
  BallProblem(Tracked& f, std::vector<double> z0) : f_(f), z0_(std::move(z0)) {}
  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = f_.space.free();
    m = static_cast<Ipopt::Index>(f_.space.balls.size());
    nnz_jac = 0;
    for (const auto& b : f_.space.balls) nnz_jac += static_cast<Ipopt::Index>(b.size());
    nnz_h = 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    for (int j = 0; j < n; ++j) xl[j] = f_.space.z_lower[j], xu[j] = 1.0;
    for (int i = 0; i < m; ++i) gl[i] = -1e19, gu[i] = 1.0;
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    std::copy(z0_.begin(), z0_.begin() + n, x);
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Number& obj) override {
    obj = -f_(z);  // Ipopt minimises
    return std::isfinite(obj);
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* z, bool, Ipopt::Number* grad) override {
    // Central differences, one-sided at a bound; the step is in normalised units.
    std::vector<double> w(z, z + n);
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6, lo = f_.space.z_lower[j];
      const double a = std::max(lo, z[j] - h), b = std::min(1.0, z[j] + h);
      w[j] = b;
      const double fb = f_(w.data());
      w[j] = a;
      const double fa = f_(w.data());
      w[j] = z[j];
      grad[j] = b > a ? -(fb - fa) / (b - a) : 0.0;
    }
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Index m, Ipopt::Number* g) override {
    for (int i = 0; i < m; ++i) {
      g[i] = 0;
      for (int j : f_.space.balls[i]) g[i] += z[j] * z[j];
    }
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* z, bool, Ipopt::Index m, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    int k = 0;
    for (int i = 0; i < m; ++i)
      for (int j : f_.space.balls[i]) {
        if (values) values[k] = 2 * z[j];
        else rows[k] = i, cols[k] = j;
        ++k;
      }
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    return f_.evals < f_.max_evals;  // false stops Ipopt: the budget is spent
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* z,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    final_.assign(z, z + n);
  }
  std::vector<double> final_;

 private:
  Tracked& f_;
  std::vector<double> z0_;
};

void run_ipopt(Tracked& f, const std::vector<double>& z0) {
  std::lock_guard<std::mutex> lock(ipopt_mutex());
  Ipopt::SmartPtr<BallProblem> problem = new BallProblem(f, z0);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetNumericValue("tol", 1e-10);
  app->Options()->SetNumericValue("acceptable_tol", 1e-8);
  app->Options()->SetIntegerValue("max_iter", 200);
  if (app->Initialize() != Ipopt::Solve_Succeeded) return;
  app->OptimizeTNLP(problem);
  if (!problem->final_.empty()) {  // project the final iterate and count it if better
    std::vector<double> z = problem->final_;
    f.space.project(z.data());
    f(z.data());
  }
}

// The radial map between the cube [-1,1]^m and the unit ball, per ball group.
void cube_to_ball(const NormalisedSet& space, double* w) {
  for (const auto& b : space.balls) {
    double inf = 0, two = 0;
    for (int j : b) inf = std::max(inf, std::fabs(w[j])), two += w[j] * w[j];
    const double f = two > 0 ? inf / std::sqrt(two) : 0.0;
    for (int j : b) w[j] *= f;
  }
}

void ball_to_cube(const NormalisedSet& space, double* z) {
  for (const auto& b : space.balls) {
    double inf = 0, two = 0;
    for (int j : b) inf = std::max(inf, std::fabs(z[j])), two += z[j] * z[j];
    const double f = inf > 0 ? std::sqrt(two) / inf : 0.0;
    for (int j : b) z[j] *= f;
  }
}

struct RadialObjective {
  Tracked& f;
  std::vector<double> z;
  double operator()(const double* w) {
    std::copy(w, w + f.space.free(), z.begin());
    cube_to_ball(f.space, z.data());
    return f(z.data());
  }
};

void run_bobyqa(Tracked& f, const std::vector<double>& z0) {
  const int n = f.space.free();
  nlopt::opt opt(nlopt::LN_BOBYQA, n);
  opt.set_lower_bounds(f.space.z_lower);
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  RadialObjective radial{f, std::vector<double>(n)};
  opt.set_max_objective(
      [](unsigned, const double* w, double*, void* data) {
        return (*static_cast<RadialObjective*>(data))(w);
      },
      &radial);
  opt.set_maxeval(static_cast<int>(std::max(1L, f.max_evals)));
  opt.set_xtol_rel(1e-12);
  opt.set_ftol_rel(1e-15);
  std::vector<double> z = z0;
  ball_to_cube(f.space, z.data());
  double value = 0;
  try {
    opt.optimize(z, value);
  } catch (const std::exception&) {
    // roundoff-limited or similar: the best point seen is kept by the objective
  }
}

}  // namespace

LocalSearchResult refine_locally(Objective& objective, const std::vector<double>& z0, long max_evals,
                                 LocalMethod method) {
  const NormalisedSet& set = objective.set();
  Tracked f{objective, set, 1.0, max_evals};
  f.scale = std::max(1e-300, f(z0.data()));  // work with values of order 1
  if (method == LocalMethod::Ipopt && !set.balls.empty()) run_ipopt(f, z0); else run_bobyqa(f, z0);
  LocalSearchResult out;
  out.evaluations = f.evals;
  // No best point: no feasible point had a number for a value (the disturbance was NaN
  // everywhere the search looked, e.g. a neighbourhood whose radius overflows).
  if (!f.best_z.empty()) out.z = f.best_z, out.value = f.best;
  return out;
}

}  // namespace cdcsynth
