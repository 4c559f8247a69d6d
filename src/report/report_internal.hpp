#pragma once
// Shared by the report's data (report_data.cpp), its figures (report_plots.cpp) and report.md.
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cdcsynth/sim/simulation.hpp"

namespace cdcsynth {

/// One simulated run's time series, kept for the figures only (every `stride`-th tick).
struct RunSeries {
  SimulationCase c;
  std::vector<double> t;                       // s
  std::vector<std::vector<double>> e_deg;      // [joint][sample], deg
  std::vector<std::vector<double>> tau;        // [joint][sample], N m
  std::vector<double> s_norm, s_norm_inf;      // rad/s
};

class SeriesRecorder final : public SampleObserver {
 public:
  SeriesRecorder(RunSeries& out, int dof, long stride);
  void on_sample(const SampleView& v) override;

 private:
  RunSeries& out_;
  long stride_;
};

/// Draws every figure of the report into `dir`; returns [{file, caption, section}] in the
/// order the report shows them.
nlohmann::json report_plots(const std::string& dir, const nlohmann::json& report,
                            const std::vector<RunSeries>& series);

/// report.md (report_markdown*.cpp): a JSON list of numbers as "[a, b, c]" (report_value).
std::string report_list(const nlohmann::json& v);
/// Every figure of `plots` in `section` (and at this T_beta, when given), with its caption.
void report_figure(std::ostringstream& o, const nlohmann::json& plots, const std::string& section,
                   const nlohmann::json* tbeta = nullptr);

}  // namespace cdcsynth
