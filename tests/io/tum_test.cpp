// TUM files as written (io/tum.hpp): one state per time, and a failed write names the file.
#include "mavtrack/io/tum.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mavtrack/core/error.hpp"

namespace fs = std::filesystem;

namespace mavtrack {
namespace {

std::vector<std::string> lines(const fs::path& p) {
  std::vector<std::string> out;
  std::ifstream in(p);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(TumWriter, KeepsTheLatestStateOfEachTime) {
  // An HF and an MF estimate at the same time: TUM readers expect strictly increasing times.
  const fs::path path = fs::temp_directory_path() / ("mavtrack_tum_" + std::to_string(::getpid()) + ".tum");
  {
    TumWriter w(path);
    w.write({1.0, {1, 0, 0}});
    w.write({1.0, {2, 0, 0}});
    w.comment("note");
    w.write({2.0, {3, 0, 0}});
    w.write({2.0, {4, 0, 0}});
    w.write({2.5, {5, 0, 0}});
    w.close();
  }
  const std::vector<std::string> l = lines(path);
  ASSERT_EQ(l.size(), 4u);
  EXPECT_THAT(l[0], ::testing::StartsWith("1.000000000 2.000000 "));
  EXPECT_EQ(l[1], "# note");
  EXPECT_THAT(l[2], ::testing::StartsWith("2.000000000 4.000000 "));
  EXPECT_THAT(l[3], ::testing::StartsWith("2.500000000 5.000000 "));
  const std::vector<TumPose> back = read_tum(path);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].p.x(), 2.0);
  // The destructor writes the held pose too.
  {
    TumWriter w(path);
    w.write({1.0, {7, 0, 0}});
  }
  EXPECT_EQ(read_tum(path).size(), 1u);
  fs::remove(path);
}

TEST(TumWriter, AFailedWriteNamesTheFile) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  TumWriter w("/dev/full");
  w.write({1.0, {1, 0, 0}});
  try {
    w.write({2.0, {1, 0, 0}});  // writes the first pose
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("/dev/full: write failed (No space left on device)"));
  }
}

}  // namespace
}  // namespace mavtrack
