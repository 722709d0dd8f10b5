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

}  // namespace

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
    html += "</section>\n";
  }
  html += "</body></html>\n";
  std::ofstream out(dir / "report.html");
  out << html;
  if (!out.flush()) throw InputError(fmt::format("{}: cannot write report.html", dir.string()));
}

}  // namespace mavtrack::cli
