#pragma once
// DART 6 baseline for bench/dynamics_bench.cpp behind a plain-array interface: this
// translation unit is compiled for generic x86-64 like Debian's libdart, so no Eigen type
// crosses between it and our -march=native code.
namespace dart_baseline {

struct BodyArrays {
  double R[9];        // placement rotation, row-major
  double p[3];        // placement translation, m
  double mass;        // kg
  double com[3];      // m, body frame
  double inertia[9];  // kg m^2 about the centre of mass, row-major
};

void* create(const BodyArrays* bodies, int n, const double gravity[3]);
void inverse_dynamics(void* robot, const double* q, const double* v, const double* a, double* tau);
void forward_dynamics(void* robot, const double* q, const double* v, const double* tau, double* ddq);
void destroy(void* robot);

}  // namespace dart_baseline
