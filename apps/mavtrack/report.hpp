// The experiments' report: tables (Markdown and HTML) and one self-contained HTML page with the
// figures inlined, readable without network access.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace mavtrack::cli {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  std::string markdown() const;
  std::string html() const;
};

/// One experiment's part of the report.
struct Section {
  std::string id, title;
  std::string text;  ///< a paragraph saying what was run and how to read it
  std::vector<Table> tables;
  std::vector<std::string> figures;  ///< SVG files in the output directory
  /// Interactive 3D views after the figures: each a cloud and a track (view_markup()).
  std::vector<std::string> views;
};

/// Markup of one interactive view: `points` and `track` as JSON arrays of [x, y, z] (metres,
/// around the origin), drawn with three.js when the page has it and WebGL works, else on a 2D
/// canvas; drag to rotate.
std::string view_markup(const std::string& points_json, const std::string& track_json, const std::string& caption);

/// Writes DIR/report.html with every section (figures inlined) and the software version.
void write_report(const std::filesystem::path& dir, const std::vector<Section>& sections, const std::string& command);

}  // namespace mavtrack::cli
