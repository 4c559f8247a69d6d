#include "cdcsynth/report/plot.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "cdcsynth/model/errors.hpp"

namespace cdcsynth {
namespace {

std::string quoted(const std::string& text) {  // gnuplot double-quoted string
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  return out + "\"";
}

std::string number(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Colour-blind-safe palette (Okabe-Ito), in series order.
const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442"};

void panel_script(std::ostringstream& o, const PlotPanel& p, int panel_index) {
  o << "set title " << quoted(p.title) << "\n"
    << "set xlabel " << quoted(p.xlabel) << "\nset ylabel " << quoted(p.ylabel) << "\n"
    << (p.log_y ? "set logscale y\nset format y \"10^{%L}\"\n" : "unset logscale y\nset format y \"%g\"\n")
    << "set yrange [" << (p.y_min ? number(*p.y_min) : "*") << ":" << (p.y_max ? number(*p.y_max) : "*") << "]\n"
    << (p.key == "off" ? "unset key\n" : "set key " + p.key + " opaque box\n");
  for (size_t s = 0; s < p.series.size(); ++s) {
    o << "$p" << panel_index << "s" << s << " << EOD\n";
    const PlotSeries& ser = p.series[s];
    for (size_t i = 0; i < ser.x.size(); ++i) o << number(ser.x[i]) << " " << number(ser.y[i]) << "\n";
    o << "EOD\n";
  }
  o << "plot ";
  bool first = true;
  for (size_t s = 0; s < p.series.size(); ++s) {
    const PlotSeries& ser = p.series[s];
    o << (first ? "" : ", \\\n     ") << "$p" << panel_index << "s" << s << " using 1:2 with " << ser.style
      << " lw " << ser.width << " dt " << ser.dash << " lc rgb " << quoted(kColours[s % 8])
      << " title " << quoted(ser.title);
    first = false;
  }
  for (const PlotLevel& level : p.levels) {
    o << (first ? "" : ", \\\n     ") << number(level.y) << " with lines lw 2 dt 2 lc rgb \"#555555\" title "
      << quoted(level.title);
    first = false;
  }
  if (first) o << "NaN notitle";
  o << "\n";
}

}  // namespace

std::string gnuplot_script(const PlotFigure& f, const std::string& svg_path) {
  std::ostringstream o;
  o << "set terminal svg size " << f.width << "," << f.height
    << " enhanced font \"Helvetica,13\" background rgb \"white\"\n"
    << "set output " << quoted(svg_path) << "\n"
    << "set encoding utf8\nset grid\nset samples 2\nset autoscale xfixmin\nset autoscale xfixmax\n"
    << "set datafile missing \"NaN\"\n";
  if (f.rows * f.cols > 1 || !f.title.empty())
    o << "set multiplot layout " << f.rows << "," << f.cols << " title " << quoted(f.title)
      << " font \",15\" margins 0.08,0.98,0.08,0.90 spacing 0.08,0.12\n";
  for (size_t i = 0; i < f.panels.size(); ++i) panel_script(o, f.panels[i], static_cast<int>(i));
  if (f.rows * f.cols > 1 || !f.title.empty()) o << "unset multiplot\n";
  o << "set output\n";
  return o.str();
}

void render_svg(const PlotFigure& figure, const std::string& svg_path) {
  namespace fs = std::filesystem;
  const fs::path target(svg_path);
  const fs::path script = target.parent_path() / ("." + target.filename().string() + ".gp." + std::to_string(::getpid()));
  const fs::path log = script.string() + ".log";
  const fs::path partial = target.parent_path() / ("." + target.filename().string() + ".partial." + std::to_string(::getpid()));
  {
    std::ofstream out(script);
    if (!out) throw InputError("output", "cannot write " + script.string());
    out << gnuplot_script(figure, partial.string());
  }
  const std::string command = "gnuplot " + script.string() + " >" + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream err(log);
  std::ostringstream message;
  message << err.rdbuf();
  std::error_code ec;
  fs::remove(log, ec);
  if (status != 0 || !fs::exists(partial)) {
    fs::remove(partial, ec);
    throw InputError("gnuplot", "drawing " + svg_path + " failed (script kept in " + script.string() +
                                    "; is gnuplot installed?): " + message.str());
  }
  fs::remove(script, ec);
  fs::rename(partial, target, ec);
  if (ec) throw InputError("output", "cannot move the finished plot into " + svg_path);
}

bool has_data(const PlotFigure& figure) {
  for (const PlotPanel& p : figure.panels) {
    if (p.series.empty()) return false;
    for (const PlotSeries& s : p.series) {
      bool any = false;
      for (double y : s.y) any |= std::isfinite(y);
      if (!any) return false;
    }
  }
  return !figure.panels.empty();
}

}  // namespace cdcsynth
