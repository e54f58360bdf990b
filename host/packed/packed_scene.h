// A scene packed into the flat arrays of shaders/shared/layout.h: the BVH, the triangles in leaf order,
// their shading data, the material and light records. The GPU upload copies these arrays as they are, and
// the CPU reference integrators read the very same arrays.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "bvh/bvh.h"
#include "packed/environment_map.h"
#include "packed/instancing.h"
#include "packed/texture_packing.h"
#include "packed/tracing_options.h"
#include "scene/scene.h"
#include "shared/layout.h"

namespace rs {

struct PackedScene {
    Bvh bvh;                                    // nodes: the whole node array the shaders read (with instanced
                                                // meshes: the top level, then the world BLAS, then one BLAS per
                                                // instanced mesh, docs/instancing.md); prim_order: of the world BLAS
    BvhStats bvh_stats;                         // of the world BLAS; build_seconds measured here
    BvhBuildOptions bvh_options;                // what every BVH of the scene was built with; its wide_node_cost
                                                // is the collapse's for the GPU (device_bvh.h)
    std::vector<gpu::Triangle> triangles;       // leaf order: triangles[i] is primitive bvh.prim_order[i], which
                                                // counts the flattened triangles, then Scene::shapes; after the
                                                // world BLAS's, each instanced mesh's in object space (source: the
                                                // triangle's index in its mesh)
    std::vector<gpu::TriangleShading> shading;  // same order
    std::vector<gpu::TriangleTexcoords> texcoords; // same order (zeros for analytic shapes)
    std::vector<gpu::Material> materials;
    std::vector<gpu::Light> lights;
    std::vector<gpu::Emitter> emitters;         // emissive primitives, chosen in proportion to power
    Bounds bounds;
    glm::vec3 environment{0.0f};                // Scene::environment.color
    float environment_rotation = 0.0f;          // Scene::environment.rotation_y, radians
    EnvironmentMap environment_map;             // Scene::environment.map_path read and packed; empty for none
    PackedTextures textures;                    // texture records and texels, named by Material::textures
    std::vector<gpu::Instance> instances;       // [0]: the world BLAS; then the instanced meshes' placements
    InstancingStats instancing;                 // instances == 0: a single-level BVH
};

// options: the BVH builds' (the world BLAS, each instanced mesh's BLAS and the top level, which keep their own
// depth and leaf bounds); without them, bvh_options_for the count of primitives stored: the flattened
// triangles, the analytic shapes and each instanced mesh's triangles once.
PackedScene pack_scene(const Scene& scene, std::optional<BvhBuildOptions> options = std::nullopt,
                       Instancing instancing = Instancing::automatic);

// Appends soup triangle `index` (its vertices, material, vertex normals and tangents, texture coordinates)
// to the primitive, shading and texcoord arrays, with Triangle::source = source.
void append_triangle(PackedScene& packed, const TriangleSoup& soup, std::uint32_t index, std::uint32_t source);

gpu::Light to_gpu_light(const Light& light);

// The emitter table of a packed scene: every primitive with emission and positive area, with its
// probability in proportion to its emitted power; grouped by material (layout.h, Emitter).
std::vector<gpu::Emitter> build_emitters(const std::vector<gpu::Triangle>& triangles,
                                         const std::vector<gpu::Material>& materials);

// The path tracer's path length convention (shaders/path.comp, docs/path-tracing.md): at most 16 segments
// (the camera ray is one, so at most 15 scattering events), Russian roulette once a path has 5, as the
// shared references were rendered (Mitsuba 3, max_depth 16, rr_depth 5).
inline constexpr std::uint32_t path_max_segments = 16;
inline constexpr std::uint32_t path_roulette_start = 5;

// The values of the traversal's specialization constants (shared/layout.h, RS_SPEC_*) for a kernel that
// traverses these leaf-ordered primitives under `instances` instances (0: a single-level BVH): features the
// scene does not use are switched off, and scenes of at most small_scene_primitives (bvh/bvh.h) get the
// while-while loop unless `while_while` says which loop to use (tests run both); specialization_with
// (render/storage_windows.h) keeps it only over texel arrays.
std::vector<std::uint32_t> traversal_specialization(std::span<const gpu::Triangle> primitives, std::size_t instances,
                                                    std::optional<bool> while_while = std::nullopt);

// The same for an integrator over the whole packed scene: the traversal's values, then the optional stages
// (textures, clear coats, volumes, an environment map, emitters, punctual lights) switched off where the
// scene has none (lib/scene_features.glsl).
std::vector<std::uint32_t> integrator_specialization(const PackedScene& scene);

// The camera and image constants of a render. The image's own aspect ratio (width / height) is used.
gpu::FrameParams make_frame_params(const Camera& camera, const PackedScene& packed, std::uint32_t width,
                                   std::uint32_t height, std::uint32_t seed, bool jitter,
                                   const TracingOptions& tracing = {});

} // namespace rs
