// skelnav: distance-field skeletons and virtual navigation in volumetric data.
// Dispatches to one subcommand per file (see subcommands.hpp); maps errors to the
// named exit statuses: 0 ok, 1 internal failure, 2 bad input, 130 cancelled.

#include <cstdio>
#include <exception>

#include "cli_common.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/core/freed_memory_reuse.hpp"
#include "subcommands.hpp"

namespace {

using AddCommand = void (*)(CLI::App&);
// Order here is the order of `skelnav --help`.
constexpr AddCommand kCommands[] = {
    skelnav::cli::add_info_command,
    skelnav::cli::add_region_command,
    skelnav::cli::add_skeleton_command,
    skelnav::cli::add_navigate_command,
    skelnav::cli::add_render_command,
    skelnav::cli::add_flythrough_command,
    skelnav::cli::add_coverage_command,
    skelnav::cli::add_transfer_command,
    skelnav::cli::add_phantom_command,
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skelnav: distance-field skeletons and virtual navigation in CT/MR volumes", "skelnav"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "skelnav 0.1.0");
  for (AddCommand add : kCommands)
    if (add) add(app);
  skelnav::cli::cancel_on_stop_signals();
  // (Slab after slab and stage after stage, buffers of a few MB are made and freed: kept for
  // reuse, they are not faulted in again. core/freed_memory_reuse.hpp.)
  skelnav::keep_freed_memory_for_reuse();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // (As every other error reads, not CLI11's bare message.)
    std::fprintf(stderr, "skelnav: error: %s\nRun with --help for more information.\n", e.what());
    return skelnav::kExitBadInput;
  } catch (const skelnav::InputError& e) {
    std::fprintf(stderr, "skelnav: error: %s\n", e.what());
    return skelnav::kExitBadInput;
  } catch (const skelnav::Cancelled&) {
    std::fprintf(stderr, "skelnav: cancelled; no partial output was kept\n");
    return skelnav::kExitCancelled;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "skelnav: error: out of memory; try a smaller region or crop the scan\n");
    return skelnav::kExitInternal;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skelnav: internal error: %s\n", e.what());
    return skelnav::kExitInternal;
  }
  return skelnav::kExitOk;
}
