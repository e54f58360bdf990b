#include "bench/external_batch.h"

#include <cstdio>

#include "bench/batch_files.h"
#include "bench/gpu_tracer.h"
#include "bench/measurement.h"
#include "bench/traced_scene.h"
#include "gpu/vulkan_context.h"

namespace rs::bench {

int run_external_batch(const ExternalBatchOptions& options, std::ostream& out, std::ostream& log)
{
    try {
        // Both files are read and checked before the device starts, so a bad file fails fast.
        const MeshFile mesh = read_mesh_file(options.mesh);
        const std::vector<gpu::TraceRay> rays = read_ray_file(options.rays);
        const std::vector<glm::vec3> soup = mesh.soup();
        double build_seconds = 0.0;
        const TracedScene scene = prepare_scene(soup, bvh_options_for(soup.size() / 3), &build_seconds);

        VulkanContext context({options.validate, options.device});
        GpuTracer tracer(context, scene);
        tracer.set_rays(rays);
        const RayOrdering ordering = options.reorder ? RayOrdering::by_origin : RayOrdering::as_given;
        tracer.trace(options.any_hit, ordering); // warm-up
        // An empty batch is valid (HIT1 has a count of 0 for it) but has nothing to time.
        const Measurement rate = rays.empty() ? Measurement{}
                                              : measure_rate(options.repeats, double(rays.size()) * 1e-6,
                                                             [&] { return tracer.trace(options.any_hit, ordering); });
        const std::vector<gpu::TraceHit> hits = tracer.hits();
        const HitTotals totals = hit_totals(hits);
        if (!options.out.empty())
            write_hit_file(options.out, hits);

        char rate_text[160];
        if (rays.empty())
            std::snprintf(rate_text, sizeof(rate_text), "no rays, nothing to time");
        else
            std::snprintf(rate_text, sizeof(rate_text), "%.3f Mrays/s (median of %d, %.3f..%.3f)%s", rate.median, rate.repeats,
                          rate.min, rate.max, rate.spread_too_wide() ? " (spread too wide to trust)" : "");
        char line[768];
        std::snprintf(line, sizeof(line),
                      "%zu rays (%s, %s) against %zu triangles on %s: %s\n"
                      "hits: %zu\nsum of hit distances: %.9g%s\nBVH build: %.3f s\n",
                      rays.size(), options.any_hit ? "any hit" : "closest hit",
                      options.reorder ? "reordered by origin on the device, timed" : "as given", mesh.triangles.size(),
                      context.info().name.c_str(), rate_text, totals.hits, totals.distance_sum,
                      options.any_hit ? " (any hit: each blocked ray counts its tfar)" : "", build_seconds);
        out << line;
        if (context.validating() && context.validation_messages() > 0) {
            log << "raystack: error: " << context.validation_messages() << " Vulkan validation message(s)\n";
            return 1;
        }
        return 0;
    } catch (const std::exception& e) {
        log << "raystack: error: " << e.what() << "\n";
        return 1;
    }
}

} // namespace rs::bench
