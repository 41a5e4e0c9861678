#pragma once
// The table of skelnav's subcommands: one file per subcommand, each adding itself
// to the CLI11 app with its options struct and its run function.

#include <CLI/CLI.hpp>

namespace skelnav::cli {

// (one declaration per subcommand file, in the order of kCommands in main.cpp)

}  // namespace skelnav::cli
