// raystack: a GPU ray tracer on Vulkan compute.
#include <iostream>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "app/commands.h"

namespace {

// glibc returns large freed blocks to the system at once (each allocation over its mmap threshold is a
// mapping of its own, and the heap top is trimmed past the trim threshold), so every BVH build faults its
// large temporary arrays (primitive records, subtree nodes, bins) in afresh, 4 KiB at a time. Kept for reuse
// instead, a second build in the same process (the bench's repeats, the viewer reloading a scene, a server
// rendering scene after scene) ran 9-12% faster at 100k triangles (docs/benchmarks.md, "Builder on all
// threads"). 32 MiB is the largest mmap threshold glibc accepts; larger arrays are still their own mappings.
void keep_freed_memory_for_reuse()
{
#if defined(__GLIBC__)
    (void)mallopt(M_MMAP_THRESHOLD, 32 << 20); // advice: glibc keeps its defaults where it refuses
    (void)mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

} // namespace

int main(int argc, char** argv)
{
    keep_freed_memory_for_reuse();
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
