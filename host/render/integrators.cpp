#include "render/integrators.h"

#include "packed/packed_scene.h"

#include <algorithm>
#include <stdexcept>

namespace rs {

const std::vector<IntegratorInfo>& integrators()
{
    static const std::vector<IntegratorInfo> list = {
        {"raycast", "ray casting (Appel 1968): nearest hit, Phong shading, one shadow ray per light", 1},
        {"whitted", "Whitted ray tracing (1980): the ray tree of mirror reflection and refraction, Fresnel, soft "
                    "shadows from area lights, glossy reflection",
         // Ray-tree nodes a sample may visit: a glass-and-mirror tree to depth 5 (2^5 - 1) and change.
         32},
        {"path", "Monte Carlo path tracing: glTF PBR materials, next-event estimation with MIS, environment "
                 "lighting, progressive",
         16},
    };
    return list;
}

const IntegratorInfo& integrator_info(const std::string& name)
{
    for (const IntegratorInfo& i : integrators())
        if (i.name == name)
            return i;
    throw std::out_of_range("unknown integrator '" + name + "'");
}

std::uint32_t samples_per_dispatch(const std::string& integrator, const PackedScene& scene)
{
    constexpr std::uint64_t unlimited = 1u << 16, loop_limit = 65535;
    const std::uint64_t segments = integrator_info(integrator).max_segments;
    if (segments == 0)
        return unlimited;
    // A ray's loop turns, at worst: every node and every triangle, and with the while-while loop
    // (lib/traverse.glsl) a turn of the outer loop for every node besides its turn of the inner one.
    std::uint64_t per_ray = 2 * scene.bvh.nodes.size() + scene.triangles.size() + 1;
    std::uint64_t rays = 3 + scene.lights.size();
    std::uint64_t per_sample = segments * (rays * per_ray + 64 + scene.lights.size());
    return std::uint32_t(std::clamp<std::uint64_t>(loop_limit / per_sample, 4, 64));
}

bool is_integrator(const std::string& name)
{
    const auto& list = integrators();
    return std::any_of(list.begin(), list.end(), [&](const IntegratorInfo& i) { return i.name == name; });
}

} // namespace rs
