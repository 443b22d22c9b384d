#pragma once
// `molten wedge validate|plan|run|submit|status|collect` (docs/wedges.md).
#include <CLI/CLI.hpp>

namespace molten_cli {

struct WedgeCommand;
/// Adds the `wedge` subcommand and its own subcommands to app.
WedgeCommand* addWedgeCommand(CLI::App& app);
bool wedgeParsed(const WedgeCommand* command);
/// Runs the parsed wedge subcommand; returns the exit code.
int runWedgeCommand(const WedgeCommand* command);

}  // namespace molten_cli
