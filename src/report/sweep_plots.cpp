// The sweep's figures, drawn from sweep.json's text only.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cdcsynth/analysis/conditions.hpp"
#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/report/plot.hpp"
#include "cdcsynth/report/sweep.hpp"

namespace cdcsynth {
namespace {

using nlohmann::json;

double value_or_nan(const json& v) { return v.is_number() ? v.get<double>() : NAN; }

// The paper variant's N and intervals sit near 1e34 (its neighbourhood covers everything):
// on one axis with the others they would flatten them, so these plots leave it out.
const std::vector<const char*> kShown = lemma_variant_keys(/*rigorous_only=*/true);

}  // namespace

void sweep_plots(const std::string& dir, const std::string& text) {
  const json j = json::parse(text);
  const json& points = j["points"];
  std::vector<double> ms;
  for (const json& p : points) ms.push_back(1e3 * p["tbeta_s"].get<double>());
  const std::string x_label = "T_{β} [ms]";
  const std::string omitted = " (paper variant left out: vacuous, near 10^{34}; in sweep.csv)";

  const bool proven = j["sweep"].contains("certify") && j["sweep"]["certify"]["enabled"].get<bool>();
  PlotFigure bounds{std::string(proven ? "Disturbance bounds against T_{β}: attained lower (solid) and proven upper (dashed)"
                                       : "Disturbance bounds against T_{β} (sampled lower bounds only: --no-certify)") +
                        omitted,
                    2, 2, 1100, 800, {}};
  const char* kinds[] = {"N", "M", "N_inf", "M_inf"};
  const char* ylabels[] = {"N [rad/s^2]", "M [1]", "N_{∞} [rad/s^2]", "M_{∞} [1]"};
  const char* titles[] = {"N (37)", "M (38)", "N_{∞} (57)", "M_{∞} (58)"};
  for (int k = 0; k < 4; ++k) {
    // Log axis when certified: at small T_beta the upper bounds are far above the lower ones.
    PlotPanel panel{titles[k], x_label, ylabels[k], proven, {}, {}, {}, {}, "top left"};
    for (int vi = 0; vi < 2; ++vi) {
      const char* v = kShown[vi];
      PlotSeries s{std::string(v) + " lower", ms, {}, "linespoints", 1, 2, vi};
      PlotSeries u{std::string(v) + " upper", ms, {}, "linespoints", 2, 2, vi};
      for (const json& p : points) {
        s.y.push_back(value_or_nan(p["variants"][v]["bounds"][kinds[k]]["value"]));
        u.y.push_back(value_or_nan(p["variants"][v]["bounds"][kinds[k]]["upper"]));
      }
      panel.series.push_back(s);
      if (proven) panel.series.push_back(u);
    }
    if (k % 2 == 1) {
      panel.levels.push_back({"1 (the corollaries need M < 1)", 1.0});
      panel.key = "center right";
    }
    bounds.panels.push_back(panel);
  }
  render_svg(bounds, (std::filesystem::path(dir) / "sweep_bounds.svg").string());

  const double ko = j["sweep"]["gains"]["ko"];
  PlotFigure ko_fig{std::string(proven ? "k_o intervals against T_{β} from the proven upper bounds: certified where k_o lies inside"
                                       : "k_o intervals against T_{β} from the sampled lower bounds (optimistic, not certified)") +
                        omitted,
                    2, 2, 1100, 800, {}};
  for (const ResultInfo& c : result_infos()) {
    PlotPanel panel{c.label, x_label, "k_o [rad/s^2]", true, {}, {}, {}, {}, "top left"};
    std::string empty;
    for (int vi = 0; vi < 2; ++vi) {
      const char* v = kShown[vi];
      PlotSeries lower{std::string(v) + " lower", ms, {}, "linespoints", 1, 2, vi};
      PlotSeries upper{std::string(v) + " upper", ms, {}, "linespoints", 3, 2, vi};
      bool any_lower = false, any_upper = false;
      for (const json& p : points) {
        const json& cond = p["variants"][v]["conditions"][c.key];
        lower.y.push_back(value_or_nan(cond["lower"]));
        upper.y.push_back(value_or_nan(cond["upper"]));
        any_lower |= cond["lower"].is_number();
        any_upper |= cond["upper"].is_number();
      }
      if (any_lower) panel.series.push_back(lower);
      else empty += std::string(empty.empty() ? "" : ", ") + v;
      if (any_upper) panel.series.push_back(upper);
    }
    if (!empty.empty())
      panel.note = "empty at every T_{β} for " + empty + (c.theorem ? "" : ": needs M < 1");
    panel.levels.push_back({"spec's k_o", ko});
    ko_fig.panels.push_back(panel);
  }
  render_svg(ko_fig, (std::filesystem::path(dir) / "sweep_ko.svg").string());

  const double gamma = j["sweep"]["gains"]["gamma"];
  PlotFigure error{"Simulated tracking against T_{β} (the spec's true plant; colour = payload, dashed = Theorem 2)", 1, 2,
                   1100, 560, {}, true};
  PlotPanel theta{"θ_{M}: sum over joints of max |e_i|", x_label, "θ_{M} [deg]", false, 0.0, {}, {}, {}, "top left"};
  PlotPanel smax{"max ||s(t)|| (Theorem 1: 2-norm, Theorem 2: ∞-norm)", x_label, "max ||s|| [rad/s]", false, 0.0, {}, {}, {}, "top left"};
  if (!points.empty())
    for (size_t r = 0; r < points[0]["simulation"].size(); ++r) {
      const json& first = points[0]["simulation"][r];
      const std::string name = first["controller"];
      char tag[64];
      const ControllerInfo& controller = controller_info(name);
      std::snprintf(tag, sizeof tag, "%s, %g kg", controller.short_label, first["payload_kg"].get<double>());
      const bool inf = controller.infinity_norm;
      const char* s_key = inf ? "s_max_inf" : "s_max";
      int colour = 0;  // one colour per payload, in the order of the records
      for (size_t q = 0; q < r; ++q)
        if (points[0]["simulation"][q]["controller"] == first["controller"]) ++colour;
      const int dash = inf ? 2 : 1;
      PlotSeries t{tag, ms, {}, "linespoints", dash, 2, colour}, s{tag, ms, {}, "linespoints", dash, 2, colour};
      for (const json& p : points) {
        const json& m = p["simulation"][r]["metrics"];
        t.y.push_back(m.is_null() ? NAN : m["theta_max_deg"].get<double>());
        s.y.push_back(m.is_null() ? NAN : m[s_key].get<double>());
      }
      theta.series.push_back(t);
      smax.series.push_back(s);
    }
  smax.levels.push_back({"γ", gamma});
  error.panels = {theta, smax};
  render_svg(error, (std::filesystem::path(dir) / "sweep_error.svg").string());
}

}  // namespace cdcsynth
