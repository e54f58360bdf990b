// The scenes of the benchmark: meshes generated from a seed at chosen sizes, and scene files, each reduced
// to what tracing needs (world-space triangles, a camera for the primary rays, a point for shadow rays).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace rs::bench {

struct BenchScene {
    std::string name;                 // short and unique in a run: "sphere-100k", "cornell-box"
    std::string origin;               // what it is: "generated: ..." or the file path
    std::vector<glm::vec3> positions; // world space, three per triangle
    Camera camera;
    glm::vec3 light{0.0f};            // shadow rays aim at this point (metres, world space)
    std::size_t triangle_count() const { return positions.size() / 3; }
    Bounds bounds() const;
};

enum class Generator {
    displaced_sphere, // a UV sphere with a smooth random displacement: one closed, well-shaped surface
    random_triangles, // small triangles at random in a cube: overlapping boxes, many layers along a ray
    box_city,         // boxes of random heights on a ground plane: axis-aligned, shared edges, large and small
};

const char* generator_name(Generator generator); // "sphere", "triangles", "city"

// About `triangles` triangles (within a few percent), the same for the same arguments. The camera and
// light are fixed relative to the bounds: the camera is rs::default_camera's, the light above the scene.
BenchScene generate_scene(Generator generator, std::size_t triangles, std::uint64_t seed);

// A scene file (glTF), flattened to world space, with its camera and first light, or the defaults that
// complete_scene adds. Throws SceneError.
BenchScene load_bench_scene(const std::filesystem::path& path, const std::string& name);

// Every .gltf and .glb under `root`, largest first (bytes on disk, with the .bin files beside a .gltf), so
// that a caller can take the largest one that loads. Empty when root does not exist.
std::vector<std::filesystem::path> gltf_files_by_size(const std::filesystem::path& root);

// "10k", "1M", "4.2M": a triangle count for names and tables.
std::string short_count(std::size_t n);

} // namespace rs::bench
