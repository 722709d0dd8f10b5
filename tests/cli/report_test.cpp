// The experiments' report: report.html is self-contained (nothing fetched from the network) and
// renders in a real browser (headless Chromium): a non-blank screenshot with the figures' colours
// and no script errors on the console.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "support/files.hpp"

namespace fs = std::filesystem;

namespace {

int run_command(const std::string& cmd, std::string* output = nullptr) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> buf{};
  std::string out;
  while (fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = pclose(p);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

using mavtrack::test::slurp;

// --- A minimal PNG reader (8-bit RGB/RGBA, not interlaced: what Chromium writes). ------------------

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // 3 bytes per pixel, row-major
};

std::uint32_t be32(const std::string& s, std::size_t at) {
  return (std::uint32_t{static_cast<std::uint8_t>(s[at])} << 24) |
         (std::uint32_t{static_cast<std::uint8_t>(s[at + 1])} << 16) |
         (std::uint32_t{static_cast<std::uint8_t>(s[at + 2])} << 8) |
         std::uint32_t{static_cast<std::uint8_t>(s[at + 3])};
}

int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

std::optional<Image> read_png(const fs::path& path, std::string& error) {
  const std::string s = slurp(path);
  if (s.size() < 8 || s.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) {
    error = "not a PNG";
    return std::nullopt;
  }
  Image img;
  int channels = 0;
  std::string idat;
  for (std::size_t at = 8; at + 12 <= s.size();) {
    const std::uint32_t len = be32(s, at);
    const std::string type = s.substr(at + 4, 4);
    if (at + 12 + len > s.size()) break;
    const std::string data = s.substr(at + 8, len);
    if (type == "IHDR") {
      img.width = static_cast<int>(be32(data, 0));
      img.height = static_cast<int>(be32(data, 4));
      const int depth = static_cast<std::uint8_t>(data[8]), colour = static_cast<std::uint8_t>(data[9]);
      const int interlace = static_cast<std::uint8_t>(data[12]);
      channels = colour == 2 ? 3 : colour == 6 ? 4 : 0;
      if (depth != 8 || channels == 0 || interlace != 0) {
        error = "unsupported PNG format (depth " + std::to_string(depth) + ", colour type " + std::to_string(colour) +
                ", interlace " + std::to_string(interlace) + ")";
        return std::nullopt;
      }
    } else if (type == "IDAT") {
      idat += data;
    } else if (type == "IEND") {
      break;
    }
    at += 12 + len;
  }
  if (channels == 0 || img.width <= 0 || img.height <= 0) {
    error = "no IHDR";
    return std::nullopt;
  }
  const std::size_t stride = static_cast<std::size_t>(img.width) * channels;
  std::vector<std::uint8_t> raw((stride + 1) * img.height);
  uLongf raw_len = raw.size();
  if (uncompress(raw.data(), &raw_len, reinterpret_cast<const Bytef*>(idat.data()), idat.size()) != Z_OK ||
      raw_len != raw.size()) {
    error = "corrupt image data";
    return std::nullopt;
  }
  // Undo the per-row filters (PNG spec, section 9).
  std::vector<std::uint8_t> prev(stride, 0), cur(stride);
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  for (int y = 0; y < img.height; ++y) {
    const std::uint8_t* row = raw.data() + y * (stride + 1);
    const int filter = row[0];
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= static_cast<std::size_t>(channels) ? cur[i - channels] : 0, b = prev[i];
      const int c = i >= static_cast<std::size_t>(channels) ? prev[i - channels] : 0;
      const int pred = filter == 0 ? 0 : filter == 1 ? a : filter == 2 ? b : filter == 3 ? (a + b) / 2 : paeth(a, b, c);
      cur[i] = static_cast<std::uint8_t>(row[1 + i] + pred);
    }
    for (int x = 0; x < img.width; ++x)
      for (int k = 0; k < 3; ++k)
        img.rgb[(static_cast<std::size_t>(y) * img.width + x) * 3 + k] = cur[x * channels + k];
    std::swap(prev, cur);
  }
  return img;
}

std::string chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return "";
}

class Report : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("mavtrack_report_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    // The smallest experiment: the validation study's quick grid takes about a second.
    std::string out;
    code_ = run_command(
        std::string(MAVTRACK_CLI) + " experiment validation --quick --jobs 2 --out " + (*dir_ / "out").string(), &out);
    log_ = new std::string(out);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete log_;
  }
  void SetUp() override { ASSERT_EQ(code_, 0) << *log_; }

  static fs::path html() { return *dir_ / "out" / "report.html"; }

  // Runs headless Chromium on the report with its own profile; `extra` selects the output.
  static int browse(const std::string& extra, const fs::path& log) {
    const std::string cmd =
        "timeout 120 " + chromium() +
        " --headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking --disable-dev-shm-usage "
        "--user-data-dir=" +
        (*dir_ / "profile").string() + " " + extra + " file://" + html().string() + " > " + log.string();
    return run_command(cmd);
  }

  static fs::path* dir_;
  static std::string* log_;
  static int code_;
};

fs::path* Report::dir_ = nullptr;
std::string* Report::log_ = nullptr;
int Report::code_ = -1;

}  // namespace

TEST_F(Report, WritesTheValidationFiguresAndTables) {
  const std::string page = slurp(html());
  EXPECT_NE(page.find("<section id=\"validation\">"), std::string::npos);
  for (const char* f : {"validation_roc.svg", "validation_iou_horizon.svg", "validation_distance_horizon.svg"}) {
    EXPECT_TRUE(fs::exists(*dir_ / "out" / f)) << f;
    EXPECT_NE(page.find(std::string("<figcaption>") + f), std::string::npos) << f;
  }
  // Every figure is inlined, each with its own clip path.
  std::size_t svgs = 0;
  for (std::size_t at = 0; (at = page.find("<svg", at)) != std::string::npos; ++at) ++svgs;
  EXPECT_EQ(svgs, 3u);
  EXPECT_EQ(page.find("\"plotarea\""), std::string::npos);
  // The interactive views of three validation windows, with their cloud and track.
  std::size_t views = 0;
  for (std::size_t at = 0; (at = page.find("<canvas class=\"mavtrack-view\"", at)) != std::string::npos; ++at) ++views;
  EXPECT_EQ(views, 3u);
  EXPECT_NE(page.find("data-view='{\"points\":[["), std::string::npos);
  EXPECT_TRUE(fs::exists(*dir_ / "out" / "validation.csv"));
  EXPECT_TRUE(fs::exists(*dir_ / "out" / "validation.md"));
}

// The page without the bodies of its inline scripts (three.js mentions src and href in code).
std::string without_scripts(const std::string& page) {
  std::string out;
  std::size_t at = 0;
  for (std::size_t open; (open = page.find("<script", at)) != std::string::npos;) {
    const std::size_t tag_end = page.find('>', open), close = page.find("</script>", open);
    if (tag_end == std::string::npos || close == std::string::npos) break;
    out += page.substr(at, tag_end + 1 - at);  // the tag itself stays: a src attribute would show
    at = close;
  }
  return out + page.substr(at);
}

TEST_F(Report, IsSelfContained) {
  const std::string page = without_scripts(slurp(html()));
  // Every reference is in-page (#id) or inline (data:); nothing to fetch, nothing to import.
  const std::regex ref(R"re((?:src|href)\s*=\s*(?:"([^"]*)"|'([^']*)'|([^\s>]+)))re", std::regex::icase);
  int refs = 0;
  for (auto it = std::sregex_iterator(page.begin(), page.end(), ref); it != std::sregex_iterator(); ++it) {
    const std::string v = (*it)[1].matched ? (*it)[1].str() : (*it)[2].matched ? (*it)[2].str() : (*it)[3].str();
    EXPECT_TRUE(v.rfind("#", 0) == 0 || v.rfind("data:", 0) == 0) << "external reference: " << v;
    ++refs;
  }
  EXPECT_GT(refs, 0);  // the navigation links are found, so the pattern works
  const std::regex url(R"re(url\(\s*['"]?([^'")]*))re", std::regex::icase);
  for (auto it = std::sregex_iterator(page.begin(), page.end(), url); it != std::sregex_iterator(); ++it)
    EXPECT_EQ((*it)[1].str().rfind("#", 0), 0u) << "external url(): " << (*it)[1].str();
  EXPECT_EQ(page.find("@import"), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);  // stylesheets and icons are always fetched
}

TEST_F(Report, RendersInHeadlessChromium) {
  if (chromium().empty()) GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh installs it)";
  const fs::path png = *dir_ / "shot.png", log = *dir_ / "chromium.log";
  constexpr int kWidth = 1200, kHeight = 1800;
  ASSERT_EQ(browse("--enable-logging=stderr --v=0 --window-size=" + std::to_string(kWidth) + "," +
                       std::to_string(kHeight) + " --screenshot=" + png.string() + " 2>&1",
                   log),
            0)
      << slurp(log);
  // Console output of the page: script errors would show up as "Uncaught ..." or ERROR:CONSOLE.
  std::istringstream lines(slurp(log));
  for (std::string line; std::getline(lines, line);) {
    EXPECT_EQ(line.find("Uncaught"), std::string::npos) << line;
    EXPECT_EQ(line.find("ERROR:CONSOLE"), std::string::npos) << line;
  }

  std::string error;
  const std::optional<Image> img = read_png(png, error);
  ASSERT_TRUE(img) << png << ": " << error;
  EXPECT_EQ(img->width, kWidth);
  EXPECT_EQ(img->height, kHeight);
  // Rendered, not blank: text and tables (dark pixels) and the plots' coloured series.
  std::size_t dark = 0, coloured = 0, blue = 0;
  const std::size_t n = static_cast<std::size_t>(img->width) * img->height;
  for (std::size_t i = 0; i < n; ++i) {
    const int r = img->rgb[3 * i], g = img->rgb[3 * i + 1], b = img->rgb[3 * i + 2];
    dark += r + g + b < 200;
    coloured += std::max({r, g, b}) - std::min({r, g, b}) > 80;
    blue += std::abs(r - 0x1f) < 40 && std::abs(g - 0x77) < 40 && std::abs(b - 0xb4) < 40;  // the Tello's series
  }
  EXPECT_GT(static_cast<double>(dark) / n, 0.005) << "no text rendered";
  EXPECT_GT(coloured, 500u) << "no plot series rendered";
  EXPECT_GT(blue, 100u) << "the figures' first colour is missing";
}

TEST_F(Report, ChromiumSeesEveryFigureInTheDom) {
  if (chromium().empty()) GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh installs it)";
  const fs::path dom = *dir_ / "dom.html";
  ASSERT_EQ(browse("--dump-dom 2>/dev/null", dom), 0);
  const std::string page = slurp(dom);
  std::size_t svgs = 0;
  for (std::size_t at = 0; (at = page.find("<svg", at)) != std::string::npos; ++at) ++svgs;
  EXPECT_EQ(svgs, 3u) << page.substr(0, 2000);
  EXPECT_NE(page.find("id=\"validation\""), std::string::npos);
}
