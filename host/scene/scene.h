// The scene model: the one representation every loader fills and the GPU upload reads.
//
// Conventions (glTF 2.0's): right-handed world, +Y up, metres; a camera looks down its local -Z with +Y up;
// triangles wind counter-clockwise seen from their front; colours are linear Rec.709 RGB.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace rs {

// The classic coefficients of the seed lecture's model (Phong's local term, Whitted's reflection and
// transmission), as a native scene file gives them. A material that has them uses them as they are; one that
// has not gets them from its PBR parameters (material.h, the one place for both).
struct ClassicMaterial {
    glm::vec3 ka{0.0f};           // ambient reflectance
    glm::vec3 kd{0.0f};           // diffuse
    glm::vec3 ks{0.0f};           // specular
    float q = 1.0f;               // Phong exponent
    glm::vec3 k_refl{0.0f};       // mirror reflection per channel
    glm::vec3 k_trans{0.0f};      // transmission per channel; Material::ior is the index inside
    float glossy_exponent = 0.0f; // Phong lobe exponent of blurred reflection; 0 = perfect mirror
    bool fresnel = false;         // mix reflection and transmission by Schlick's F instead of the constants
    std::optional<float> f0;      // Schlick's F0; from the ior when absent
};

// A procedural checkerboard: cubic cells of side `scale` in world space alternate between the material's
// own colour (kd, base_color) and `color`.
struct Checker {
    glm::vec3 color{0.0f};
    float scale = 1.0f; // metres
};

// A decoded texture image with its sampler (glTF 3.8.4). Texels are RGBA8, rows top to bottom (texture
// coordinate (0, 0) is the top-left corner), and linear: colour textures stored in sRGB (baseColor,
// emissive) were decoded to linear before quantising (so one glTF texture used both as colour and as data
// becomes two Textures).
struct Texture {
    enum class Wrap { repeat, clamp, mirror };
    std::string name;
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    std::vector<std::uint8_t> rgba; // 4 bytes per texel
    Wrap wrap_s = Wrap::repeat;
    Wrap wrap_t = Wrap::repeat;
    bool nearest = false;           // magFilter NEAREST; otherwise bilinear (no mip levels yet)
};

// A glTF textureInfo: a texture, the TEXCOORD set it reads and KHR_texture_transform.
struct TextureRef {
    std::int32_t texture = -1;  // index into Scene::textures; -1 for none
    std::uint32_t texcoord = 0; // TEXCOORD_0 or TEXCOORD_1
    glm::mat3 transform{1.0f};  // (s, t, 1) = transform * (u, v, 1): KHR_texture_transform's T * R * S
    float scale = 1.0f;         // normalTexture.scale, occlusionTexture.strength
    bool present() const { return texture >= 0; }
};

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
    bool volume = false;            // KHR_materials_volume with thicknessFactor > 0: the mesh is a closed solid
                                    // whose transmission refracts; otherwise a thin wall that does not bend light
    float thickness = 0.0f;         // KHR_materials_volume thicknessFactor (object-space metres; > 0 with `volume`)
    glm::vec3 attenuation_color{1.0f};  // KHR_materials_volume: the colour white light becomes after
    float attenuation_distance = std::numeric_limits<float>::infinity(); // this distance (m) in the medium
    float clearcoat = 0.0f;             // KHR_materials_clearcoat clearcoatFactor; 0: no coat
    float clearcoat_roughness = 0.0f;   // clearcoatRoughnessFactor
    glm::vec3 emission{0.0f};       // emitted radiance: emissiveFactor x KHR_materials_emissive_strength
    bool double_sided = false;
    bool cull_back_faces = false;   // glTF doubleSided false (3.9.6): back faces are not rendered (docs/textures.md)
    enum class AlphaMode { opaque, mask, blend }; // glTF alphaMode (3.9.4)
    AlphaMode alpha_mode = AlphaMode::opaque;
    float alpha_cutoff = 0.5f;      // MASK: alpha below it is no surface
    TextureRef base_color_texture;         // sRGB; multiplies base_color and alpha
    TextureRef metallic_roughness_texture; // linear; B multiplies metallic, G roughness
    TextureRef normal_texture;             // linear tangent-space normal map, scale in TextureRef::scale
    TextureRef emissive_texture;           // sRGB; multiplies emission
    TextureRef occlusion_texture;          // linear, R; read but unused (a path tracer computes occlusion)
    TextureRef transmission_texture;       // linear, R multiplies transmission (KHR_materials_transmission)
    TextureRef clearcoat_texture;          // linear, R multiplies clearcoat
    TextureRef clearcoat_roughness_texture; // linear, G multiplies clearcoat_roughness
    TextureRef clearcoat_normal_texture;   // linear tangent-space normal map of the coat, scale in TextureRef::scale
    std::optional<ClassicMaterial> classic; // native scene files; glTF materials leave it empty
    std::optional<Checker> checker;
};

// A triangle mesh in its own object space. Every triangle has a material index into Scene::materials.
struct Mesh {
    std::string name;
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals; // one unit normal per position (computed by the loader when absent)
    std::vector<glm::vec2> texcoords0; // TEXCOORD_0, one per position, or empty when the mesh has none
    std::vector<glm::vec2> texcoords1; // TEXCOORD_1, likewise
    std::vector<glm::vec4> tangents;   // xyz unit tangent, w handedness +-1 (glTF TANGENT, or generated for
                                       // normal maps: mesh_tangents.h); w = 0: none. One per position, or empty
    std::vector<glm::vec4> colors;     // COLOR_0 as linear RGBA, one per position, or empty (not rendered yet)
    std::vector<glm::uvec3> triangles;
    std::vector<std::uint32_t> triangle_materials;
};

// An analytic primitive in world space, intersected exactly by its implicit equation in the shaders
// (shaders/shared/intersect_shapes.h) and kept in the same BVH as the triangles. A plane is a finite
// rectangle (a BVH needs bounds); a disk is an ellipse.
struct Shape {
    enum class Kind { sphere, plane, disk };
    Kind kind = Kind::sphere;
    glm::vec3 center{0.0f};
    float radius = 1.0f;            // sphere
    glm::vec3 u{1.0f, 0.0f, 0.0f};  // plane: half-edge vectors; disk: half axes. The front faces u x v
    glm::vec3 v{0.0f, 0.0f, -1.0f}; // (the defaults face +Y)
    std::uint32_t material = 0;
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

// A punctual light with KHR_lights_punctual's units, or an area light: geometry (a mesh or shapes) whose
// material, owned by the light alone, emits; the light only names that material.
struct Light {
    enum class Kind { point, spot, directional, area };
    Kind kind = Kind::point;
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, 0.0f, -1.0f}; // unit, the direction the light travels (spot, directional)
    glm::vec3 color{1.0f};
    float intensity = 1.0f;                 // candela (point, spot) or lux (directional)
    float range = 0.0f;                     // 0 means infinite
    float inner_cone = 0.0f;                // radians (spot)
    float outer_cone = 0.7853982f;          // radians (spot)
    std::uint32_t material = 0;             // area: the emitting material of its primitives
};

// Render settings a scene file may carry (the native format's "render" object); command-line options
// override them, and what neither gives takes the renderer's defaults.
struct RenderSettings {
    std::optional<std::string> integrator;
    std::optional<std::uint32_t> width;
    std::optional<std::uint32_t> height;
    std::optional<std::uint32_t> spp;
    std::optional<std::uint32_t> seed;
    std::optional<std::uint32_t> max_depth;
    std::optional<float> min_contribution;
    std::optional<std::uint32_t> shadow_rays;
    std::optional<std::uint32_t> glossy_rays;
    std::optional<bool> low_discrepancy; // "sampler": "sobol" (true) or "independent"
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
    std::vector<Shape> shapes;
    std::vector<Texture> textures; // referenced by the materials' TextureRefs
    std::optional<Camera> camera;
    Environment environment;
    RenderSettings render;

    std::size_t triangle_count() const; // over all instances
    Bounds world_bounds() const; // of the instances and the shapes
};

// World-space triangles of every instance, in instance order, then mesh triangle order.
struct TriangleSoup {
    std::vector<glm::vec3> positions; // 3 per triangle
    std::vector<glm::vec3> normals;   // 3 per triangle, unit
    std::vector<glm::vec2> texcoords0; // 3 per triangle (0 where the mesh has none)
    std::vector<glm::vec2> texcoords1;
    std::vector<glm::vec4> tangents;   // 3 per triangle: world xyz, w handedness (0 where the mesh has none)
    std::vector<std::uint32_t> materials;
    std::size_t size() const { return materials.size(); }
};

TriangleSoup flatten(const Scene& scene);
// The same for the given placements of scene.meshes only (pack_scene flattens the meshes it does not
// instance, docs/instancing.md).
TriangleSoup flatten(const Scene& scene, std::span<const Instance> instances);

// A box around the shape, widened by rounding slack so that it is safe as a BVH bound (empty if not finite).
Bounds shape_bounds(const Shape& shape);

} // namespace rs
