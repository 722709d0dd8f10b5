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
};

/// Writes DIR/report.html with every section (figures inlined) and the software version.
void write_report(const std::filesystem::path& dir, const std::vector<Section>& sections, const std::string& command);

}  // namespace mavtrack::cli
