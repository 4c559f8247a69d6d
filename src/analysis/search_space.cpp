#include "search_space.hpp"

#include <algorithm>
#include <cmath>

namespace cdcsynth {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

SearchSpace::SearchSpace(const DisturbanceProblem& problem, const Neighbourhood& nb, double g,
                         BoundKind k)
    : pr(&problem), kind(k), gamma(g) {
  const int n = pr->n;
  needs_n = kind == BoundKind::N || kind == BoundKind::N_inf;
  infinity = kind == BoundKind::N_inf || kind == BoundKind::M_inf;
  if (infinity) {
    scale_e = nb.box_e, scale_edot = nb.box_edot;
    e_torus = scale_e.minCoeff() >= kPi;
  } else if (nb.joint_ball) {
    scale_e = VecN::Constant(n, nb.radius_state), scale_edot = scale_e;
    e_torus = nb.radius_state >= kPi * std::sqrt(double(n));
  } else {
    scale_e = VecN::Constant(n, nb.radius_e), scale_edot = VecN::Constant(n, nb.radius_edot);
    e_torus = nb.radius_e >= kPi * std::sqrt(double(n));
  }
  if (e_torus) {
    // Every configuration is reached with e in [-pi, pi]^n (the dynamics are 2 pi periodic);
    // shrinking the e' radius by ||e||max keeps [e; e'] inside a joint ball.
    if (!infinity && nb.joint_ball)
      scale_edot *= std::sqrt(std::max(0.0, 1.0 - n * kPi * kPi / (nb.radius_state * nb.radius_state)));
    scale_e = VecN::Constant(n, kPi);
  }
  const SearchLayout at = pr->layout();
  auto add = [&](int full, double lower) {
    full_index.push_back(full);
    z_lower.push_back(lower);
    return free() - 1;
  };
  add(SearchLayout::time(), 0.0);
  std::vector<int> ze, zed, zs;
  for (int i = 0; i < n; ++i) ze.push_back(add(at.e() + i, -1.0));
  if (needs_n) {
    for (int i = 0; i < n; ++i) zed.push_back(add(at.edot() + i, -1.0));
    for (int i = 0; i < n; ++i) zs.push_back(add(at.s() + i, -1.0));
  }
  std::vector<int> rest;
  for (int j = 0; j < pr->p; ++j) rest.push_back(add(at.relative() + j, -1.0));
  if (pr->uncertainty.payload_max > pr->uncertainty.payload_min) rest.push_back(add(at.payload(), 0.0));
  if (infinity) {
    for (auto* g2 : {&ze, &zed, &zs}) box_free.insert(box_free.end(), g2->begin(), g2->end());
  } else {
    if (e_torus) {
      box_free.insert(box_free.end(), ze.begin(), ze.end());
      if (needs_n) balls.push_back(zed);
    } else if (nb.joint_ball) {
      std::vector<int> joint = ze;
      joint.insert(joint.end(), zed.begin(), zed.end());
      balls.push_back(joint);
    } else {
      balls.push_back(ze);
      if (needs_n) balls.push_back(zed);
    }
    if (needs_n) balls.push_back(zs);
  }
  box_free.insert(box_free.end(), rest.begin(), rest.end());
}

int SearchSpace::cube_dimension() const {
  int d = 1 + static_cast<int>(box_free.size());
  for (const auto& b : balls) d += static_cast<int>(b.size() + b.size() % 2) + 1;
  return d;
}

void SearchSpace::from_cube(const double* u, double* x) const {
  double z[4 * kMaxDof + kMaxParameters + 4];
  int c = 0;
  z[0] = 0;
  const double t = u[c++] * pr->duration;
  for (const auto& b : balls) {
    // Box-Muller pairs give a uniform direction; radius 1 for u < 1/2, else volume-uniform.
    const int m = static_cast<int>(b.size());
    double norm2 = 0, g[2 * kMaxDof + 2];
    for (int i = 0; i < m; i += 2) {
      const double r = std::sqrt(-2.0 * std::log(1.0 - u[c])), a = 2 * kPi * u[c + 1];
      g[i] = r * std::cos(a), g[i + 1] = r * std::sin(a);
      c += 2;
    }
    for (int i = 0; i < m; ++i) norm2 += g[i] * g[i];
    const double ur = u[c++];
    const double radius = ur < 0.5 ? 1.0 : std::pow(2 * (ur - 0.5), 1.0 / m);
    const double f = norm2 > 0 ? radius / std::sqrt(norm2) : 0.0;
    for (int i = 0; i < m; ++i) z[b[i]] = g[i] * f;
  }
  for (int j : box_free) {
    const double v = u[c++], lo = z_lower[j];
    z[j] = v < 0.25 ? lo : v >= 0.75 ? 1.0 : lo + (1.0 - lo) * 2 * (v - 0.25);
  }
  to_full(z, t, t, x);
}

void SearchSpace::to_full(const double* z, double t_lo, double t_hi, double* x) const {
  const SearchLayout at = pr->layout();
  const UncertaintySet& u = pr->uncertainty;
  std::fill(x, x + at.size(), 0.0);
  for (int j = 0; j < free(); ++j) {
    const int f = full_index[j];
    const SearchLayout::Slot slot = at.at(f);
    double v = 0;
    switch (slot.group) {
      case SearchLayout::Group::Time: v = t_lo + z[j] * (t_hi - t_lo); break;
      case SearchLayout::Group::E: v = scale_e[slot.k] * z[j]; break;
      case SearchLayout::Group::Edot: v = scale_edot[slot.k] * z[j]; break;
      case SearchLayout::Group::S: v = gamma * z[j]; break;
      case SearchLayout::Group::Relative: v = u.parameters[slot.k].bound * z[j]; break;
      case SearchLayout::Group::Payload: v = u.payload_min + z[j] * (u.payload_max - u.payload_min); break;
    }
    x[f] = v;
  }
  if (u.payload_max <= u.payload_min) x[at.payload()] = u.payload_min;
}

void SearchSpace::to_z(const double* x, double t_lo, double t_hi, double* z) const {
  const SearchLayout at = pr->layout();
  const UncertaintySet& u = pr->uncertainty;
  for (int j = 0; j < free(); ++j) {
    const int f = full_index[j];
    const SearchLayout::Slot slot = at.at(f);
    const double v = x[f];
    switch (slot.group) {
      case SearchLayout::Group::Time: z[j] = t_hi > t_lo ? (v - t_lo) / (t_hi - t_lo) : 0.0; break;
      case SearchLayout::Group::E: z[j] = v / scale_e[slot.k]; break;
      case SearchLayout::Group::Edot: z[j] = v / scale_edot[slot.k]; break;
      case SearchLayout::Group::S: z[j] = v / gamma; break;
      case SearchLayout::Group::Relative: z[j] = v / u.parameters[slot.k].bound; break;
      case SearchLayout::Group::Payload: z[j] = (v - u.payload_min) / (u.payload_max - u.payload_min); break;
    }
  }
}

void NormalisedSet::project(double* z) const {
  for (int j = 0; j < free(); ++j) z[j] = std::clamp(z[j], z_lower[j], 1.0);
  for (const auto& b : balls) {
    double s = 0;
    for (int j : b) s += z[j] * z[j];
    if (s > 1.0) {
      const double f = (1.0 - 1e-15) / std::sqrt(s);
      for (int j : b) z[j] *= f;
    }
  }
}

bool NormalisedSet::feasible(const double* z) const {
  for (int j = 0; j < free(); ++j)
    if (z[j] < z_lower[j] || z[j] > 1.0) return false;
  for (const auto& b : balls) {
    double s = 0;
    for (int j : b) s += z[j] * z[j];
    if (s > 1.0) return false;
  }
  return true;
}

double SearchSpace::value(const DisturbanceValue& v) const {
  switch (kind) {
    case BoundKind::N: return v.norm_n;
    case BoundKind::M: return v.norm_dD;
    case BoundKind::N_inf: return v.sum_n;
    case BoundKind::M_inf: return v.sum_dD;
  }
  return 0;
}

CellObjective::CellObjective(const SearchSpace& space, DisturbanceEvaluator& evaluator, int sample)
    : space_(space), ev_(evaluator), sample_(sample), x_(space.pr->dimension()) {
  const DisturbanceProblem& pr = *space.pr;
  t_lo_ = pr.sample_time(sample);
  t_hi_ = std::max(t_lo_, std::min(pr.sample_time(sample + 1), pr.duration));
}

double CellObjective::value(const double* z) {
  space_.to_full(z, t_lo_, t_hi_, x_.data());
  return space_.value(ev_.evaluate(x_.data(), sample_, space_.needs_n, space_.kind == BoundKind::M));
}

std::vector<double> CellObjective::z_of(const std::vector<double>& x) const {
  std::vector<double> z(space_.free());
  space_.to_z(x.data(), t_lo_, t_hi_, z.data());
  space_.project(z.data());
  return z;
}

std::vector<double> CellObjective::x_of(const std::vector<double>& z) const {
  std::vector<double> x(space_.pr->dimension());
  space_.to_full(z.data(), t_lo_, t_hi_, x.data());
  return x;
}

}  // namespace cdcsynth
