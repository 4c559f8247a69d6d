#pragma once
// Figures drawn by gnuplot (SVG terminal). The data go inline into the gnuplot script, so
// each figure's script stands alone; the script is kept beside the SVG only on request.
#include <optional>
#include <string>
#include <vector>

namespace cdcsynth {

struct PlotSeries {
  std::string title;         // legend entry (gnuplot enhanced text: x_{i}, UTF-8 Greek)
  std::vector<double> x, y;  // non-finite y values leave a gap
  std::string style = "lines";  // lines | linespoints | points | steps
  int dash = 1;              // gnuplot dash type; 2 and up are dashed
  int width = 2;             // line width, in gnuplot's units
  int colour = -1;           // palette index; -1: the series' position in the panel
};

/// A horizontal reference line (gamma, the spec's k_o) with its own legend entry.
struct PlotLevel {
  std::string title;
  double y = 0;
};

struct PlotPanel {
  std::string title, xlabel, ylabel;  // labels carry the unit: "t [s]"
  bool log_y = false;
  std::optional<double> y_min, y_max;
  std::vector<PlotSeries> series;
  std::vector<PlotLevel> levels;
  std::string key = "top right";  // legend position (gnuplot `set key ...`), "off" for none
  std::string note;                // text in the middle of the panel (e.g. why it is empty)
};

struct PlotFigure {
  std::string title;
  int rows = 1, cols = 1;        // panels are laid out row by row
  int width = 900, height = 560;  // pixels
  std::vector<PlotPanel> panels;
  bool shared_key = false;  // one legend under the title (from the first panel), none in the panels
};

/// The gnuplot script that draws `figure` into `svg_path`.
std::string gnuplot_script(const PlotFigure& figure, const std::string& svg_path);

/// Runs gnuplot on the script. Throws InputError (field "gnuplot") when gnuplot is missing
/// or fails, with its message; NumericalError never.
void render_svg(const PlotFigure& figure, const std::string& svg_path);

/// True when every series of every panel has at least one finite point.
bool has_data(const PlotFigure& figure);

}  // namespace cdcsynth
