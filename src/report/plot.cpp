#include "cdcsynth/report/plot.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cdcsynth/io/errors.hpp"
#include "cdcsynth/io/output.hpp"

namespace cdcsynth {
namespace {

std::string gp_string(const std::string& text) {  // gnuplot double-quoted string
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  return out + "\"";
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream all;
  all << in.rdbuf();
  return all.str();
}

// Labels in gnuplot's enhanced text (x_{i}, UTF-8 Greek); '~' is its overprint operator.
std::string label(const std::string& text) { return gp_string(text); }

std::string number(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Colour-blind-safe palette (Okabe-Ito), in series order.
const char* kColours[] = {"#0072B2", "#D55E00", "#000000", "#CC79A7", "#009E73", "#E69F00", "#56B4E9", "#F0E442"};

// A log axis spanning the data and the reference lines with a factor 2 of air, so that a
// level on the edge (k_o = 10 at a decade) stays visible.
std::string log_range(const PlotPanel& p) {
  double lo = INFINITY, hi = -INFINITY;
  for (const PlotSeries& s : p.series)
    for (double y : s.y)
      if (std::isfinite(y) && y > 0) lo = std::min(lo, y), hi = std::max(hi, y);
  for (const PlotLevel& l : p.levels)
    if (l.y > 0) lo = std::min(lo, l.y), hi = std::max(hi, l.y);
  if (p.y_min) lo = *p.y_min;
  if (p.y_max) hi = *p.y_max;
  if (!(lo <= hi)) return "[*:*]";
  return "[" + number(p.y_min ? lo : lo / 2) + ":" + number(p.y_max ? hi : hi * 2) + "]";
}

// The figure's one legend, under its title: coloured text labels in a row (gnuplot's own
// key cannot be wider than the panel that owns it).
void shared_legend(std::ostringstream& o, const PlotFigure& f, double y_screen) {
  const PlotPanel& p = f.panels.front();
  std::vector<std::pair<std::string, std::string>> entries;  // text, colour
  for (size_t s = 0; s < p.series.size(); ++s) {
    const PlotSeries& ser = p.series[s];
    entries.push_back({(ser.dash > 1 ? "╍╍ " : "━━ ") + ser.title, kColours[(ser.colour >= 0 ? ser.colour : int(s)) % 8]});
  }
  std::vector<std::string> seen;  // reference lines of every panel, each once
  for (const PlotPanel& q : f.panels)
    for (const PlotLevel& l : q.levels)
      if (std::find(seen.begin(), seen.end(), l.title) == seen.end()) {
        seen.push_back(l.title);
        entries.push_back({"╍╍ " + l.title, "#555555"});
      }
  for (size_t i = 0; i < entries.size(); ++i)
    o << "set label " << 100 + i << " " << label(entries[i].first) << " at screen "
      << number(0.03 + 0.94 * (i + 0.5) / entries.size()) << "," << number(y_screen) << " center font \",12\" textcolor rgb "
      << gp_string(entries[i].second) << "\n";
}

void panel_script(std::ostringstream& o, const PlotPanel& p, int panel_index, const std::string& key,
                  const std::string& shared_legend_text) {
  o << "set title " << label(p.title) << "\n"
    << "set xlabel " << label(p.xlabel) << "\nset ylabel " << label(p.ylabel) << "\n"
    << (p.log_y ? "set logscale y\nset format y \"10^{%L}\"\n" : "unset logscale y\nset format y \"%g\"\n")
    << "set yrange " << (p.log_y ? log_range(p) : "[" + (p.y_min ? number(*p.y_min) : "*") + ":" + (p.y_max ? number(*p.y_max) : "*") + "]") << "\n"
    << (key == "off" ? "unset key\n" : "set key " + key + "\n")
    << "unset label\n";
  if (panel_index == 0 && !shared_legend_text.empty()) o << shared_legend_text;
  if (!p.note.empty()) o << "set label 1 " << label(p.note) << " at graph 0.5,0.5 center front\n";
  double x_lo = INFINITY, x_hi = -INFINITY;  // an empty panel still gets the figure's x range
  for (const PlotSeries& s : p.series)
    for (double x : s.x) x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
  o << "set xrange " << (x_lo < x_hi ? "[" + number(x_lo) + ":" + number(x_hi) + "]" : "[*:*]") << "\n";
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
      << " lw " << ser.width << " dt " << ser.dash << " lc rgb "
      << gp_string(kColours[(ser.colour >= 0 ? ser.colour : static_cast<int>(s)) % 8])
      << (key == "off" ? std::string(" notitle") : " title " + label(ser.title));
    first = false;
  }
  for (const PlotLevel& level : p.levels) {
    o << (first ? "" : ", \\\n     ") << number(level.y) << " with lines lw 2 dt 2 lc rgb \"#555555\""
      << (key == "off" ? std::string(" notitle") : " title " + label(level.title));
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
    << "set output " << gp_string(svg_path) << "\n"
    << "set encoding utf8\nset grid\nset samples 2\nset datafile missing \"NaN\"\n";
  // Margins and gaps in pixels (tick labels, axis labels, panel titles, the shared legend),
  // converted to the screen fractions multiplot takes.
  const double top = (f.title.empty() ? 30 : 80) + (f.shared_key ? 30 : 0);
  const double w = f.width, h = f.height;
  o << "set multiplot layout " << f.rows << "," << f.cols << " title " << label(f.title) << " font \",15\""
    << " margins " << number(105 / w) << "," << number(1 - 25 / w) << "," << number(65 / h) << "," << number(1 - top / h)
    << " spacing " << number(95 / w) << "," << number(110 / h) << "\n";
  std::ostringstream legend;
  if (f.shared_key && !f.panels.empty()) shared_legend(legend, f, 1 - 56 / h);
  for (size_t i = 0; i < f.panels.size(); ++i) {
    const std::string key = f.shared_key || f.panels[i].key == "off" ? "off" : f.panels[i].key + " opaque box";
    panel_script(o, f.panels[i], static_cast<int>(i), key, legend.str());
  }
  o << "unset multiplot\nset output\n";
  return o.str();
}

namespace {

// Runs `gnuplot script` with stdout and stderr into `log`; its wait status. The child is
// registered so that SIGINT/SIGTERM of cdcsynth ends it before the temporaries go.
int run_gnuplot(const std::string& script, const std::string& log) {
  std::cout.flush(), std::cerr.flush();
  const pid_t pid = ::fork();
  if (pid < 0) throw InputError("gnuplot", std::string("cannot start gnuplot: ") + std::strerror(errno));
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd >= 0) ::dup2(fd, 1), ::dup2(fd, 2);
    ::execlp("gnuplot", "gnuplot", script.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  set_running_child(pid);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  set_running_child(0);
  return status;
}

// Why a folder cannot take a file: "No space left on device" when it is full.
std::string space_note(const std::string& dir) {
  struct statvfs v {};
  if (::statvfs(dir.c_str(), &v) == 0 && (v.f_bavail == 0 || v.f_favail == 0)) return std::strerror(ENOSPC);
  return "";
}

}  // namespace

void render_svg(const PlotFigure& figure, const std::string& svg_path) {
  namespace fs = std::filesystem;
  const std::string target = resolve_output(svg_path);
  std::string dir = fs::path(target).parent_path().string();
  if (dir.empty()) dir = ".";
  // Every temporary is removed on return, on an exception and on SIGINT/SIGTERM.
  TempFile script(temp_path_for(target, "gp")), log(script.path() + ".log"), partial(temp_path_for(target, "partial"));
  write_file_atomic(script.path(), gnuplot_script(figure, partial.path()));
  const int status = run_gnuplot(script.path(), log.path());
  const std::string message = read_all(log.path());
  std::string svg = read_all(partial.path());
  // gnuplot may exit 0 after a failed write: the SVG must end with its closing tag.
  const bool whole = svg.find("</svg>") != std::string::npos;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !whole) {
    const std::string full = space_note(dir);
    std::string why = !full.empty() ? full
                      : WIFEXITED(status) && WEXITSTATUS(status) == 127 ? "gnuplot is not installed (Debian: gnuplot-nox)"
                      : !whole && WIFEXITED(status) && WEXITSTATUS(status) == 0 ? "gnuplot wrote an incomplete SVG"
                                                                                 : "gnuplot failed";
    throw InputError("output", "drawing " + svg_path + " failed: " + why + (message.empty() ? "" : ": " + message));
  }
  // gnuplot writes a sub/superscript and the text after it as sibling tspans; without
  // xml:space="preserve" renderers drop the space between them ("T_β= 10 ms").
  const size_t tag = svg.find("<svg ");
  if (tag != std::string::npos) svg.insert(tag + 5, "xml:space=\"preserve\" ");
  try {
    write_file_atomic(target, svg);
  } catch (const InputError& e) {
    throw InputError("output", "drawing " + svg_path + " failed: " + e.message());
  }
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
