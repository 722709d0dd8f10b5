// The mavtrack command-line front end: one function per sub-command.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

namespace mavtrack::cli {

/// Registers the sub-commands on `app`.
void add_simulate(CLI::App& app);
void add_track(CLI::App& app);
void add_eval(CLI::App& app);
void add_demo(CLI::App& app);
void add_experiment(CLI::App& app);

}  // namespace mavtrack::cli
