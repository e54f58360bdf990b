// The scene model: the one representation every loader fills and the GPU upload reads.
//
// Conventions (glTF 2.0's): right-handed world, +Y up, metres; a camera looks down its local -Z with +Y up;
// triangles wind counter-clockwise seen from their front; colours are linear Rec.709 RGB.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace rs {

// A material in the parameters of glTF 2.0's pbrMetallicRoughness model and its extensions. Local shading
// models derive their coefficients from it in one place (material.h).
struct Material {
    std::string name;
    glm::vec3 base_color{1.0f};     // linear RGB
    float alpha = 1.0f;
    float metallic = 1.0f;          // glTF defaults
    float roughness = 1.0f;
    float specular = 1.0f;          // KHR_materials_specular specularFactor; 0 removes the specular layer
    glm::vec3 specular_color{1.0f}; // KHR_materials_specular specularColorFactor
    float ior = 1.5f;               // KHR_materials_ior
    float transmission = 0.0f;      // KHR_materials_transmission
    glm::vec3 emission{0.0f};       // emitted radiance: emissiveFactor x KHR_materials_emissive_strength
    bool double_sided = false;
};

// A triangle mesh in its own object space. Every triangle has a material index into Scene::materials.
struct Mesh {
    std::string name;
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals; // one unit normal per position (computed by the loader when absent)
    std::vector<glm::uvec3> triangles;
    std::vector<std::uint32_t> triangle_materials;
};

// One placement of a mesh in the world.
struct Instance {
    std::uint32_t mesh = 0;
    glm::mat4 object_to_world{1.0f};
};

// A perspective camera: a pinhole, or a thin lens when aperture_radius > 0.
struct Camera {
    glm::mat4 camera_to_world{1.0f}; // columns: right (+X), up (+Y), backward (+Z), position
    float yfov = 0.6911f;            // full vertical field of view, radians
    std::optional<float> aspect;     // width / height from the file; the image size decides when absent
    float aperture_radius = 0.0f;    // thin lens radius, metres; 0 = pinhole
    float focus_distance = 1.0f;     // distance of the plane in focus along the view direction, metres
};

// Radiance arriving from infinitely far away where rays leave the scene.
struct Environment {
    glm::vec3 color{0.0f};           // constant radiance, W sr^-1 m^-2 (multiplies the map when there is one)
    std::string map_path;            // equirectangular .hdr or .exr, empty for none
    float rotation_y = 0.0f;         // radians about +Y
};

// A punctual light with KHR_lights_punctual's units.
struct Light {
    enum class Kind { point, spot, directional };
    Kind kind = Kind::point;
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, 0.0f, -1.0f}; // unit, the direction the light travels (spot, directional)
    glm::vec3 color{1.0f};
    float intensity = 1.0f;                 // candela (point, spot) or lux (directional)
    float range = 0.0f;                     // 0 means infinite
    float inner_cone = 0.0f;                // radians (spot)
    float outer_cone = 0.7853982f;          // radians (spot)
};

struct Bounds {
    glm::vec3 min{std::numeric_limits<float>::infinity()};
    glm::vec3 max{-std::numeric_limits<float>::infinity()};
    void extend(glm::vec3 p)
    {
        min = glm::min(min, p);
        max = glm::max(max, p);
    }
    bool empty() const { return min.x > max.x; }
    glm::vec3 center() const { return 0.5f * (min + max); }
    glm::vec3 extent() const { return max - min; }
};

struct Scene {
    std::vector<Mesh> meshes;
    std::vector<Instance> instances;
    std::vector<Material> materials;
    std::vector<Light> lights;
    std::optional<Camera> camera;
    Environment environment;

    std::size_t triangle_count() const; // over all instances
    Bounds world_bounds() const;
};

// World-space triangles of every instance, in instance order, then mesh triangle order.
struct TriangleSoup {
    std::vector<glm::vec3> positions; // 3 per triangle
    std::vector<glm::vec3> normals;   // 3 per triangle, unit
    std::vector<std::uint32_t> materials;
    std::size_t size() const { return materials.size(); }
};

TriangleSoup flatten(const Scene& scene);

} // namespace rs
