// The report's data: analysis, simulation, metadata, all gathered into report.json.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/analysis/analysis.hpp"
#include "cdcsynth/analysis/nominal.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/io/output.hpp"
#include "cdcsynth/schema/encode.hpp"
#include "cdcsynth/report/report.hpp"
#include "cdcsynth/sim/simulation.hpp"
#include "report_internal.hpp"

namespace cdcsynth {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json vec(const VecN& v) { return vector_json(v); }
json finite(double v) { return finite_json(v); }
// Round-off below 1e-12 of the largest entry (a DH rotation of an inertia tensor) is not data.
json vec3(const Vec3& v) {
  const double scale = v.cwiseAbs().maxCoeff();
  auto clean = [&](double x) { return std::fabs(x) < 1e-12 * scale ? 0.0 : x; };
  return {clean(v.x()), clean(v.y()), clean(v.z())};
}

json robot_json(const Spec& spec) {
  const RobotDescription& r = spec.robot;
  json bodies = json::array();
  for (int i = 0; i < r.dof(); ++i) {
    const Body& b = r.bodies[i];
    bodies.push_back({{"joint", i + 1}, {"name", b.name}, {"mass_kg", b.mass}, {"com_m", vec3(b.com)},
                      {"inertia_diag_kgm2", vec3(b.inertia.diagonal())},
                      {"inertia_offdiag_kgm2", {b.inertia(0, 1), b.inertia(0, 2), b.inertia(1, 2)}},
                      {"placement_m", vec3(b.placement.p)},
                      {"torque_limit_Nm", i < int(r.torque_limit.size()) ? finite(r.torque_limit[i]) : json(nullptr)},
                      {"q_min_rad", i < int(r.q_min.size()) ? finite(r.q_min[i]) : json(nullptr)},
                      {"q_max_rad", i < int(r.q_max.size()) ? finite(r.q_max[i]) : json(nullptr)},
                      {"qd_limit_rad_s", i < int(r.qd_limit.size()) ? finite(r.qd_limit[i]) : json(nullptr)},
                      {"armature_kgm2", b.armature}, {"viscous_Nms_rad", b.viscous}, {"coulomb_Nm", b.coulomb}});
  }
  json urdf = json::array();  // the URDF's own frames and inertias, as the file writes them
  for (const UrdfBodySource& s : r.urdf_source) urdf.push_back(to_json(s));
  return {{"name", r.name}, {"dof", r.dof()}, {"gravity_m_s2", vec3(r.gravity)}, {"bodies", bodies},
          {"tool_m", vec3(r.tool.p)}, {"load_notes", r.load_notes},
          {"coulomb_velocity_rad_s", r.coulomb_velocity}, {"urdf", urdf}};
}

json uncertainty_json(const Spec& spec) {
  const UncertaintySet& u = spec.uncertainty;
  json params = json::array();
  for (int k = 0; k < u.size(); ++k) {
    const double truth = k < int(spec.true_plant.relative.size()) ? spec.true_plant.relative[k] : 0.0;
    params.push_back({{"name", u.parameters[k].name()}, {"bound_percent", 100 * u.parameters[k].bound},
                      {"true_plant_percent", 100 * truth}});
  }
  return {{"parameters", params}, {"payload_min_kg", u.payload_min}, {"payload_max_kg", u.payload_max},
          {"payloads_simulated_kg", spec.payloads}};
}

// Every run of `cdcsynth simulate SPEC`, with its time series for the figures.
json simulation_section(const Spec& spec, std::vector<RunSeries>& series) {
  json runs = json::array();
  const long ticks = std::lround(spec.trajectory.duration / spec.sampling.talpha);
  const long stride = std::max(1L, ticks / 1000);
  int proposed = 0, within = 0;
  for (const SimulationCase& c : table_cases(run_inputs(spec), {}, {}, {})) {
    series.push_back(RunSeries{c, {}, {}, {}, {}, {}});
    SeriesRecorder recorder(series.back(), spec.dof(), stride);
    json run = to_json(c);
    try {
      run["metrics"] = to_json(simulate(run_inputs(spec), c, &recorder).metrics);
      run["diverged"] = nullptr;
    } catch (const NumericalError& e) {
      run["metrics"] = nullptr;
      run["diverged"] = e.what();
    }
    if (c.tbeta_s) {  // the theorem's claim: ||s|| <= gamma (Theorem 1) or ||s||_inf <= gamma (Theorem 2)
      const bool inf = controller_info(c.controller).infinity_norm;
      run["s_claim"] = inf ? "s_max_inf" : "s_max";
      run["within_gamma"] = !run["metrics"].is_null() && run["metrics"][inf ? "s_max_inf" : "s_max"].get<double>() <= spec.gains.gamma;
      ++proposed;
      within += run["within_gamma"].get<bool>();
    }
    runs.push_back(run);
  }
  const SamplingFlag flag = sampling_flag(spec.gains, spec.sampling.talpha);
  return {{"runs", runs}, {"proposed_runs", proposed}, {"proposed_runs_within_gamma", within},
          {"talpha_ms", 1e3 * spec.sampling.talpha}, {"rk4_step_ms", 1e3 * spec.sampling.talpha / spec.sampling.substeps},
          {"tgamma_ms", 1e3 * spec.ctm.tgamma}, {"ctm_timing", spec.ctm.timing}, {"figure_stride", stride},
          {"sampling_flag", {{"gain_times_talpha", flag.gain_times_talpha}, {"level", flag.level}, {"message", flag.message}}}};
}

json errata_json() {  // notes.md, as the analysis and simulation implement them
  const char* rows[][4] = {
      {"(10), (14), (15)", "e^{||A|| t}", "e^{||A|| (t - t0)}", "the same for t0 = 0 (the report's case)"},
      {"(12)", "- integral A (x - x*)", "+ integral A (x - x*)", "no effect on the norm bound (13)"},
      {"Lemma 2, alpha*", "||A|| / (1 + kappa/||A||)", "mu / (1 + mu)", "lemma constants"},
      {"(34), 2nd bracket", "q'bar_d - q'_d", "q''bar_d - q''_d", "disturbance n of N, N_inf"},
      {"(47), (68)", "u = qbar_d - ... - k_o s", "u = q''_d - K_v e' - K_p e - k_s s - k_o s/(||s|| + Delta)", "controllers"},
      {"(64), last line", "||sum_i sum_j dD_ij||", "sum_i sum_j |dD_ij|", "M_inf"},
      {"Sec. 4 trajectory", "... - dq sin(pi t)/2", "... - dq sin(pi t)/(2 pi), T = 2 s", "trajectory (starts and ends at rest)"},
      {"Sec. 4 gains", "K_i = 100 I", "K_i is K_p of (4)", "gains"},
      {"Sec. 4, Delta", "not given", "a spec parameter", "gains.delta of the spec"}};
  json out = json::array();
  for (const auto& r : rows) out.push_back({{"where", r[0]}, {"printed", r[1]}, {"corrected", r[2]}, {"used_by", r[3]}});
  return out;
}

json sweep_section(const ReportOptions& o) {
  const fs::path path = fs::path(o.sweep_dir) / "sweep.json";
  std::ifstream in(path);
  if (!in) throw InputError("--sweep", "no sweep.json in " + o.sweep_dir + " (run cdcsynth sweep --out " + o.sweep_dir + " first)");
  const json s = json::parse(in);
  json tbeta_ms = json::array();
  for (const json& p : s["points"]) tbeta_ms.push_back(1e3 * p["tbeta_s"].get<double>());
  auto ms = [](const json& seconds) { return seconds.is_number() ? json(1e3 * seconds.get<double>()) : json(nullptr); };
  // largest_certified: from the proven upper bounds (absent for a --no-certify sweep);
  // largest_sampled_optimistic: what the sampled lower bounds would allow.
  auto summary = [&](const char* key) {
    json out = json::array();
    for (const ResultInfo& result : result_infos())
      for (const char* v : lemma_variant_keys()) {
        const char* c = result.key;
        const json& r = s[key][v][c];
        out.push_back({{"condition", c}, {"variant", v}, {"largest_ms", ms(r["largest_tbeta_s"])},
                       {"up_to_ms", ms(r["up_to_s"])}, {"passing_points", r["passing_points"]}});
      }
    return out;
  };
  const bool proven = s.contains("largest_certified");
  json within = json::array();
  for (const auto& [name, r] : s["simulation_within_gamma"].items()) {
    within.push_back({{"controller", name}, {"metric", r["metric"]}, {"payload_kg", nullptr},
                      {"up_to_ms", ms(r["every_payload"]["up_to_s"])}});
    for (const json& p : r["by_payload"])
      within.push_back({{"controller", name}, {"metric", r["metric"]}, {"payload_kg", p["payload_kg"]},
                        {"up_to_ms", ms(p["up_to_s"])}});
  }
  return {{"folder", o.sweep_link.empty() ? o.sweep_dir : o.sweep_link}, {"identity", s["sweep"]},
          {"points", s["points"].size()}, {"tbeta_ms", tbeta_ms}, {"certify", proven},
          {"largest_certified_ms", proven ? summary("largest_certified") : json::array()},
          {"largest_sampled_optimistic_ms", summary("largest_sampled_optimistic")},
          {"simulation_within_gamma_ms", within}, {"note", s["note"]}};
}

}  // namespace

SeriesRecorder::SeriesRecorder(RunSeries& out, int dof, long stride) : out_(out), stride_(stride) {
  out_.e_deg.assign(dof, {});
  out_.tau.assign(dof, {});
}

void SeriesRecorder::on_sample(const SampleView& v) {
  if (v.k % stride_ != 0) return;
  out_.t.push_back(v.t);
  for (size_t i = 0; i < out_.e_deg.size(); ++i) {
    out_.e_deg[i].push_back(v.e[i] * 180.0 / M_PI);
    out_.tau[i].push_back(v.tau[i]);
  }
  out_.s_norm.push_back(v.s.norm());
  out_.s_norm_inf.push_back(v.s.cwiseAbs().maxCoeff());
}

std::string write_report(const Spec& spec, const ReportOptions& o, const std::string& dir) {
  AnalysisOptions ao;
  ao.budget = o.budget;
  ao.seed = o.seed;
  ao.threads = o.threads;
  ao.certify = o.certify;
  ao.certify_options = o.certify_options;
  AnalysisResult analysis = run_analysis(run_inputs(spec), ao);
  const CheckOutcome outcome = check_outcome(analysis);
  if (!(outcome.certified && outcome.proven))  // why not: the bounds at the nominal point (nominal.hpp)
    analysis.nominal = std::make_shared<const NominalCheck>(nominal_check(run_inputs(spec), ao));
  json j;
  j["meta"] = {{"tool", "cdcsynth"}, {"version", CDCSYNTH_VERSION}, {"spec_path", spec.path},
               {"spec_sha256", o.spec_sha256}, {"spec_name", spec.name}, {"seed", analysis.seed},
               {"budget", analysis.budget}, {"command_line", o.command_line}, {"date_utc", o.date}};
  j["robot"] = robot_json(spec);
  j["uncertainty"] = uncertainty_json(spec);
  const ProposedGains& g = spec.gains;
  j["gains"] = to_json(g, spec.analysis.rho);
  j["ctm"] = {{"kv", vec(spec.ctm.kv)}, {"kp", vec(spec.ctm.kp)}};
  j["trajectory"] = {{"type", spec.trajectory.type}, {"q_init", vec(spec.trajectory.q_init)},
                     {"q_final", vec(spec.trajectory.q_final)}, {"duration_s", spec.trajectory.duration}};
  j["analysis"] = to_json(analysis);
  std::vector<RunSeries> series;
  j["simulation"] = simulation_section(spec, series);
  if (!o.sweep_dir.empty()) j["sweep"] = sweep_section(o);
  j["errata"] = errata_json();
  fs::create_directories(dir);
  j["plots"] = o.plots ? report_plots(dir, j, series) : json::array();
  const std::string text = j.dump(1) + "\n";
  write_file_atomic((fs::path(dir) / "report.json").string(), text);
  write_file_atomic((fs::path(dir) / "report.md").string(), report_markdown(text));
  return text;
}

}  // namespace cdcsynth
