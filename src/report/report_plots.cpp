// The report's figures: convergence of each bound, the certified and attained bounds per
// held-sample cell, each joint's error and torque against time per controller (the paper's
// Figures 4-6), and ||s(t)|| against gamma.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "cdcsynth/analysis/lemma.hpp"
#include "cdcsynth/model/controller_kinds.hpp"
#include "cdcsynth/report/plot.hpp"
#include "report_internal.hpp"

namespace cdcsynth {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string ms_tag(double seconds) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%gms", 1e3 * seconds);
  return buf;
}

std::string kg_label(double kg) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "payload %g kg", kg);
  return buf;
}

std::string controller_title(const SimulationCase& c) {
  const std::string name = controller_info(c.controller).label;
  return c.tbeta_s ? name + ", T_{β} = " + ms_tag(*c.tbeta_s).substr(0, ms_tag(*c.tbeta_s).size() - 2) + " ms" : name;
}

json convergence_figure(const std::string& dir, const json& run) {
  const std::string file = "convergence_tbeta" + ms_tag(run["tbeta_s"]) + ".svg";
  PlotFigure f{"Convergence of the sampled maxima, T_{β} = " + ms_tag(run["tbeta_s"]).substr(0, ms_tag(run["tbeta_s"]).size() - 2) +
                   " ms (best so far / final value; the final values are in the bounds table)",
               2, 2, 1100, 800, {}, true};
  const char* kinds[] = {"N", "M", "N_inf", "M_inf"};
  const char* titles[] = {"N (37)", "M (38)", "N_{∞} (57)", "M_{∞} (58)"};
  for (int k = 0; k < 4; ++k) {
    PlotPanel p{titles[k], "evaluations", "best / final [1]", false, {}, 1.02, {}, {}, "bottom right"};
    for (const auto& [variant, v] : run["variants"].items()) {
      const json& b = v["bounds"][kinds[k]];
      if (!b["value"].is_number() || b["value"].get<double>() == 0) continue;
      PlotSeries s{variant, {}, {}, "steps", 1, 2, static_cast<int>(variant_info(variant).variant)};
      for (const json& h : b["history"]) {
        s.x.push_back(h.at("evaluations").get<double>());
        s.y.push_back(h.at("best").get<double>() / b.at("value").get<double>());
      }
      p.series.push_back(s);
    }
    f.panels.push_back(p);
  }
  render_svg(f, (fs::path(dir) / file).string());
  return {{"file", file}, {"section", "bounds"}, {"tbeta_s", run["tbeta_s"]},
          {"caption", "Convergence of N, M, N_inf, M_inf per lemma variant (best value so far divided by the final "
                      "value, against evaluations: quasi-random samples, then local refinement)"}};
}

// Over t, per held-sample cell: the proven upper and the attained lower bound of N and M for
// each variant that was certified, the worst cell (largest upper: where the bound is decided)
// marked. Issue 11 section 7.
json cells_figure(const std::string& dir, const json& run) {
  const std::string tag = ms_tag(run["tbeta_s"]);
  const std::string file = "cells_tbeta" + tag + ".svg";
  PlotFigure f{"Certified upper (solid) and attained lower (dashed) bound per held-sample cell, T_{β} = " +
                   tag.substr(0, tag.size() - 2) + " ms",
               1, 2, 1100, 520, {}, false};
  const char* kinds[] = {"N", "M"};
  const char* titles[] = {"N (37) per cell", "M (38) per cell"};
  const char* ylabels[] = {"N [rad/s^2]", "M [1]"};
  bool any = false;
  for (int k = 0; k < 2; ++k) {
    PlotPanel p{titles[k], "t [s]", ylabels[k], false, {}, {}, {}, {}, "top right"};
    for (const auto& [variant, v] : run["variants"].items()) {
      const json& b = v["bounds"][kinds[k]];
      const json& cells = b["cells"];
      if (cells["t_lo_s"].empty() || b["worst_cell"].is_null()) continue;  // nothing proven
      const int colour = static_cast<int>(variant_info(variant).variant);
      PlotSeries upper{variant + " upper", {}, {}, "steps", 1, 2, colour};
      PlotSeries lower{variant + " lower", {}, {}, "steps", 2, 2, colour};
      const size_t n = cells["t_lo_s"].size();
      auto y = [](const json& value) { return value.is_number() && value.get<double>() > 0 ? value.get<double>() : NAN; };
      for (size_t c = 0; c <= n; ++c) {  // steps: each value held from its cell's start; one more point at the end
        const size_t i = std::min(c, n - 1);
        const double t = c < n ? cells["t_lo_s"][i].get<double>() : cells["t_hi_s"][i].get<double>();
        upper.x.push_back(t), upper.y.push_back(y(cells["upper"][i]));
        lower.x.push_back(t), lower.y.push_back(y(cells["lower"][i]));
      }
      p.series.push_back(upper);
      p.series.push_back(lower);
      const json& w = b["worst_cell"];
      if (w.is_object() && w["upper"].is_number()) {
        PlotSeries mark{variant + " worst cell", {0.5 * (w["t_lo_s"].get<double>() + w["t_hi_s"].get<double>())},
                        {w["upper"].get<double>()}, "points", 1, 3, colour};
        p.series.push_back(mark);
      }
      any = true;
    }
    if (p.series.empty()) p.note = "no certified bound of this kind";
    f.panels.push_back(p);
  }
  if (!any) return nullptr;
  render_svg(f, (fs::path(dir) / file).string());
  return {{"file", file}, {"section", "cells"}, {"tbeta_s", run["tbeta_s"]},
          {"caption", "Per held-sample cell over the trajectory: the proven upper bound (solid) and the largest value "
                      "attained in the cell (dashed) of N and M, per lemma variant; the marker is the worst cell, "
                      "where the certified bound is decided"}};
}

// One controller at one T_beta: rows = joints, columns = error and torque, one line per payload.
json tracking_figure(const std::string& dir, const std::vector<const RunSeries*>& runs) {
  const SimulationCase& c = runs[0]->c;
  const std::string file = "tracking_" + c.controller + (c.tbeta_s ? "_tbeta" + ms_tag(*c.tbeta_s) : "") + ".svg";
  const int n = static_cast<int>(runs[0]->e_deg.size());
  PlotFigure f{"Tracking error and torque: " + controller_title(c), n, 2, 1100, 300 * n + 90, {}, true};
  for (int i = 0; i < n; ++i)
    for (int col = 0; col < 2; ++col) {
      char title[64];
      std::snprintf(title, sizeof title, "joint %d: %s", i + 1, col == 0 ? "error e_i = q_i - q_{d,i}" : "torque τ_i");
      PlotPanel p{title, "t [s]", col == 0 ? "e [deg]" : "τ [N m]", false, {}, {}, {}, {}, "top right"};
      for (const RunSeries* r : runs)
        p.series.push_back({kg_label(r->c.payload_kg), r->t, col == 0 ? r->e_deg[i] : r->tau[i], "lines", 1, 1});
      f.panels.push_back(p);
    }
  render_svg(f, (fs::path(dir) / file).string());
  return {{"file", file}, {"section", "simulation"}, {"controller", c.controller},
          {"tbeta_s", c.tbeta_s ? json(*c.tbeta_s) : json(nullptr)},
          {"caption", "Each joint's tracking error (left) and torque (right) against time, " + controller_title(c) +
                          ", one line per payload (the paper's Figures 4-6)"}};
}

json s_figure(const std::string& dir, const std::vector<std::vector<const RunSeries*>>& groups, double gamma) {
  std::vector<std::vector<const RunSeries*>> proposed;
  for (const auto& g : groups)
    if (g[0]->c.tbeta_s) proposed.push_back(g);
  const int cols = 2, rows = static_cast<int>((proposed.size() + 1) / 2);
  PlotFigure f{"||s(t)|| against γ (Theorem 1 bounds the 2-norm, Theorem 2 the ∞-norm)", rows, cols, 1100,
               360 * rows + 90, {}, true};
  for (const auto& g : proposed) {
    const bool inf = controller_info(g[0]->c.controller).infinity_norm;
    PlotPanel p{controller_title(g[0]->c), "t [s]", inf ? "||s||_{∞} [rad/s]" : "||s|| [rad/s]", true, 1e-5, {}, {}, {},
                "bottom right"};
    for (const RunSeries* r : g) {
      PlotSeries s{kg_label(r->c.payload_kg), r->t, inf ? r->s_norm_inf : r->s_norm, "lines", 1, 1};
      for (double& y : s.y) y = std::max(y, 1e-5);  // the log axis starts at 1e-5 rad/s; s(t0) = 0
      p.series.push_back(s);
    }
    char label[48];
    std::snprintf(label, sizeof label, "γ = %g rad/s", gamma);
    p.levels.push_back({label, gamma});
    f.panels.push_back(p);
  }
  render_svg(f, (fs::path(dir) / "s_norm.svg").string());
  return {{"file", "s_norm.svg"}, {"section", "simulation"},
          {"caption", "||s(t)|| (Theorem 1) and ||s(t)||_inf (Theorem 2) against time with the certified level gamma "
                      "(dashed), one line per payload; values below 1e-5 rad/s are drawn at 1e-5"}};
}

}  // namespace

nlohmann::json report_plots(const std::string& dir, const json& report, const std::vector<RunSeries>& series) {
  json out = json::array();
  for (const json& run : report["analysis"]["runs"]) {
    out.push_back(convergence_figure(dir, run));
    const json cells = cells_figure(dir, run);
    if (!cells.is_null()) out.push_back(cells);
  }
  std::vector<std::vector<const RunSeries*>> groups;  // by (controller, T_beta), in first-seen order
  for (const RunSeries& r : series) {
    if (r.t.empty()) continue;  // diverged at the first tick
    bool placed = false;
    for (auto& g : groups)
      if (g[0]->c.controller == r.c.controller && g[0]->c.tbeta_s == r.c.tbeta_s) g.push_back(&r), placed = true;
    if (!placed) groups.push_back({&r});
  }
  for (const auto& g : groups) out.push_back(tracking_figure(dir, g));
  if (!groups.empty()) out.push_back(s_figure(dir, groups, report["gains"]["gamma"]));
  return out;
}

}  // namespace cdcsynth
