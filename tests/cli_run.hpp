// Runs the mavtrack command line (MAVTRACK_CLI, set by the build) and captures what it prints:
// the one helper of every test that checks exit codes and messages.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace cli_run {

struct Result {
  int code;
  std::string output;  // stdout and stderr
};

inline Result run(const std::string& args) {
  const std::string cmd = std::string(MAVTRACK_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace cli_run
