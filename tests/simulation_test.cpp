// The simulation loop on the paper's robot: step-size convergence, the Table II run list,
// the start on the trajectory, divergence reporting, the sampling flag.
#include "cdcsynth/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/report/table2.hpp"
#include "test_util.hpp"

using namespace cdcsynth;

namespace {

const Spec& paper3dof() {
  static const Spec s = load_spec(test::source_path("specs/paper3dof.yaml"));
  return s;
}

SimulationCase paper_case(const std::string& controller, double payload, std::optional<double> tbeta) {
  return {controller, payload, tbeta, paper3dof().true_plant.relative, false};
}

// Halving the RK4 step changes every metric by less than 1e-6 relative.
TEST(Simulation, HalvingTheIntegrationStepChangesEveryMetricBelow1e6) {
  Spec fine = paper3dof();
  fine.sampling.substeps *= 2;
  for (const SimulationCase& c : {paper_case("ctm", 0.5, std::nullopt), paper_case("theorem1", 0.5, 0.05),
                                  paper_case("theorem2", 0.3, 0.01)}) {
    const RunMetrics a = simulate(run_inputs(paper3dof()), c).metrics, b = simulate(run_inputs(fine), c).metrics;
    for (const MetricField& f : metric_fields()) {
      const double x = a.*f.member, y = b.*f.member;
      EXPECT_LT(std::fabs(x - y), 1e-6 * std::fabs(y)) << c.controller << " " << f.key << ": " << x << " vs " << y;
    }
  }
}

// Spreading the runs over threads changes nothing: same results, in case order.
TEST(Simulation, SimulateAllMatchesTheSerialLoopWhateverTheThreadCount) {
  Spec shortened = paper3dof();
  shortened.trajectory.duration = 0.3;  // keep the test fast
  const auto cases = table_cases(run_inputs(shortened), {}, {0.0, 0.5}, {0.01});
  const auto parallel = simulate_all(run_inputs(shortened), cases, 3);
  ASSERT_EQ(parallel.size(), cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    const RunMetrics serial = simulate(run_inputs(shortened), cases[i]).metrics;
    EXPECT_EQ(parallel[i].c.controller, cases[i].controller);
    EXPECT_EQ(parallel[i].c.payload_kg, cases[i].payload_kg);
    EXPECT_EQ(parallel[i].metrics.theta_max_deg, serial.theta_max_deg);
    EXPECT_EQ(parallel[i].metrics.tau_rms_Nm, serial.tau_rms_Nm);
  }
}

TEST(Simulation, TableCasesAreTableTwo) {
  const auto cases = table_cases(run_inputs(paper3dof()), {}, {}, {});
  ASSERT_EQ(cases.size(), 15u);  // 3 payloads x (CTM + 2 theorems x 2 T_beta)
  int ctm = 0;
  for (const SimulationCase& c : cases) {
    if (c.controller == "ctm") {
      ++ctm;
      EXPECT_FALSE(c.tbeta_s.has_value());
    } else {
      ASSERT_TRUE(c.tbeta_s.has_value());
      EXPECT_TRUE(std::fabs(*c.tbeta_s - 0.01) < 1e-12 || std::fabs(*c.tbeta_s - 0.05) < 1e-12);
    }
    EXPECT_EQ(c.relative, paper3dof().true_plant.relative);
  }
  EXPECT_EQ(ctm, 3);
  EXPECT_EQ(table_cases(run_inputs(paper3dof()), {"theorem2"}, {0.3}, {0.05}).size(), 1u);
}

struct FirstSamples : SampleObserver {
  std::vector<double> e_norm, t;
  long last_k = -1;
  void on_sample(const SampleView& v) override {
    if (v.k < 3) e_norm.push_back(v.e.norm() + v.edot.norm()), t.push_back(v.t);
    last_k = v.k;
  }
};

// The plant starts on the trajectory; the samples are k = 0..K with both ends.
TEST(Simulation, StartsOnTheTrajectoryAndSamplesBothEnds) {
  FirstSamples obs;
  const RunResult r = simulate(run_inputs(paper3dof()), paper_case("theorem1", 0.3, 0.01), &obs);
  EXPECT_EQ(obs.e_norm[0], 0.0);
  EXPECT_GT(obs.e_norm[2], 0.0);
  EXPECT_DOUBLE_EQ(obs.t[1], 1e-3);
  EXPECT_EQ(obs.last_k, 2000);
  EXPECT_EQ(r.metrics.samples, 2001);
}

// A boundary layer sampled far above (k_s + k_o/Delta) T_alpha = 2 diverges; the error names
// the time and the joint.
TEST(Simulation, DivergenceIsANumericalErrorNamingTimeAndJoint) {
  Spec s = paper3dof();
  s.gains.ks = 3000;
  SimulationCase c = paper_case("theorem1", 0.0, 0.01);
  c.saturate = false;  // saturated at the torque limits, the loop stays bounded
  try {
    simulate(run_inputs(s), c);
    FAIL() << "expected divergence";
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("diverged"), std::string::npos) << what;
    EXPECT_NE(what.find("t = "), std::string::npos) << what;
    EXPECT_NE(what.find("joint "), std::string::npos) << what;
  }
  EXPECT_EQ(sampling_flag(s.gains, s.sampling.talpha).level, "above 2");
}

TEST(Simulation, SamplingFlagOfThePaperGains) {
  const SamplingFlag f = sampling_flag(paper3dof().gains, paper3dof().sampling.talpha);
  EXPECT_NEAR(f.gain_times_talpha, (100 + 10 / 0.01) * 1e-3, 1e-12);
  EXPECT_EQ(f.level, "overshoot");
}

TEST(Simulation, PeriodsThatAreNotMultiplesOfTalphaAreInputErrors) {
  EXPECT_THROW(simulate(run_inputs(paper3dof()), paper_case("theorem1", 0.0, 0.0015)), InputError);
}

}  // namespace
