#include "cdcsynth/report/export_text.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "cdcsynth/io/output.hpp"
#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/model/units.hpp"

namespace cdcsynth {
namespace {

struct Metric {
  const char* name;
  double RunMetrics::*field;
};
// Table II's four metrics, then the sliding vector's and the chattering measure.
const Metric kMetrics[] = {{"theta_max, deg", &RunMetrics::theta_max_deg}, {"theta_rms, deg", &RunMetrics::theta_rms_deg},
                           {"tau_max, N m", &RunMetrics::tau_max_Nm},      {"tau_rms, N m", &RunMetrics::tau_rms_Nm},
                           {"max ||s||, rad/s", &RunMetrics::s_max},       {"max ||s||_inf, rad/s", &RunMetrics::s_max_inf},
                           {"torque variation, N m", &RunMetrics::tau_variation_Nm}};

double relative(double a, double b) {
  const double scale = std::max(std::fabs(a), std::fabs(b));
  return scale > 0 ? std::fabs(a - b) / scale : 0.0;
}

}  // namespace

double max_relative_difference(const RunMetrics& a, const RunMetrics& b) {
  double worst = 0;
  for (const Metric& m : kMetrics) worst = std::max(worst, relative(a.*m.field, b.*m.field));
  return worst;
}

std::string exported_comparison_text(const ExportedInfo& info, const std::vector<RunResult>& builtin,
                                     const std::vector<RunResult>& exported, double gamma) {
  std::ostringstream o;
  const bool inf = controller_info(info.controller).infinity_norm;  // the Theorem 2 family claims ||s||_inf
  o << "exported:" << info.dir << ": " << info.controller << ", scalar " << info.scalar << ", T_beta = "
    << format_duration(info.tbeta) << ", compiled C in the loop, beside the built-in " << info.controller << "\n";
  for (size_t i = 0; i < exported.size(); ++i) {
    const RunMetrics &a = builtin[i].metrics, &b = exported[i].metrics;
    o << "\npayload " << exported[i].c.payload_kg << " kg\n";
    markdown_table_head(o, {"metric", "built-in", "exported C", "relative difference"});
    for (const Metric& m : kMetrics)
      markdown_row(o, {m.name, format_number(a.*m.field, 10), format_number(b.*m.field, 10),
                       format_number(relative(a.*m.field, b.*m.field), 3)});
    const double s = inf ? b.s_max_inf : b.s_max;
    o << (inf ? "max ||s||_inf = " : "max ||s|| = ") << format_number(s, 6) << " rad/s "
      << (s <= gamma ? "<= " : "EXCEEDS ") << "gamma = " << gamma << " rad/s"
      << (info.certified ? " (the bound check certified)" : " (the gains were not certified: no bound is guaranteed)")
      << "\n";
  }
  return o.str();
}

}  // namespace cdcsynth
