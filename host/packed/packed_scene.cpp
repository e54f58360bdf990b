#include "packed/packed_scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "bvh/bvh.h"
#include "packed/hit_filter.h"
#include "packed/primitives.h"
#include "scene/material.h"
#include "shared/tangent_encoding.h"

namespace rs {

gpu::Light to_gpu_light(const Light& light)
{
    gpu::Light g{};
    g.position = glm::vec4(light.position, light.range);
    g.direction = glm::vec4(glm::normalize(light.direction), 0.0f);
    g.intensity = glm::vec4(light.color * light.intensity, 0.0f);
    float cos_outer = std::cos(light.outer_cone);
    float cos_inner = std::cos(light.inner_cone);
    g.cone = glm::vec4(cos_outer, 1.0f / std::max(cos_inner - cos_outer, 1e-4f), 0.0f, 0.0f);
    switch (light.kind) {
    case Light::Kind::point: g.kind.x = gpu::RS_LIGHT_POINT; break;
    case Light::Kind::spot: g.kind.x = gpu::RS_LIGHT_SPOT; break;
    case Light::Kind::directional: g.kind.x = gpu::RS_LIGHT_DIRECTIONAL; break;
    case Light::Kind::area: // its radiance is its material's emission; pack_scene fills in its emitters
        g.kind.x = gpu::RS_LIGHT_AREA;
        g.intensity = glm::vec4(0.0f);
        break;
    }
    return g;
}

std::vector<gpu::Emitter> build_emitters(const std::vector<gpu::Triangle>& triangles,
                                         const std::vector<gpu::Material>& materials)
{
    // Power of a Lambertian emitter: pi x radiance x area (per face), taken in luminance (Rec. 709 Y).
    std::vector<gpu::Emitter> emitters;
    std::vector<double> power;
    double total = 0.0;
    for (std::uint32_t i = 0; i < triangles.size(); ++i) {
        const gpu::Triangle& t = triangles[i];
        glm::vec3 e(materials[t.material].emission);
        float luminance = 0.2126f * e.r + 0.7152f * e.g + 0.0722f * e.b;
        float area = primitive_area(t);
        if (!(luminance > 0.0f) || !(area > 0.0f) || !std::isfinite(area))
            continue;
        emitters.push_back({i, 0.0f, 0.0f, area});
        power.push_back(double(luminance) * area);
        total += power.back();
    }
    // Grouped by material, so that an area light's primitives (it owns its material) are one range; within
    // a material in scene order (Triangle::source), not leaf order, so that the table does not depend on
    // how the BVH was built: the instanced and the flattened packing of a scene (docs/instancing.md) have
    // different world BLASes, but pick the same emitter for the same random number.
    std::vector<std::size_t> order(emitters.size());
    for (std::size_t k = 0; k < order.size(); ++k)
        order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        const gpu::Triangle& ta = triangles[emitters[a].primitive];
        const gpu::Triangle& tb = triangles[emitters[b].primitive];
        return ta.material != tb.material ? ta.material < tb.material : ta.source < tb.source;
    });
    std::vector<gpu::Emitter> sorted_emitters;
    std::vector<double> sorted_power;
    for (std::size_t k : order) {
        sorted_emitters.push_back(emitters[k]);
        sorted_power.push_back(power[k]);
    }
    emitters.swap(sorted_emitters);
    power.swap(sorted_power);
    double running = 0.0;
    for (std::size_t k = 0; k < emitters.size(); ++k) {
        running += power[k];
        emitters[k].pmf = float(power[k] / total);
        emitters[k].cdf = k + 1 == emitters.size() ? 1.0f : float(running / total);
    }
    return emitters;
}

void append_triangle(PackedScene& packed, const TriangleSoup& soup, std::uint32_t index, std::uint32_t source)
{
    gpu::Triangle t{};
    t.v0 = soup.positions[3 * index + 0];
    t.v1 = soup.positions[3 * index + 1];
    t.v2 = soup.positions[3 * index + 2];
    t.material = soup.materials[index];
    t.source = source;
    t.flags = gpu::RS_TRIANGLE_HAS_NORMALS;
    packed.triangles.push_back(t);
    gpu::TriangleShading s{};
    // w: the vertex tangent, packed (shared/tangent_encoding.h); 0.0 when the mesh has none.
    auto tangent = [&](int k) {
        glm::vec4 t = soup.tangents[3 * index + std::size_t(k)];
        return t.w == 0.0f ? 0.0f : gpu::encode_tangent(t);
    };
    s.n0 = glm::vec4(soup.normals[3 * index + 0], tangent(0));
    s.n1 = glm::vec4(soup.normals[3 * index + 1], tangent(1));
    s.n2 = glm::vec4(soup.normals[3 * index + 2], tangent(2));
    packed.shading.push_back(s);
    auto uv = [&](int k) { return glm::vec4(soup.texcoords0[3 * index + k], soup.texcoords1[3 * index + k]); };
    packed.texcoords.push_back(gpu::TriangleTexcoords{uv(0), uv(1), uv(2)});
}

PackedScene pack_scene(const Scene& scene, std::optional<BvhBuildOptions> given_options, Instancing instancing)
{
    PackedScene packed;
    // Meshes placed more than once are stored once with their own BLAS (docs/instancing.md); the rest is
    // flattened into the world BLAS as a scene without repeated meshes always is.
    const std::vector<bool> instanced = instanced_meshes(scene, instancing);
    std::vector<Instance> flattened;
    std::size_t placements = 1;
    for (const Instance& inst : scene.instances) {
        if (!instanced[inst.mesh])
            flattened.push_back(inst);
        else
            placements += invertible_placement(inst.object_to_world);
    }
    TriangleSoup soup = flatten(scene, flattened);
    std::size_t primitives = soup.size() + scene.shapes.size();
    for (std::size_t m = 0; m < scene.meshes.size(); ++m)
        primitives += instanced[m] ? scene.meshes[m].triangles.size() : 0;
    const BvhBuildOptions options = given_options.value_or(bvh_options_for(primitives));
    packed.bvh_options = options;
    BvhBuildOptions world_options = options;
    if (placements > 1)
        world_options.max_depth = std::min(options.max_depth, blas_depth_limit(placements));
    auto start = std::chrono::steady_clock::now();
    std::vector<PrimitiveBox> boxes = triangle_boxes(soup.positions);
    for (const Shape& shape : scene.shapes) {
        Bounds b = shape_bounds(shape);
        const float inf = std::numeric_limits<float>::infinity();
        boxes.push_back(b.empty() ? PrimitiveBox{glm::vec3(inf), glm::vec3(inf)} : PrimitiveBox{b.min, b.max});
    }
    packed.bvh = build_bvh(std::span<const PrimitiveBox>(boxes), world_options);
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    packed.bvh_stats = bvh_stats(packed.bvh, world_options);
    packed.bvh_stats.build_seconds = seconds;

    packed.triangles.reserve(packed.bvh.prim_order.size());
    packed.shading.reserve(packed.bvh.prim_order.size());
    for (std::uint32_t source : packed.bvh.prim_order) {
        if (source >= soup.size()) {
            const Shape& shape = scene.shapes[source - soup.size()];
            gpu::Triangle t = to_gpu_primitive(shape);
            t.source = source;
            packed.triangles.push_back(t);
            packed.shading.push_back(gpu::TriangleShading{});
            packed.texcoords.push_back(gpu::TriangleTexcoords{});
            Bounds b = shape_bounds(shape);
            packed.bounds.extend(b.min);
            packed.bounds.extend(b.max);
            continue;
        }
        append_triangle(packed, soup, source, source);
        const gpu::Triangle& t = packed.triangles.back();
        packed.bounds.extend(t.v0);
        packed.bounds.extend(t.v1);
        packed.bounds.extend(t.v2);
    }
    start = std::chrono::steady_clock::now();
    add_instances(scene, instanced, options, packed);
    packed.instancing.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (const Material& m : scene.materials)
        packed.materials.push_back(to_gpu_material(m));
    packed.textures = pack_textures(scene, packed.materials);
    flag_hit_filtered(packed.triangles, packed.materials);
    for (const Light& l : scene.lights)
        packed.lights.push_back(to_gpu_light(l));
    packed.emitters = build_emitters(packed.triangles, packed.materials);
    // An area light's emitters: the range of the table whose primitives have its material.
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        if (scene.lights[i].kind != Light::Kind::area)
            continue;
        std::uint32_t first = 0, count = 0;
        for (std::uint32_t k = 0; k < packed.emitters.size(); ++k) {
            if (packed.triangles[packed.emitters[k].primitive].material != scene.lights[i].material)
                continue;
            if (count == 0)
                first = k;
            ++count;
        }
        packed.lights[i].kind.y = first;
        packed.lights[i].kind.z = count;
    }
    packed.environment = glm::max(scene.environment.color, 0.0f);
    packed.environment_rotation = scene.environment.rotation_y;
    if (!scene.environment.map_path.empty())
        packed.environment_map = load_environment_map(scene.environment.map_path);
    return packed;
}

std::vector<std::uint32_t> traversal_specialization(std::span<const gpu::Triangle> primitives, std::size_t instances,
                                                    std::optional<bool> while_while)
{
    std::vector<std::uint32_t> values(gpu::RS_SPEC_COUNT, 0u);
    values[gpu::RS_SPEC_TWO_LEVEL] = instances > 0 ? 1u : 0u;
    values[gpu::RS_SPEC_HIT_FILTER] =
        std::any_of(primitives.begin(), primitives.end(),
                    [](const gpu::Triangle& t) { return (t.flags & gpu::RS_TRIANGLE_HIT_FILTERED) != 0u; })
            ? 1u
            : 0u;
    values[gpu::RS_SPEC_CULL_BACK_FACES] =
        std::any_of(primitives.begin(), primitives.end(),
                    [](const gpu::Triangle& t) { return (t.flags & gpu::RS_TRIANGLE_CULL_BACK_FACES) != 0u; })
            ? 1u
            : 0u;
    values[gpu::RS_SPEC_ANALYTIC] =
        std::any_of(primitives.begin(), primitives.end(),
                    [](const gpu::Triangle& t) { return (t.flags & gpu::RS_PRIMITIVE_KIND_MASK) != gpu::RS_PRIMITIVE_TRIANGLE; })
            ? 1u
            : 0u;
    // The scenes whose trees bvh_options_for builds with small leaves (docs/benchmarks.md, "while-while").
    values[gpu::RS_SPEC_WHILE_WHILE] = while_while.value_or(primitives.size() <= small_scene_primitives) ? 1u : 0u;
    return values;
}

std::vector<std::uint32_t> integrator_specialization(const PackedScene& scene)
{
    std::vector<std::uint32_t> values = traversal_specialization(scene.triangles, scene.instancing.instances);
    auto any_material = [&](auto&& has) { return std::any_of(scene.materials.begin(), scene.materials.end(), has) ? 1u : 0u; };
    values[gpu::RS_SPEC_TEXTURES] = scene.textures.records.empty() ? 0u : 1u;
    values[gpu::RS_SPEC_CLEARCOAT] = any_material([](const gpu::Material& m) { return m.clearcoat.x > 0.0f; });
    values[gpu::RS_SPEC_VOLUMES] = any_material([](const gpu::Material& m) { return m.volume.w > 0.0f; });
    // Textures only scale these factors (lib/textures.glsl, material_at): a zero factor stays zero at every hit.
    values[gpu::RS_SPEC_NON_LAMBERT] = any_material([](const gpu::Material& m) {
        return m.pbr.x != 0.0f || m.pbr.z != 0.0f || m.pbr.w != 0.0f; // metallic, specular, transmission
    });
    values[gpu::RS_SPEC_ENVIRONMENT_MAP] = scene.environment_map.empty() ? 0u : 1u;
    values[gpu::RS_SPEC_EMITTERS] = scene.emitters.empty() ? 0u : 1u;
    values[gpu::RS_SPEC_PUNCTUAL] =
        std::any_of(scene.lights.begin(), scene.lights.end(), [](const gpu::Light& l) { return l.kind.x != gpu::RS_LIGHT_AREA; })
            ? 1u
            : 0u;
    return values;
}

gpu::FrameParams make_frame_params(const Camera& camera, const PackedScene& packed, std::uint32_t width,
                                   std::uint32_t height, std::uint32_t seed, bool jitter,
                                   const TracingOptions& tracing)
{
    gpu::FrameParams f{};
    const glm::mat4& m = camera.camera_to_world;
    float tan_half = std::tan(0.5f * camera.yfov);
    float aspect = float(width) / float(height);
    // A camera matrix may carry scale; only its axes' directions matter.
    f.camera_origin = glm::vec4(glm::vec3(m[3]), 1.0f);
    f.camera_right = glm::vec4(glm::normalize(glm::vec3(m[0])) * tan_half * aspect, 0.0f);
    f.camera_up = glm::vec4(glm::normalize(glm::vec3(m[1])) * tan_half, 0.0f);
    f.camera_forward = glm::vec4(-glm::normalize(glm::vec3(m[2])), 0.0f);
    f.ambient = glm::vec4(1.0f, 1.0f, 1.0f, 0.0f);
    f.lens = glm::vec4(camera.aperture_radius, camera.focus_distance, std::atan(2.0f * tan_half / float(std::max(height, 1u))), 0.0f);
    f.image = glm::uvec4(width, height, std::uint32_t(packed.lights.size()), std::uint32_t(packed.triangles.size()));
    f.options = glm::uvec4(seed,
                           (jitter ? gpu::RS_FRAME_JITTER : 0u) | (tracing.low_discrepancy ? gpu::RS_FRAME_LOW_DISCREPANCY : 0u),
                           std::uint32_t(packed.emitters.size()),
                           std::uint32_t(packed.instancing.instances));
    f.environment = glm::vec4(packed.environment, 0.0f);
    f.tracing = glm::uvec4(tracing.max_depth, tracing.shadow_rays, tracing.glossy_rays, 0u);
    f.tracing_limits = glm::vec4(tracing.min_contribution, 0.0f, 0.0f, 0.0f);
    f.environment.w = packed.environment_rotation;
    f.path = glm::uvec4(path_max_segments, path_roulette_start, packed.environment_map.width,
                        packed.environment_map.height);
    // The emitters' total power as build_emitters weighs them: emitted luminance x area.
    double power = 0.0;
    for (const gpu::Emitter& e : packed.emitters) {
        glm::vec3 le(packed.materials[packed.triangles[e.primitive].material].emission);
        power += (0.2126 * le.r + 0.7152 * le.g + 0.0722 * le.b) * e.area;
    }
    f.path_lights = glm::vec4(power > 0.0 ? float(1.0 / power) : 0.0f, 0.0f, 0.0f, 0.0f);
    return f;
}

} // namespace rs
