// Instancing (docs/instancing.md): a mesh placed by several nodes is stored once, in its object space, with
// its own bottom-level BVH (BLAS); a top-level BVH over the placements sits in front of them in the same node
// array. Everything else stays flattened into one world-space BLAS, instance 0, exactly as a scene without
// repeated meshes is packed. This file decides which meshes are instanced, builds the two levels, and reads
// a hit back into world space for the CPU references.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bvh/bvh.h"
#include "bvh/bvh_traversal.h"
#include "scene/scene.h"
#include "shared/layout.h"

namespace rs {

struct PackedScene;

enum class Instancing {
    automatic, // meshes placed two or more times whose materials do not emit are instanced
    never,     // every mesh is flattened into world space (a single-level BVH), as tests compare against
};

struct InstancingStats {
    std::size_t instances = 0;           // top-level leaves: the world BLAS (when it holds anything) and placements
    std::size_t instanced_meshes = 0;    // meshes stored once in object space
    std::size_t instanced_triangles = 0; // triangles of the instanced placements: what flattening would store
    std::size_t blas_triangles = 0;      // triangles stored for the instanced meshes (one copy each)
    std::size_t tlas_nodes = 0;
    std::size_t tlas_depth = 0;
    std::size_t max_blas_depth = 0;      // over every BLAS, the world one included
    double build_seconds = 0.0;          // the instanced meshes' BLASes and the top level
};

// Per scene mesh: whether pack_scene stores it once with its own BLAS. A mesh is instanced when two or more
// placements use it, it has triangles, and none of its materials emits (the emitter table and light
// sampling read world-space primitives). Placements with a singular or non-finite transform are ignored:
// they can never be hit, flattened or not.
std::vector<bool> instanced_meshes(const Scene& scene, Instancing mode);

// Whether a placement's transform can be inverted (so that rays can be taken into its object space).
bool invertible_placement(const glm::mat4& object_to_world);

// The deepest BLAS a scene with `placements` top-level leaves may have: the top level, one instance per
// leaf, needs at least 1 + ceil(log2(placements)) levels, and both share RS_BVH_STACK_SIZE entries
// (a top-level leaf at depth Dt under a BLAS of depth Db needs Dt + Db - 2 entries).
std::uint32_t blas_depth_limit(std::size_t placements);

// Appends the instanced meshes' object-space primitives and BLASes to `packed`, whose nodes, primitives
// and prim_order hold the world BLAS, and builds the top level in front of them (nodes[0] becomes its
// root). Fills packed.instances (instance 0 the world BLAS, then the placements of instanced meshes in scene
// order) and packed.instancing. Without instanced meshes it only writes the world instance record.
void add_instances(const Scene& scene, const std::vector<bool>& instanced, const BvhBuildOptions& options,
                   PackedScene& packed);

// The arrays of a packed scene as the traversal reads them (single-level when nothing is instanced).
SceneBvh scene_bvh(const PackedScene& packed);

// A hit's primitive and vertex normals in world space, with its barycentrics. A mirroring placement swaps
// v1 and v2 (and the weights) so that the counter-clockwise front face is the one the placement's normals
// face, as flatten() does. Primitives of the world BLAS come back unchanged.
struct WorldHit {
    gpu::Triangle primitive;
    gpu::TriangleShading shading;
    glm::vec3 bary;
};
WorldHit world_hit(const PackedScene& packed, const Hit& hit);

} // namespace rs
