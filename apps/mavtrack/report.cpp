#include "report.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "mavtrack/core/error.hpp"

namespace mavtrack::cli {
namespace {

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) throw InputError(fmt::format("{}: cannot read", p.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// three.js of the Debian package libjs-three, inlined into the page when installed (the page must
// not fetch anything); without it the views fall back to a 2D canvas.
constexpr const char* kThreeJs = "/usr/share/javascript/three/three.min.js";

// Renders every canvas.mavtrack-view: three.js when present and WebGL works, else a 2D projection.
constexpr const char* kViewScript = R"js(
(function () {
  function drag(c, f) {
    let last = null;
    c.addEventListener('pointerdown', e => { last = [e.clientX, e.clientY]; c.setPointerCapture(e.pointerId); });
    c.addEventListener('pointermove', e => {
      if (!last) return;
      f(e.clientX - last[0], e.clientY - last[1]);
      last = [e.clientX, e.clientY];
    });
    c.addEventListener('pointerup', () => { last = null; });
  }
  function extent(d) {
    let r = 0.3;
    for (const p of d.points.concat(d.track)) r = Math.max(r, Math.hypot(p[0], p[1], p[2]));
    return r;
  }
  function view3d(c, d) {
    const T = window.THREE, R = extent(d);
    const renderer = new T.WebGLRenderer({canvas: c, antialias: true});
    renderer.setClearColor(0xffffff);
    const scene = new T.Scene();
    const geometry = pts => {
      const g = new T.BufferGeometry();
      g.setAttribute('position', new T.Float32BufferAttribute(pts.flat(), 3));
      return g;
    };
    scene.add(new T.Points(geometry(d.points), new T.PointsMaterial({color: 0x1f77b4, size: 3, sizeAttenuation: false})));
    scene.add(new T.Line(geometry(d.track), new T.LineBasicMaterial({color: 0xd62728})));
    const cam = new T.PerspectiveCamera(40, c.width / c.height, 0.01 * R, 100 * R);
    cam.up.set(0, 0, 1);
    let yaw = -2.4, pitch = 0.4;
    const draw = () => {
      cam.position.set(3 * R * Math.cos(pitch) * Math.cos(yaw), 3 * R * Math.cos(pitch) * Math.sin(yaw),
                       3 * R * Math.sin(pitch));
      cam.lookAt(0, 0, 0);
      renderer.render(scene, cam);
    };
    drag(c, (dx, dy) => { yaw -= 0.01 * dx; pitch = Math.max(-1.5, Math.min(1.5, pitch + 0.01 * dy)); draw(); });
    draw();
  }
  function view2d(c, d, note) {
    const g = c.getContext('2d'), s = 0.45 * Math.min(c.width, c.height) / extent(d);
    let yaw = -2.4, pitch = 0.4;
    const project = p => {
      // Looking from azimuth yaw, elevation pitch: screen x right, screen y up.
      const x = -Math.sin(yaw) * p[0] + Math.cos(yaw) * p[1];
      const y = -Math.sin(pitch) * (Math.cos(yaw) * p[0] + Math.sin(yaw) * p[1]) + Math.cos(pitch) * p[2];
      return [c.width / 2 + s * x, c.height / 2 - s * y];
    };
    const draw = () => {
      g.fillStyle = '#fff';
      g.fillRect(0, 0, c.width, c.height);
      g.fillStyle = '#1f77b4';
      for (const p of d.points) { const q = project(p); g.fillRect(q[0] - 1, q[1] - 1, 2, 2); }
      g.strokeStyle = '#d62728';
      g.lineWidth = 2;
      g.beginPath();
      d.track.forEach((p, i) => { const q = project(p); if (i) g.lineTo(q[0], q[1]); else g.moveTo(q[0], q[1]); });
      g.stroke();
      g.fillStyle = '#555';
      g.font = '12px sans-serif';
      g.fillText(note, 8, c.height - 8);
    };
    drag(c, (dx, dy) => { yaw -= 0.01 * dx; pitch = Math.max(-1.5, Math.min(1.5, pitch + 0.01 * dy)); draw(); });
    draw();
  }
  const webgl = !!document.createElement('canvas').getContext('webgl');
  for (const c of document.querySelectorAll('canvas.mavtrack-view')) {
    const d = JSON.parse(c.dataset.view);
    let shown = false;
    if (window.THREE && webgl) {
      try { view3d(c, d); shown = true; } catch (e) { console.log('3D view unavailable: ' + e.message); }
    }
    if (!shown) view2d(c, d, (window.THREE ? 'no WebGL' : 'three.js (libjs-three) not installed') +
                             ': 2D view, drag to rotate');
  }
})();
)js";

}  // namespace

std::string view_markup(const std::string& points_json, const std::string& track_json, const std::string& caption) {
  return fmt::format(
      "<figure><canvas class=\"mavtrack-view\" width=\"540\" height=\"400\" style=\"border:1px solid #ccc\" "
      "data-view='{{\"points\":{},\"track\":{}}}'></canvas><figcaption>{}</figcaption></figure>\n",
      points_json, track_json, escape(caption));
}

std::string Table::markdown() const {
  std::string s = "|";
  for (const auto& h : header) s += " " + h + " |";
  s += "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) s += "---|";
  s += "\n";
  for (const auto& r : rows) {
    s += "|";
    for (const auto& c : r) s += " " + c + " |";
    s += "\n";
  }
  return s;
}

std::string Table::html() const {
  std::string s = "<table><thead><tr>";
  for (const auto& h : header) s += "<th>" + escape(h) + "</th>";
  s += "</tr></thead><tbody>\n";
  for (const auto& r : rows) {
    s += "<tr>";
    for (const auto& c : r) s += "<td>" + escape(c) + "</td>";
    s += "</tr>\n";
  }
  return s + "</tbody></table>\n";
}

void write_report(const std::filesystem::path& dir, const std::vector<Section>& sections, const std::string& command) {
  std::string html = R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>mavtrack experiments</title>
<style>
body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:14px}
th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}
th{background:#f0f0f0}td:first-child,th:first-child{text-align:left}
figure{margin:1em 0}svg{max-width:100%;height:auto}
nav a{margin-right:1em}
</style></head><body>
<h1>mavtrack experiments</h1>
)";
  html += fmt::format(
      "<p>mavtrack {} &mdash; produced by <code>{}</code>. Every figure's data is in the CSV file of the "
      "same name next to this page.</p>\n<nav>",
      MAVTRACK_VERSION, escape(command));
  for (const Section& s : sections) html += fmt::format("<a href=\"#{}\">{}</a>", s.id, escape(s.title));
  html += "</nav>\n";
  for (const Section& s : sections) {
    html += fmt::format("<section id=\"{}\"><h2>{}</h2>\n<p>{}</p>\n", s.id, escape(s.title), escape(s.text));
    for (const Table& t : s.tables) html += t.html();
    for (const std::string& f : s.figures) {
      std::string svg = read_text(dir / f);
      // Each figure's clip path must have an id of its own once the figures share one page.
      const std::string id = "clip-" + std::filesystem::path(f).stem().string();
      for (std::size_t pos; (pos = svg.find("\"plotarea\"")) != std::string::npos;)
        svg.replace(pos, 10, "\"" + id + "\"");
      for (std::size_t pos; (pos = svg.find("url(#plotarea)")) != std::string::npos;)
        svg.replace(pos, 14, "url(#" + id + ")");
      html += "<figure>" + svg + fmt::format("<figcaption>{}</figcaption></figure>\n", escape(f));
    }
    for (const std::string& v : s.views) html += v;
    html += "</section>\n";
  }
  bool views = false;
  for (const Section& s : sections) views = views || !s.views.empty();
  if (views) {
    if (std::filesystem::exists(kThreeJs)) html += "<script>" + read_text(kThreeJs) + "</script>\n";
    html += std::string("<script>") + kViewScript + "</script>\n";
  }
  html += "</body></html>\n";
  std::ofstream out(dir / "report.html");
  out << html;
  if (!out.flush()) throw InputError(fmt::format("{}: cannot write report.html", dir.string()));
}

}  // namespace mavtrack::cli
