// mavtrack: track a known MAV in Livox lidar point clouds with adaptive scan-frame integration.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "mavtrack/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"mavtrack: MAV tracking in Livox lidar point clouds with adaptive scan-frame integration"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(MAVTRACK_VERSION));
  mavtrack::cli::add_demo(app);
  mavtrack::cli::add_simulate(app);
  mavtrack::cli::add_track(app);
  mavtrack::cli::add_eval(app);
  mavtrack::cli::add_experiment(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 1;
  } catch (const mavtrack::InputError& e) {
    std::fflush(stdout);
    fmt::print(stderr, "mavtrack: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    fmt::print(stderr, "mavtrack: internal error: {}\n", e.what());
    return 3;
  }
  return 0;
}
