// Google Benchmark: RNEA, mass matrix (CRBA) and forward dynamics for paper3dof and
// puma560; with DART found at configure time (Debian's libdart-dev), DART 6's inverse
// and forward dynamics of the same Puma in the same process as the baseline.
//   build/dynamics_bench --benchmark_filter=puma
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "cdcsynth/dynamics/algorithms.hpp"
#include "cdcsynth/dynamics/forward_kernel.hpp"
#include "cdcsynth/model/spec.hpp"

#ifdef CDCSYNTH_HAVE_DART
#include "baseline/dart_puma.hpp"
#endif

using namespace cdcsynth;

namespace {

struct Fixture {
  RobotDescription robot;
  Model model;
  std::vector<VecN> q, v, a;
  explicit Fixture(const std::string& spec) {
    const Spec s = load_spec(std::string(CDCSYNTH_SOURCE_DIR) + "/specs/" + spec);
    robot = s.robot;
    model = build_model(robot);
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-2, 2);
    for (int k = 0; k < 64; ++k) {
      VecN x(model.n), y(model.n), z(model.n);
      for (int i = 0; i < model.n; ++i) {
        x[i] = u(rng);
        y[i] = u(rng);
        z[i] = u(rng);
      }
      q.push_back(x);
      v.push_back(y);
      a.push_back(z);
    }
  }
};

const Fixture& fixture(const std::string& spec) {
  static Fixture paper("paper3dof.yaml"), puma("puma560.yaml");
  return spec == "puma560" ? puma : paper;
}

void rnea_bench(benchmark::State& st, const std::string& spec) {
  const Fixture& f = fixture(spec);
  Data data(f.model.n);
  size_t k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(rnea(f.model, data, f.q[k & 63], f.v[k & 63], f.a[k & 63]).data());
    ++k;
  }
}

void mass_matrix_bench(benchmark::State& st, const std::string& spec) {
  const Fixture& f = fixture(spec);
  Data data(f.model.n);
  size_t k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(mass_matrix(f.model, data, f.q[k & 63]).data());
    ++k;
  }
}

void forward_bench(benchmark::State& st, const std::string& spec) {
  const Fixture& f = fixture(spec);
  Data data(f.model.n);
  size_t k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(forward_dynamics(f.model, data, f.q[k & 63], f.v[k & 63], f.a[k & 63]).data());
    ++k;
  }
}

// The simulation's specialised kernel (forward_kernel.hpp): the same function as
// forward_bench, the generic engine being the baseline in the same process.
void kernel_forward_bench(benchmark::State& st, const std::string& spec) {
  const Fixture& f = fixture(spec);
  const ForwardKernel kernel(f.model);
  double ddq[kMaxDof];
  size_t k = 0;
  for (auto _ : st) {
    kernel.acceleration(f.q[k & 63].data(), f.v[k & 63].data(), f.a[k & 63].data(), ddq);
    benchmark::DoNotOptimize(ddq);
    ++k;
  }
}

BENCHMARK_CAPTURE(rnea_bench, paper3dof_rnea, std::string("paper3dof"));
BENCHMARK_CAPTURE(mass_matrix_bench, paper3dof_mass_matrix, std::string("paper3dof"));
BENCHMARK_CAPTURE(forward_bench, paper3dof_forward, std::string("paper3dof"));
BENCHMARK_CAPTURE(kernel_forward_bench, paper3dof_kernel_forward, std::string("paper3dof"));
BENCHMARK_CAPTURE(rnea_bench, puma560_rnea, std::string("puma560"));
BENCHMARK_CAPTURE(mass_matrix_bench, puma560_mass_matrix, std::string("puma560"));
BENCHMARK_CAPTURE(forward_bench, puma560_forward, std::string("puma560"));
BENCHMARK_CAPTURE(kernel_forward_bench, puma560_kernel_forward, std::string("puma560"));

#ifdef CDCSYNTH_HAVE_DART
// The same Puma built in DART from our description (body frames, z axes, inertias).
struct DartPuma {
  void* robot;
  DartPuma() {
    const RobotDescription& r = fixture("puma560").robot;
    std::vector<dart_baseline::BodyArrays> b(r.dof());
    for (int i = 0; i < r.dof(); ++i) {
      const Body& x = r.bodies[i];
      for (int k = 0; k < 9; ++k) {
        b[i].R[k] = x.placement.R(k / 3, k % 3);
        b[i].inertia[k] = x.inertia(k / 3, k % 3);
      }
      for (int k = 0; k < 3; ++k) {
        b[i].p[k] = x.placement.p[k];
        b[i].com[k] = x.com[k];
      }
      b[i].mass = x.mass;
    }
    robot = dart_baseline::create(b.data(), r.dof(), r.gravity.data());
  }
  ~DartPuma() { dart_baseline::destroy(robot); }
};

void dart_rnea_bench(benchmark::State& st) {
  const Fixture& f = fixture("puma560");
  DartPuma dart;
  // Cross-check once: DART's inverse dynamics equals ours (its 1e-9 kg on link 1 aside).
  Data data(6);
  double tau[6];
  dart_baseline::inverse_dynamics(dart.robot, f.q[0].data(), f.v[0].data(), f.a[0].data(), tau);
  const VecN ours = rnea(f.model, data, f.q[0], f.v[0], f.a[0]);
  double diff = 0;
  for (int i = 0; i < 6; ++i) diff = std::max(diff, std::abs(tau[i] - ours[i]));
  st.counters["max_diff_Nm"] = diff;
  size_t k = 0;
  for (auto _ : st) {
    dart_baseline::inverse_dynamics(dart.robot, f.q[k & 63].data(), f.v[k & 63].data(),
                                    f.a[k & 63].data(), tau);
    benchmark::DoNotOptimize(tau);
    ++k;
  }
}

void dart_forward_bench(benchmark::State& st) {
  const Fixture& f = fixture("puma560");
  DartPuma dart;
  double ddq[6];
  size_t k = 0;
  for (auto _ : st) {
    dart_baseline::forward_dynamics(dart.robot, f.q[k & 63].data(), f.v[k & 63].data(),
                                    f.a[k & 63].data(), ddq);
    benchmark::DoNotOptimize(ddq);
    ++k;
  }
}

BENCHMARK(dart_rnea_bench)->Name("dart_puma560_rnea");
BENCHMARK(dart_forward_bench)->Name("dart_puma560_forward");
#endif

}  // namespace

BENCHMARK_MAIN();
