// cdcsynth dynamics: D(q), h(q, q'), g(q) and tau of a spec's robot at one state.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cdcsynth/dynamics/evaluate.hpp"
#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/model/spec.hpp"
#include "cdcsynth/io/output.hpp"
#include "command.hpp"

namespace cdcsynth::cli {
namespace {

VecN vec_option(const po::variables_map& vm, const char* name, int n) {
  VecN v = VecN::Zero(n);
  if (vm.count(name)) {
    const std::vector<double> r = list_option(std::string("--") + name, vm[name].as<std::string>(), n);
    for (int i = 0; i < n; ++i) v[i] = r[i];
  }
  return v;
}

nlohmann::json to_json(const VecN& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

int run(const std::vector<std::string>& args) {
  po::options_description opts("Options");
  opts.add_options()
    ("q", po::value<std::string>(), "joint angles, rad, comma-separated (default: all 0)")
    ("qd", po::value<std::string>(), "joint velocities, rad/s (default: 0)")
    ("qdd", po::value<std::string>(), "joint accelerations, rad/s^2 (default: 0)")
    ("payload", po::value<double>()->default_value(0.0), "payload at the tool frame, kg")
    ("plant", po::value<std::string>()->default_value("nominal"),
     "nominal | true (the spec's true_plant) | corner:+-+... (one sign per uncertain parameter, "
     "in the order analyze prints) | corner:NAME=+,NAME=-,... (by name, e.g. link3.mass or the "
     "body's own name, iiwa_link_3.mass; parameters not named stay nominal)")
    ("json", po::value<std::string>(), "also write the results to this JSON file");
  po::variables_map vm;
  std::string spec_path;
  if (!parse_options("dynamics", "SPEC [--q ...] [--qd ...] [--qdd ...] [options]", opts, args, vm,
                     &spec_path))
    return 0;
  if (vm.count("json")) check_output_file("--json", vm["json"].as<std::string>());
  const Spec spec = load_spec(spec_path);
  const int n = spec.dof();
  const VecN q = vec_option(vm, "q", n), qd = vec_option(vm, "qd", n), qdd = vec_option(vm, "qdd", n);
  const double payload = vm["payload"].as<double>();
  if (payload < 0) throw InputError("--payload", "must be >= 0 kg");
  const std::string plant = vm["plant"].as<std::string>();
  const RobotDescription robot = plant_description(spec, plant, payload);
  const DynamicsTerms t = evaluate_dynamics(robot, q, qd, qdd);

  std::cout << "cdcsynth dynamics " << spec_path << "   plant: " << plant << ", payload "
            << payload << " kg, " << n << " joints\n"
            << "q    = " << format_vector(q) << " rad\n"
            << "q'   = " << format_vector(qd) << " rad/s\n"
            << "q''  = " << format_vector(qdd) << " rad/s^2\n"
            << "D(q) [kg m^2] =\n" << format_matrix(t.D)
            << "h(q, q') [N m]   = " << format_vector(t.h) << "   (Coriolis/centrifugal + gravity)\n"
            << "gravity g(q) [N m] = " << format_vector(t.gravity) << "\n"
            << "tau = D q'' + h [N m] = " << format_vector(t.tau) << "\n";
  if (vm.count("json")) {
    nlohmann::json j;
    j["spec"] = spec_path;
    j["plant"] = plant;
    j["payload_kg"] = payload;
    j["q"] = to_json(q);
    j["qd"] = to_json(qd);
    j["qdd"] = to_json(qdd);
    nlohmann::json D = nlohmann::json::array();
    for (int i = 0; i < n; ++i) D.push_back(to_json(VecN(t.D.row(i).transpose())));
    j["D"] = D;
    j["h"] = to_json(t.h);
    j["gravity"] = to_json(t.gravity);
    j["tau"] = to_json(t.tau);
    j["units"] = {{"D", "kg m^2"}, {"h", "N m"}, {"gravity", "N m"}, {"tau", "N m"},
                  {"q", "rad"}, {"qd", "rad/s"}, {"qdd", "rad/s^2"}};
    write_file_atomic(vm["json"].as<std::string>(), j.dump(2) + "\n");
  }
  return 0;
}

const Registration reg({"dynamics", "D(q), h(q, q'), gravity and tau of a spec's robot at one state",
                        &run, 10});

}  // namespace
}  // namespace cdcsynth::cli
