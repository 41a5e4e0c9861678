#pragma once
// The table of skelnav's subcommands: one file per subcommand, each adding itself
// to the CLI11 app with its options struct and its run function.

#include <CLI/CLI.hpp>

namespace skelnav::cli {

// (one declaration per subcommand file, in the order of kCommands in main.cpp)

void add_info_command(CLI::App& app);    // info_command.cpp
void add_region_command(CLI::App& app);  // region_command.cpp
void add_skeleton_command(CLI::App& app);  // skeleton_command.cpp
void add_navigate_command(CLI::App& app);  // navigate_command.cpp
void add_render_command(CLI::App& app);      // render_command.cpp
void add_flythrough_command(CLI::App& app);  // flythrough_command.cpp
void add_coverage_command(CLI::App& app);    // coverage_command.cpp
void add_transfer_command(CLI::App& app);    // transfer_command.cpp
void add_phantom_command(CLI::App& app);   // phantom_command.cpp

}  // namespace skelnav::cli
