// The raystack subcommands. Each registers its options on the CLI and returns the process exit code:
// 0 success, 1 a failure at run time (bad scene file, device error), 2 a usage error.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace rs::app {

struct Command {
    CLI::App* subcommand; // owned by the parent CLI::App
    std::function<int()> run;
};

Command add_render_command(CLI::App& app);
Command add_info_command(CLI::App& app);
Command add_bench_command(CLI::App& app);
Command add_view_command(CLI::App& app);
Command add_compare_command(CLI::App& app);

} // namespace rs::app
