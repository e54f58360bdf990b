// raystack render: a headless, offscreen render of a scene file to PNG or EXR.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <unistd.h>

#include "app/commands.h"
#include "gpu/vk_check.h"
#include "image/image_io.h"
#include "packed/packed_scene.h"
#include "render/integrators.h"
#include "render/renderer.h"
#include "scene/scene_defaults.h"
#include "scene/scene_error.h"
#include "scene/scene_loader.h"

namespace rs::app {

namespace {

struct RenderOptions {
    std::string scene;
    std::string output;
    std::optional<std::uint32_t> width;
    std::optional<std::uint32_t> height;
    std::uint32_t spp = 1;
    std::string integrator = "raycast";
    std::uint32_t seed = 0;
    std::optional<std::uint32_t> device;
    bool validate = false;
    bool stats = false;
    float exposure = 0.0f;
    std::string tonemap = "none";
};

// The image size: what the options say, the missing side from the camera's aspect ratio, else square.
std::pair<std::uint32_t, std::uint32_t> image_size(const RenderOptions& o, const Camera& camera)
{
    float aspect = camera.aspect.value_or(1.0f);
    std::uint32_t w = o.width.value_or(0), h = o.height.value_or(0);
    if (!w && !h)
        w = 512;
    if (!w)
        w = std::max<std::uint32_t>(1, std::uint32_t(std::lround(float(h) * aspect)));
    if (!h)
        h = std::max<std::uint32_t>(1, std::uint32_t(std::lround(float(w) / aspect)));
    return {w, h};
}

void print_stats(const PackedScene& packed)
{
    const BvhStats& s = packed.bvh_stats;
    std::fprintf(stderr,
                 "raystack: BVH over %zu triangles: built in %.3f s (%.2f Mtriangles/s), %zu nodes, %zu leaves, "
                 "leaf size %zu..%zu (mean %.2f), depth %zu, SAH cost %.2f; %zu bytes on the device\n",
                 packed.triangles.size(), s.build_seconds,
                 s.build_seconds > 0 ? double(packed.triangles.size()) / s.build_seconds * 1e-6 : 0.0, s.node_count,
                 s.leaf_count, s.min_leaf_size, s.max_leaf_size, s.mean_leaf_size, s.depth, s.sah_cost,
                 packed.bvh.nodes.size() * sizeof(gpu::BvhNode) + packed.triangles.size() * sizeof(gpu::Triangle) +
                     packed.shading.size() * sizeof(gpu::TriangleShading));
}

int run_render(const RenderOptions& o)
{
    auto start = std::chrono::steady_clock::now();
    ToneMapping mapping{o.exposure, *parse_tone_curve(o.tonemap)};
    try {
        image_format_for(o.output);
    } catch (const ImageError& e) {
        std::cerr << "raystack: error: " << e.what() << "\n";
        return 2;
    }
    try {
        Scene scene = load_scene(o.scene, std::cerr);
        // The path tracer samples emissive surfaces and the environment itself: a stand-in point light
        // only where nothing else lights the scene.
        complete_scene(scene, std::cerr,
                       o.integrator == "path" ? LightSources::punctual_and_emitters : LightSources::punctual_only);
        PackedScene packed = pack_scene(scene);
        if (o.stats)
            print_stats(packed);
        auto [width, height] = image_size(o, *scene.camera);
        gpu::FrameParams frame = make_frame_params(*scene.camera, packed, width, height, o.seed, o.spp > 1);

        VulkanContext context({o.validate, o.device});
        Renderer renderer(context, packed, o.integrator, frame);
        bool tty = isatty(STDERR_FILENO);
        renderer.add_samples(o.spp, [&](std::uint32_t done) {
            if (tty)
                std::fprintf(stderr, "\rraystack: %u/%u spp", done, o.spp);
        });
        if (tty)
            std::fprintf(stderr, "\r");
        Image image = renderer.mean();
        RenderCounts counts = renderer.counts();
        double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (context.validation_messages() > 0) {
            std::cerr << "raystack: error: the Vulkan validation layers reported " << context.validation_messages()
                      << " message(s); no image written\n";
            return 1;
        }
        write_image(o.output, image, mapping);
        double gpu = renderer.gpu_seconds();
        std::fprintf(stderr, "raystack: %ux%u, %u spp, %s on %s: %.2f s total, %.2f s on the GPU, %.2f Mrays/s\n", width,
                     height, o.spp, o.integrator.c_str(), context.info().name.c_str(), seconds, gpu,
                     gpu > 0 ? double(counts.rays) / gpu * 1e-6 : 0.0);
        if (counts.nonfinite_samples)
            std::fprintf(stderr, "raystack: warning: %u samples were NaN or infinite and were dropped\n",
                         counts.nonfinite_samples);
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "raystack: error: " << e.what() << "\n";
        return 1;
    }
}

} // namespace

Command add_render_command(CLI::App& app)
{
    auto o = std::make_shared<RenderOptions>();
    CLI::App* sub = app.add_subcommand("render", "Render a scene headless, to a PNG or EXR file");
    sub->add_option("scene", o->scene, "Scene file (.gltf, .glb)")->required();
    sub->add_option("-o,--output", o->output, "Output image: .png (tone-mapped 8-bit sRGB) or .exr (linear float RGB)")
        ->required();
    sub->add_option("--width", o->width, "Image width in pixels (default 512, or from --height and the camera's aspect)")
        ->check(CLI::Range(1u, 16384u));
    sub->add_option("--height", o->height, "Image height in pixels (default from the width and the camera's aspect)")
        ->check(CLI::Range(1u, 16384u));
    sub->add_option("--spp", o->spp, "Samples per pixel; more than 1 spreads them over the pixel (box filter)")
        ->check(CLI::Range(1u, 1u << 20));
    std::vector<std::string> names;
    for (const IntegratorInfo& i : integrators())
        names.push_back(i.name);
    sub->add_option("--integrator", o->integrator, "Integrator")->check(CLI::IsMember(names))->capture_default_str();
    sub->add_option("--seed", o->seed, "Seed of the random numbers (same seed, same image)")->capture_default_str();
    sub->add_option("--device", o->device, "Index of the Vulkan device to use (see raystack info)");
    sub->add_flag("--validate", o->validate, "Enable the Vulkan validation layers; any message fails the render");
    sub->add_flag("--stats", o->stats, "Print BVH statistics");
    sub->add_option("--exposure", o->exposure, "PNG only: exposure in stops")->check(CLI::Range(-20.0f, 20.0f));
    sub->add_option("--tonemap", o->tonemap, "PNG only: tone curve")
        ->check(CLI::IsMember({"none", "reinhard", "aces"}))
        ->capture_default_str();
    return {sub, [o]() { return run_render(*o); }};
}

} // namespace rs::app
