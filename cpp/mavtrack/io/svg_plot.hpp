// Minimal, dependency-free SVG line plots for reports: axes with units and ticks, line and
// scatter series, shaded bands, reference lines and a legend.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace mavtrack {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  std::string color;    ///< CSS colour; empty = from the palette
  bool points = false;  ///< draw markers instead of a line
  double width = 1.5;
  std::vector<double> y_low, y_high;  ///< optional band (same length as x)
  bool dashed = false;
};

struct PlotLine {
  std::string label;
  double value = 0;
  bool vertical = false;  ///< vertical line at x = value, else horizontal at y = value
  std::string color = "#666";
};

struct Plot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotLine> lines;
  std::optional<double> x_min, x_max, y_min, y_max;
  bool equal_aspect = false;  ///< same scale on both axes (maps)
  bool log_y = false;
  int width = 720, height = 420;
};

/// Renders the plot as a standalone SVG document.
std::string render_svg(const Plot& plot);
/// Writes render_svg(plot) to `path`; throws InputError when the file cannot be written.
void write_svg(const Plot& plot, const std::filesystem::path& path);

}  // namespace mavtrack
