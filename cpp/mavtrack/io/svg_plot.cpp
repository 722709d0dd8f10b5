#include "mavtrack/io/svg_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include "mavtrack/core/error.hpp"

namespace mavtrack {
namespace {

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                          "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"};

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// "Nice" tick step for a span: 1, 2 or 5 times a power of ten, about `target` ticks.
double tick_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * mag;
}

std::string tick_label(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return fmt::format("{:.{}f}", std::abs(v) < step * 1e-6 ? 0.0 : v, decimals);
}

}  // namespace

std::string render_svg(const Plot& plot) {
  const double W = plot.width, H = plot.height;
  const double ml = 70, mr = 20, mt = plot.title.empty() ? 15 : 35, mb = 55;
  auto ty = [&](double y) { return plot.log_y ? std::log10(std::max(y, 1e-12)) : y; };
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const PlotSeries& s : plot.series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, ty(s.y[i]));
      y1 = std::max(y1, ty(s.y[i]));
      if (i < s.y_low.size() && std::isfinite(s.y_low[i])) y0 = std::min(y0, ty(s.y_low[i]));
      if (i < s.y_high.size() && std::isfinite(s.y_high[i])) y1 = std::max(y1, ty(s.y_high[i]));
    }
  }
  for (const PlotLine& l : plot.lines) {
    if (l.vertical) {
      x0 = std::min(x0, l.value);
      x1 = std::max(x1, l.value);
    } else {
      y0 = std::min(y0, ty(l.value));
      y1 = std::max(y1, ty(l.value));
    }
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (plot.x_min) x0 = *plot.x_min;
  if (plot.x_max) x1 = *plot.x_max;
  if (plot.y_min) y0 = ty(*plot.y_min);
  if (plot.y_max) y1 = ty(*plot.y_max);
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  if (!plot.y_max) y1 += 0.04 * (y1 - y0);
  const double pw = W - ml - mr, ph = H - mt - mb;
  double sx = pw / (x1 - x0), sy = ph / (y1 - y0);
  if (plot.equal_aspect) {
    const double s = std::min(sx, sy);
    x1 = x0 + pw / s;
    y1 = y0 + ph / s;
    sx = sy = s;
  }
  auto X = [&](double x) { return ml + (x - x0) * sx; };
  auto Y = [&](double y) { return mt + ph - (ty(y) - y0) * sy; };
  auto Yt = [&](double yt) { return mt + ph - (yt - y0) * sy; };

  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      W, H);
  svg += fmt::format(
      "<defs><clipPath id=\"plotarea\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath></defs>\n", ml,
      mt, pw, ph);
  if (!plot.title.empty())
    svg +=
        fmt::format("<text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">{}</text>\n",
                    ml + pw / 2, escape(plot.title));
  // Grid and ticks.
  const double xs = tick_step(x1 - x0, 8);
  for (double v = std::ceil(x0 / xs) * xs; v <= x1 + 1e-9 * xs; v += xs) {
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"#e5e5e5\"/>\n", X(v), mt,
                       mt + ph);
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", X(v), mt + ph + 16,
                       tick_label(v, xs));
  }
  const double ys = plot.log_y ? 1.0 : tick_step(y1 - y0, 6);
  for (double v = std::ceil(y0 / ys) * ys; v <= y1 + 1e-9 * ys; v += ys) {
    svg += fmt::format("<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" stroke=\"#e5e5e5\"/>\n", ml, Yt(v),
                       ml + pw);
    const std::string label = plot.log_y ? fmt::format("{:g}", std::pow(10.0, v)) : tick_label(v, ys);
    svg += fmt::format("<text x=\"{}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>\n", ml - 6, Yt(v) + 4, label);
  }
  svg += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#333\"/>\n", ml, mt, pw,
                     ph);
  svg += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", ml + pw / 2, H - 12,
                     escape(plot.x_label));
  svg += fmt::format("<text transform=\"translate(16,{}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n", mt + ph / 2,
                     escape(plot.y_label));
  svg += "<g clip-path=\"url(#plotarea)\">\n";
  // Bands first, then series, then reference lines.
  std::size_t color_index = 0;
  std::vector<std::string> colors;
  for (const PlotSeries& s : plot.series)
    colors.push_back(s.color.empty() ? kPalette[color_index++ % std::size(kPalette)] : s.color);
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const PlotSeries& s = plot.series[k];
    if (s.y_low.size() != s.x.size() || s.y_high.size() != s.x.size() || s.x.empty()) continue;
    std::string pts;
    for (std::size_t i = 0; i < s.x.size(); ++i) pts += fmt::format("{:.1f},{:.1f} ", X(s.x[i]), Y(s.y_high[i]));
    for (std::size_t i = s.x.size(); i-- > 0;) pts += fmt::format("{:.1f},{:.1f} ", X(s.x[i]), Y(s.y_low[i]));
    svg += fmt::format("<polygon points=\"{}\" fill=\"{}\" fill-opacity=\"0.18\" stroke=\"none\"/>\n", pts, colors[k]);
  }
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const PlotSeries& s = plot.series[k];
    if (s.points) {
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
          svg += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:.1f}\" fill=\"{}\"/>\n", X(s.x[i]), Y(s.y[i]),
                             s.width, colors[k]);
      continue;
    }
    // Non-finite values break the line (track lost, no data).
    std::string d;
    bool pen = false;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen = false;
        continue;
      }
      d += fmt::format("{}{:.1f},{:.1f} ", pen ? "L" : "M", X(s.x[i]), Y(s.y[i]));
      pen = true;
    }
    if (!d.empty())
      svg += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"{}/>\n", d, colors[k], s.width,
                         s.dashed ? " stroke-dasharray=\"6,4\"" : "");
  }
  for (const PlotLine& l : plot.lines) {
    if (l.vertical)
      svg += fmt::format(
          "<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"{3}\" stroke-dasharray=\"4,3\"/>\n",
          X(l.value), mt, mt + ph, l.color);
    else
      svg += fmt::format(
          "<line x1=\"{0}\" y1=\"{1:.1f}\" x2=\"{2}\" y2=\"{1:.1f}\" stroke=\"{3}\" stroke-dasharray=\"4,3\"/>\n", ml,
          Y(l.value), ml + pw, l.color);
    if (!l.label.empty())
      svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" fill=\"{}\" font-size=\"11\">{}</text>\n",
                         l.vertical ? X(l.value) + 4 : ml + 6, l.vertical ? mt + 14 : Y(l.value) - 4, l.color,
                         escape(l.label));
  }
  svg += "</g>\n";
  // Legend (top right, inside the plot).
  int row = 0;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    if (plot.series[k].label.empty()) continue;
    const double lx = ml + pw - 190, ly = mt + 14 + 17 * row++;
    svg += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"185\" height=\"17\" fill=\"white\" fill-opacity=\"0.8\"/>\n",
                       lx - 4, ly - 12);
    svg += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"3\"/>\n", lx, ly - 4,
                       lx + 22, ly - 4, colors[k]);
    svg += fmt::format("<text x=\"{}\" y=\"{}\">{}</text>\n", lx + 28, ly, escape(plot.series[k].label));
  }
  svg += "</svg>\n";
  return svg;
}

void write_svg(const Plot& plot, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw InputError(fmt::format("{}: cannot open for writing", path.string()));
  out << render_svg(plot);
  if (!out.flush()) throw InputError(fmt::format("{}: write failed", path.string()));
}

}  // namespace mavtrack
