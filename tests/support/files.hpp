// Files in tests: whole-file reads and writes, per-process temporary paths and a fresh directory
// per test.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace mavtrack::test {

/// The whole file, byte for byte (empty when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The file's lines, without their line ends.
inline std::vector<std::string> lines(const std::filesystem::path& p) {
  std::vector<std::string> out;
  std::ifstream in(p);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

/// Writes `bytes` to `p`, replacing what it held.
inline void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

/// <temporary directory>/mavtrack_<pid>_<name>: a file name no other test process uses.
inline std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("mavtrack_" + std::to_string(::getpid()) + "_" + name);
}

/// A fresh, empty directory, removed with the object: temp_file("<suite>_<test>") of the running
/// test (a parameterised test's '/' become '_'), or temp_file(name).
class TempDir {
 public:
  TempDir() : TempDir(running_test()) {}
  explicit TempDir(const std::string& name) : path_(temp_file(name)) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  static std::string running_test() {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "_" + info->name() : "test";
    for (char& c : name)
      if (c == '/') c = '_';
    return name;
  }

  std::filesystem::path path_;
};

/// A fixture whose every test has its own fresh directory `dir_` (TempDir).
template <class Base = ::testing::Test>
class TempDirTest : public Base {
 protected:
  TempDir tmp_;
  const std::filesystem::path dir_ = tmp_.path();
};

}  // namespace mavtrack::test
