// Shared by the fuzz targets: the readers take file paths, so each input is written to a
// per-process temporary file; a PointSource is drained to its end. InputError is the expected
// outcome for bad input; any other exception escapes and aborts the run (a finding).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "mavtrack/core/error.hpp"
#include "mavtrack/core/point.hpp"

namespace mavtrack::fuzz {

class InputFile {
 public:
  explicit InputFile(const std::string& extension)
      : path_(dir() / ("mavtrack_fuzz_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++) + extension)) {
  }
  ~InputFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  /// Replaces the file's content with the fuzz input.
  const std::filesystem::path& write(const std::uint8_t* data, std::size_t size) const {
    FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f) std::abort();
    if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
    if (std::fclose(f) != 0) std::abort();
    return path_;
  }

 private:
  // A RAM disk when there is one: writing each input to a disk-backed /tmp is 7x slower.
  static std::filesystem::path dir() {
    std::error_code ec;
    if (std::filesystem::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0) return "/dev/shm";
    return std::filesystem::temp_directory_path();
  }
  static int& counter() {
    static int n = 0;
    return n;
  }
  std::filesystem::path path_;
};

/// Reads `source` to its end (a stream that never ends is caught by the run's -timeout).
inline std::uint64_t drain(PointSource& source) {
  PointChunk chunk;
  std::uint64_t points = 0;
  while (source.next(chunk)) points += chunk.points.size();
  return points;
}

}  // namespace mavtrack::fuzz
