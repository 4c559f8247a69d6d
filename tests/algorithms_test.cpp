// Independent checks of the Newton-Euler engine: a closed form, identities, energy,
// published values and the URDF/YAML agreement.
#include "cdcsynth/dynamics/algorithms.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "cdcsynth/model/spec.hpp"
#include "test_util.hpp"

using namespace cdcsynth;
using test::random_vec;
using test::source_path;

namespace {

Model load_model(const std::string& spec, double payload = 0.0) {
  const Spec s = load_spec(source_path("specs/" + spec));
  return build_model(perturbed(s.robot, s.uncertainty, PlantPoint{{}, payload}));
}

// Two-link arm, uniform rods, in a vertical plane (Spong et al., Sec. 7.4.2), written out.
struct TwoLink {
  double m = 1.0, l = 0.5, lc = 0.25, I = 1.0 * 0.25 / 12.0, g = 9.81;
  Eigen::Matrix2d D(double q2) const {
    Eigen::Matrix2d d;
    const double c2 = std::cos(q2);
    d(0, 0) = m * lc * lc + I + m * (l * l + lc * lc + 2 * l * lc * c2) + I;
    d(0, 1) = d(1, 0) = m * (lc * lc + l * lc * c2) + I;
    d(1, 1) = m * lc * lc + I;
    return d;
  }
  Eigen::Vector2d gravity(double q1, double q2) const {
    return {(m * lc + m * l) * g * std::cos(q1) + m * lc * g * std::cos(q1 + q2),
            m * lc * g * std::cos(q1 + q2)};
  }
  Eigen::Vector2d h(double q1, double q2, double v1, double v2) const {
    const double k = m * l * lc * std::sin(q2);
    return Eigen::Vector2d(-k * (2 * v1 * v2 + v2 * v2), k * v1 * v1) + gravity(q1, q2);
  }
};

TEST(Algorithms, TwoLinkClosedForm) {
  const Model model = load_model("planar2.yaml");
  Data data(2);
  TwoLink ref;
  std::mt19937 rng(7);
  for (int k = 0; k < 50; ++k) {
    const VecN q = random_vec(rng, 2, 3.0), v = random_vec(rng, 2, 2.0);
    const MatN D = mass_matrix(model, data, q);
    const Eigen::Matrix2d Dref = ref.D(q[1]);
    EXPECT_LT((D - Dref).cwiseAbs().maxCoeff(), 1e-12);
    const VecN h = bias_torque(model, data, q, v);
    EXPECT_LT((h - ref.h(q[0], q[1], v[0], v[1])).cwiseAbs().maxCoeff(), 1e-12);
    const VecN g = gravity_torque(model, data, q);
    EXPECT_LT((g - ref.gravity(q[0], q[1])).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Algorithms, MassMatrixSymmetricPositiveDefinite) {
  for (const char* spec : {"paper3dof-rods.yaml", "puma560.yaml", "planar2.yaml"}) {
    const Model model = load_model(spec, 0.3);
    Data data(model.n);
    std::mt19937 rng(11);
    for (int k = 0; k < 100; ++k) {
      const MatN D = mass_matrix(model, data, random_vec(rng, model.n, 3.0));
      EXPECT_LT((D - D.transpose()).cwiseAbs().maxCoeff(), 1e-14) << spec;
      Eigen::SelfAdjointEigenSolver<MatN> es(D);
      EXPECT_GT(es.eigenvalues().minCoeff(), 1e-6) << spec;
    }
  }
}

TEST(Algorithms, RneaEqualsMassMatrixTimesAccelerationPlusBias) {
  for (const char* spec : {"paper3dof.yaml", "puma560.yaml"}) {
    const Model model = load_model(spec, 0.5);
    Data data(model.n);
    std::mt19937 rng(3);
    for (int k = 0; k < 100; ++k) {
      const VecN q = random_vec(rng, model.n, 3), v = random_vec(rng, model.n, 2),
                 a = random_vec(rng, model.n, 5);
      const VecN tau = rnea(model, data, q, v, a);
      const MatN D = mass_matrix(model, data, q);
      const VecN h = bias_torque(model, data, q, v);
      EXPECT_LT((tau - (D * a + h)).cwiseAbs().maxCoeff(), 1e-11 * (1 + tau.cwiseAbs().maxCoeff()));
      const VecN ddq = forward_dynamics(model, data, q, v, tau);
      EXPECT_LT((ddq - a).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
}

// D' - 2C is skew-symmetric, with C from the Christoffel symbols of central finite
// differences of D; and C q' equals h - g (the Coriolis part RNEA computes).
TEST(Algorithms, DdotMinusTwoCIsSkew) {
  for (const char* spec : {"paper3dof-rods.yaml", "puma560.yaml"}) {
    const Model model = load_model(spec, 0.2);
    const int n = model.n;
    Data data(n);
    std::mt19937 rng(5);
    for (int k = 0; k < 20; ++k) {
      const VecN q = random_vec(rng, n, 2.5), v = random_vec(rng, n, 2.0);
      const double eps = 1e-6;
      std::vector<MatN> dD(n);
      for (int j = 0; j < n; ++j) {
        VecN qp = q, qm = q;
        qp[j] += eps;
        qm[j] -= eps;
        const MatN Dp = mass_matrix(model, data, qp);
        const MatN Dm = mass_matrix(model, data, qm);
        dD[j] = (Dp - Dm) / (2 * eps);
      }
      MatN Ddot = MatN::Zero(n, n), C = MatN::Zero(n, n);
      for (int kk = 0; kk < n; ++kk) Ddot += dD[kk] * v[kk];
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          for (int kk = 0; kk < n; ++kk)
            C(i, j) += 0.5 * (dD[kk](i, j) + dD[j](i, kk) - dD[i](j, kk)) * v[kk];
      const MatN N = Ddot - 2 * C;
      EXPECT_LT((N + N.transpose()).cwiseAbs().maxCoeff(), 1e-7) << spec;
      const VecN h = bias_torque(model, data, q, v);
      const VecN coriolis = h - gravity_torque(model, data, q);
      EXPECT_LT((C * v - coriolis).cwiseAbs().maxCoeff(), 1e-7) << spec;
    }
  }
}

// Unforced motion with gravity conserves T + V (RK4, 0.1 ms step, 2 s).
TEST(Algorithms, EnergyConservedWithoutTorque) {
  for (const char* spec : {"paper3dof-rods.yaml", "planar2.yaml"}) {
    const Model model = load_model(spec, 0.3);
    const int n = model.n;
    Data data(n);
    VecN q = VecN::Constant(n, 0.3), v = VecN::Constant(n, 0.5);
    const VecN zero = VecN::Zero(n);
    auto energy = [&](const VecN& qq, const VecN& vv) {
      return kinetic_energy(model, data, qq, vv) + potential_energy(model, data, qq);
    };
    const double e0 = energy(q, v);
    double scale = std::fabs(kinetic_energy(model, data, q, v)) + std::fabs(potential_energy(model, data, q));
    double worst = 0.0;
    const double dt = 1e-4;
    for (int k = 0; k < 20000; ++k) {
      auto f = [&](const VecN& qq, const VecN& vv) { return VecN(forward_dynamics(model, data, qq, vv, zero)); };
      const VecN a1 = f(q, v);
      const VecN q2 = q + 0.5 * dt * v, v2 = v + 0.5 * dt * a1;
      const VecN a2 = f(q2, v2);
      const VecN q3 = q + 0.5 * dt * v2, v3 = v + 0.5 * dt * a2;
      const VecN a3 = f(q3, v3);
      const VecN q4 = q + dt * v3, v4 = v + dt * a3;
      const VecN a4 = f(q4, v4);
      q += dt / 6 * (v + 2 * v2 + 2 * v3 + v4);
      v += dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
      scale = std::max(scale, kinetic_energy(model, data, q, v));
      worst = std::max(worst, std::fabs(energy(q, v) - e0));
    }
    EXPECT_LT(worst / scale, 1e-8) << spec << ": energy drift " << worst << " J of " << scale << " J";
    EXPECT_GT(v.norm(), 0.1) << "the arm should have moved";
  }
}

// Robotics Toolbox documentation, p560.gravload (N m, 4 decimals).
TEST(Algorithms, Puma560GravityTorquesMatchRoboticsToolbox) {
  const Model model = load_model("puma560.yaml");
  Data data(6);
  const double pi = 3.14159265358979323846;
  struct Case {
    std::array<double, 6> q, tau;
  };
  const Case cases[] = {
      {{0, 0, 0, 0, 0, 0}, {0, 37.4837, 0.2489, 0, 0, 0}},
      {{0, 0, -pi / 2, 0, 0, 0}, {0, 46.0069, 8.7722, 0, 0.0283, 0}},
      {{0, pi / 2, -pi / 2, 0, 0, 0}, {0, -0.7752, 0.2489, 0, 0, 0}},
  };
  for (const Case& c : cases) {
    VecN q(6);
    for (int i = 0; i < 6; ++i) q[i] = c.q[i];
    const VecN g = gravity_torque(model, data, q);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(g[i], c.tau[i], 0.5e-4) << "joint " << i + 1;
  }
}

TEST(Algorithms, UrdfAndYamlFormsAgree) {
  const Spec yaml = load_spec(source_path("specs/paper3dof-rods.yaml"));
  const Spec urdf = load_spec(source_path("specs/paper3dof-rods-urdf.yaml"));
  ASSERT_EQ(yaml.uncertainty.size(), urdf.uncertainty.size());
  std::mt19937 rng(9);
  for (double payload : {0.0, 0.5}) {
    // Compare at a perturbed corner too: the parameters must mean the same in both forms.
    const std::string signs(yaml.uncertainty.size(), '+');
    const Model my = build_model(perturbed(yaml.robot, yaml.uncertainty, corner(yaml.uncertainty, signs, payload)));
    const Model mu = build_model(perturbed(urdf.robot, urdf.uncertainty, corner(urdf.uncertainty, signs, payload)));
    Data dy(3), du(3);
    for (int k = 0; k < 50; ++k) {
      const VecN q = random_vec(rng, 3, 3), v = random_vec(rng, 3, 2);
      EXPECT_LT((mass_matrix(my, dy, q) - mass_matrix(mu, du, q)).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LT((bias_torque(my, dy, q, v) - bias_torque(mu, du, q, v)).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

// Sanity of the reading of the paper's arm: straight up at q = 0 (no gravity torque),
// horizontal shoulder at q2 = -pi/2 with the point masses at 0.23 m and 0.46 m.
TEST(Algorithms, Paper3dofGravityClosedForm) {
  const Model model = load_model("paper3dof.yaml");
  Data data(3);
  VecN q = VecN::Zero(3);
  EXPECT_LT(gravity_torque(model, data, q).cwiseAbs().maxCoeff(), 1e-12);
  q[1] = -3.14159265358979323846 / 2;
  const VecN g = gravity_torque(model, data, q);
  const double m = 0.782, l = 0.23, gr = 9.81;
  EXPECT_NEAR(std::fabs(g[1]), m * gr * l + m * gr * 2 * l, 1e-12);
  EXPECT_NEAR(std::fabs(g[2]), m * gr * l, 1e-12);
  // Waist inertia when the arm points straight up: only the 0.0213 kg m^2 of link 1.
  EXPECT_NEAR(mass_matrix(model, data, VecN(VecN::Zero(3)))(0, 0), 0.0213, 1e-14);
}

}  // namespace

// Each algorithm writes its own result field: a later call of another algorithm on the
// same data leaves an earlier result as it was (the review's F8: rnea, bias_torque and
// gravity_torque all wrote data.tau, so one call overwrote the last).
TEST(Algorithms, EachResultHasItsOwnFieldAndSizesAreChecked) {
  const Model model = load_model("puma560.yaml");
  Data data(model.n);
  std::mt19937 rng(3);
  const VecN q = random_vec(rng, model.n, 1.0), v = random_vec(rng, model.n, 1.0),
             a = random_vec(rng, model.n, 1.0);
  const VecN& tau = rnea(model, data, q, v, a);
  const VecN& h = bias_torque(model, data, q, v);
  const VecN& g = gravity_torque(model, data, q);
  const MatN& D = mass_matrix(model, data, q);
  Data fresh(model.n);
  EXPECT_EQ(tau, rnea(model, fresh, q, v, a));
  EXPECT_EQ(h, bias_torque(model, fresh, q, v));
  EXPECT_EQ(g, gravity_torque(model, fresh, q));
  EXPECT_LT((tau - (D * a + h)).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_NE(&tau, &h);
  EXPECT_NE(&h, &g);
  // forward_dynamics inverts rnea (the one Cholesky, Eigen's LLT).
  EXPECT_LT((forward_dynamics(model, data, q, v, tau) - a).cwiseAbs().maxCoeff(), 1e-9);

  const VecN short_q = q.head(model.n - 1);
  try {
    rnea(model, data, short_q, v, a);
    FAIL() << "rnea accepted a q of " << short_q.size() << " entries";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "rnea: q has 5 entries; the model has 6 joints");
  }
  EXPECT_THROW(bias_torque(model, data, q, short_q), std::invalid_argument);
  EXPECT_THROW(gravity_torque(model, data, short_q), std::invalid_argument);
  EXPECT_THROW(mass_matrix(model, data, short_q), std::invalid_argument);
  EXPECT_THROW(forward_dynamics(model, data, q, v, short_q), std::invalid_argument);
  EXPECT_THROW(forward_kinematics(model, data, short_q), std::invalid_argument);
}
