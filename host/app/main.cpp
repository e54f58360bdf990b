// raystack: a GPU ray tracer on Vulkan compute.
#include <iostream>

#include "app/commands.h"

int main(int argc, char** argv)
{
    CLI::App app{"raystack: a GPU ray tracer on Vulkan compute (ray casting, Whitted, path tracing)", "raystack"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "raystack 0.1.0");
    const rs::app::Command commands[] = {rs::app::add_render_command(app), rs::app::add_info_command(app),
                                         rs::app::add_bench_command(app), rs::app::add_view_command(app),
                                         rs::app::add_compare_command(app)};
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "raystack: error: " << e.what() << " (see raystack --help)\n";
        return 2;
    }
    for (const rs::app::Command& command : commands)
        if (command.subcommand->parsed())
            return command.run();
    return 2;
}
