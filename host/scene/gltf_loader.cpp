#include "scene/gltf_loader.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "scene/gltf_attributes.h"
#include "scene/gltf_textures.h"
#include "scene/mesh_tangents.h"

namespace rs {
namespace {

// Extensions this loader understands (docs/materials.md). KHR_materials_volume: thicknessFactor > 0 marks a
// mesh as a closed solid whose transmission refracts rather than an infinitely thin wall, and its
// attenuation absorbs light inside it (the path tracer); thicknessTexture is not read, since the path
// tracer measures path lengths itself. KHR_materials_clearcoat: factors and all three textures.
constexpr std::array<std::string_view, 8> supported_extensions = {
    "KHR_lights_punctual",     "KHR_materials_emissive_strength", "KHR_materials_specular",
    "KHR_materials_ior",       "KHR_materials_transmission",      "KHR_materials_volume",
    "KHR_materials_clearcoat", "KHR_texture_transform",
};

// Extensions of the geometry: KHR_mesh_quantization widens the accessor formats of POSITION, NORMAL, TANGENT
// and TEXCOORD_n to (normalized) integers (gltf_attributes.h).
constexpr std::array<std::string_view, 1> geometry_extensions = {"KHR_mesh_quantization"};

bool is_supported(std::string_view extension)
{
    if (std::find(geometry_extensions.begin(), geometry_extensions.end(), extension) != geometry_extensions.end())
        return true;
    return std::find(supported_extensions.begin(), supported_extensions.end(), extension) != supported_extensions.end();
}

std::string item(std::string_view array, std::size_t index)
{
    return std::string(array) + "[" + std::to_string(index) + "]";
}

std::string type_name(int type)
{
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "type " + std::to_string(type);
    }
}

std::string component_name(int component_type)
{
    switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "byte";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "unsigned byte";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "unsigned short";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "unsigned int";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "float";
    default: return "componentType " + std::to_string(component_type);
    }
}

std::size_t index_size(int component_type)
{
    switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return 4;
    default: return 0;
    }
}

std::uint32_t read_index(const unsigned char* p, std::size_t size)
{
    // Buffer data is little endian (3.6.1.1), as is every host this project builds for.
    if (size == 1)
        return *p;
    if (size == 2) {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
    }
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

// True when `count` elements of `element` bytes, `stride` apart, starting at `offset`, end within `length`
// bytes. Written without products so that hostile counts cannot overflow.
bool fits(std::size_t offset, std::size_t stride, std::size_t count, std::size_t element, std::size_t length)
{
    if (count == 0)
        return offset <= length;
    if (element > length || offset > length - element)
        return false;
    return count - 1 <= (length - element - offset) / stride;
}

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

double number(const tinygltf::Value& object, const char* key, double fallback)
{
    if (!object.IsObject() || !object.Has(key))
        return fallback;
    const tinygltf::Value& v = object.Get(key);
    return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
}

glm::vec3 vec3(const tinygltf::Value& object, const char* key, glm::vec3 fallback)
{
    if (!object.IsObject() || !object.Has(key))
        return fallback;
    const tinygltf::Value& v = object.Get(key);
    if (!v.IsArray() || v.ArrayLen() != 3)
        return fallback;
    glm::vec3 r;
    for (int i = 0; i < 3; ++i) {
        if (!v.Get(i).IsNumber())
            return fallback;
        r[i] = static_cast<float>(v.Get(i).GetNumberAsDouble());
    }
    return r;
}

const tinygltf::Value* extension(const tinygltf::ExtensionMap& extensions, const char* name)
{
    auto it = extensions.find(name);
    return it == extensions.end() ? nullptr : &it->second;
}

class Loader {
public:
    Loader(const tinygltf::Model& model, std::string file, std::ostream& warnings, std::optional<std::uint32_t> scene = std::nullopt)
        : model_(model), file_(std::move(file)), warnings_(warnings), textures_(model, file_, warnings, scene_.textures),
          requested_scene_(scene)
    {
    }

    Scene load()
    {
        check_extensions();
        for (std::size_t i = 0; i < model_.materials.size(); ++i)
            scene_.materials.push_back(convert_material(model_.materials[i], i));
        check_hierarchy();
        mesh_of_gltf_mesh_.assign(model_.meshes.size(), unloaded);
        for (int root : roots())
            walk(root);
        if (needs_default_material_) {
            // 3.9.6: a material with no properties specified, i.e. every default; rs::Material's member
            // initialisers are exactly those defaults.
            Material fallback;
            fallback.name = "default";
            scene_.materials.push_back(fallback);
        }
        if (scene_.triangle_count() == 0)
            throw SceneError(file_ + ": no triangles in " + (requested_scene_ ? item("scenes", *requested_scene_) : "the default scene"));
        return std::move(scene_);
    }

private:
    static constexpr int unloaded = -2;
    static constexpr int no_triangles = -1;

    [[noreturn]] void fail(const std::string& place, const std::string& what) const
    {
        throw SceneError(file_ + ": " + place + ": " + what);
    }

    void warn(const std::string& line) const { warnings_ << file_ << ": " << line << '\n'; }

    void check_index(int index, std::size_t size, std::string_view array, const std::string& place) const
    {
        if (index < 0 || static_cast<std::size_t>(index) >= size)
            fail(place, "index " + std::to_string(index) + " out of range (the file has " + std::to_string(size) + " " +
                            std::string(array) + ")");
    }

    // 3.12: an asset SHOULD NOT be loaded when a required extension is not supported; optional ones are
    // ignored, and the user hears once which ones were.
    void check_extensions() const
    {
        for (const std::string& name : model_.extensionsRequired)
            if (!is_supported(name))
                throw SceneError(file_ + ": extensionsRequired: extension " + name + " is not supported");
        for (const std::string& name : extensions_in_use())
            if (!is_supported(name))
                warn("extension " + name + " is not supported; ignoring it");
    }

    // Every extension the file names, once each, in order of first appearance: extensionsUsed, then the
    // extensions objects of the file's properties, since files do not always declare what they use.
    std::vector<std::string> extensions_in_use() const
    {
        std::vector<std::string> names;
        auto add = [&](const std::string& name) {
            if (std::find(names.begin(), names.end(), name) == names.end())
                names.push_back(name);
        };
        auto add_all = [&](const tinygltf::ExtensionMap& map) {
            for (const auto& entry : map)
                add(entry.first);
        };
        for (const std::string& name : model_.extensionsUsed)
            add(name);
        add_all(model_.extensions);
        for (const tinygltf::Scene& x : model_.scenes)
            add_all(x.extensions);
        for (const tinygltf::Node& x : model_.nodes)
            add_all(x.extensions);
        for (const tinygltf::Mesh& x : model_.meshes) {
            add_all(x.extensions);
            for (const tinygltf::Primitive& p : x.primitives)
                add_all(p.extensions);
        }
        for (const tinygltf::Material& x : model_.materials) {
            add_all(x.extensions);
            add_all(x.pbrMetallicRoughness.extensions);
            add_all(x.pbrMetallicRoughness.baseColorTexture.extensions);
            add_all(x.pbrMetallicRoughness.metallicRoughnessTexture.extensions);
            add_all(x.normalTexture.extensions);
            add_all(x.occlusionTexture.extensions);
            add_all(x.emissiveTexture.extensions);
        }
        for (const tinygltf::Texture& x : model_.textures)
            add_all(x.extensions);
        for (const tinygltf::Image& x : model_.images)
            add_all(x.extensions);
        for (const tinygltf::Sampler& x : model_.samplers)
            add_all(x.extensions);
        for (const tinygltf::Camera& x : model_.cameras)
            add_all(x.extensions);
        for (const tinygltf::Accessor& x : model_.accessors)
            add_all(x.extensions);
        for (const tinygltf::BufferView& x : model_.bufferViews)
            add_all(x.extensions);
        for (const tinygltf::Buffer& x : model_.buffers)
            add_all(x.extensions);
        return names;
    }

    // A textureInfo inside a material extension, which tinygltf leaves as JSON: index, texCoord, scale (of
    // a normalTextureInfo) and its own extensions (KHR_texture_transform).
    TextureRef extension_texture(const tinygltf::Value& e, const char* key, const std::string& place)
    {
        if (!e.IsObject() || !e.Has(key) || !e.Get(key).IsObject())
            return {};
        const tinygltf::Value& info = e.Get(key);
        tinygltf::ExtensionMap extensions;
        if (info.Has("extensions") && info.Get("extensions").IsObject())
            for (const std::string& name : info.Get("extensions").Keys())
                extensions[name] = info.Get("extensions").Get(name);
        // Out-of-range numbers become INT_MAX, which reference() reports as out of range.
        auto integer = [&](const char* name, double fallback) {
            double v = number(info, name, fallback);
            return v >= -1.0 && v < 2147483647.0 ? static_cast<int>(v) : std::numeric_limits<int>::max();
        };
        return textures_.reference(integer("index", -1.0), integer("texCoord", 0.0), extensions, false,
                                   static_cast<float>(number(info, "scale", 1.0)), place + "." + key);
    }

    Material convert_material(const tinygltf::Material& m, std::size_t index)
    {
        Material r;
        r.name = m.name.empty() ? item("materials", index) : m.name;
        const tinygltf::PbrMetallicRoughness& pbr = m.pbrMetallicRoughness;
        if (pbr.baseColorFactor.size() == 4) {
            r.base_color = glm::vec3(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2]);
            r.alpha = static_cast<float>(pbr.baseColorFactor[3]);
        }
        r.metallic = static_cast<float>(pbr.metallicFactor);
        r.roughness = static_cast<float>(pbr.roughnessFactor);
        if (m.emissiveFactor.size() == 3)
            r.emission = glm::vec3(m.emissiveFactor[0], m.emissiveFactor[1], m.emissiveFactor[2]);
        // KHR_materials_emissive_strength multiplies emissiveFactor so that emission can exceed 1.
        if (const tinygltf::Value* e = extension(m.extensions, "KHR_materials_emissive_strength"))
            r.emission *= static_cast<float>(number(*e, "emissiveStrength", 1.0));
        if (const tinygltf::Value* e = extension(m.extensions, "KHR_materials_specular")) {
            r.specular = static_cast<float>(number(*e, "specularFactor", 1.0));
            r.specular_color = vec3(*e, "specularColorFactor", glm::vec3(1.0f));
        }
        if (const tinygltf::Value* e = extension(m.extensions, "KHR_materials_ior"))
            r.ior = static_cast<float>(number(*e, "ior", 1.5));
        if (const tinygltf::Value* e = extension(m.extensions, "KHR_materials_transmission")) {
            r.transmission = static_cast<float>(number(*e, "transmissionFactor", 0.0));
            r.transmission_texture = extension_texture(*e, "transmissionTexture",
                                                       item("materials", index) + ".extensions.KHR_materials_transmission");
        }
        // KHR_materials_volume: thicknessFactor 0 (its default) means thin-walled, anything more a volume.
        if (const tinygltf::Value* e = extension(m.extensions, "KHR_materials_volume")) {
            const std::string at = item("materials", index) + ".extensions.KHR_materials_volume";
            r.thickness = std::max(static_cast<float>(number(*e, "thicknessFactor", 0.0)), 0.0f);
            r.volume = r.thickness > 0.0f;
            r.attenuation_color = glm::clamp(vec3(*e, "attenuationColor", glm::vec3(1.0f)), 0.0f, 1.0f);
            const double d = number(*e, "attenuationDistance", std::numeric_limits<double>::infinity());
            if (d > 0.0)
                r.attenuation_distance = static_cast<float>(d);
            else
                warn(at + ".attenuationDistance: " + std::to_string(d) + " is not > 0; taking no attenuation");
        }
        if (const tinygltf::Value* e = extension(m.extensions, "KHR_materials_clearcoat")) {
            const std::string at = item("materials", index) + ".extensions.KHR_materials_clearcoat";
            r.clearcoat = std::clamp(static_cast<float>(number(*e, "clearcoatFactor", 0.0)), 0.0f, 1.0f);
            r.clearcoat_roughness = std::clamp(static_cast<float>(number(*e, "clearcoatRoughnessFactor", 0.0)), 0.0f, 1.0f);
            r.clearcoat_texture = extension_texture(*e, "clearcoatTexture", at);
            r.clearcoat_roughness_texture = extension_texture(*e, "clearcoatRoughnessTexture", at);
            r.clearcoat_normal_texture = extension_texture(*e, "clearcoatNormalTexture", at);
        }
        r.double_sided = m.doubleSided;
        const std::string place = item("materials", index);
        r.cull_back_faces = !m.doubleSided;
        if (m.alphaMode == "MASK")
            r.alpha_mode = Material::AlphaMode::mask;
        else if (m.alphaMode == "BLEND")
            r.alpha_mode = Material::AlphaMode::blend;
        else if (!m.alphaMode.empty() && m.alphaMode != "OPAQUE")
            warn(place + ".alphaMode: unknown mode \"" + m.alphaMode + "\"; rendering it OPAQUE");
        r.alpha_cutoff = static_cast<float>(m.alphaCutoff);
        if (!(r.alpha_cutoff >= 0.0f)) // 3.9.4: alphaCutoff MUST be >= 0
            fail(place + ".alphaCutoff", "expected a number >= 0, got " + std::to_string(m.alphaCutoff));
        r.base_color_texture = textures_.reference(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                                                   pbr.baseColorTexture.extensions, true, 1.0f,
                                                   place + ".pbrMetallicRoughness.baseColorTexture");
        r.metallic_roughness_texture = textures_.reference(
            pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord, pbr.metallicRoughnessTexture.extensions,
            false, 1.0f, place + ".pbrMetallicRoughness.metallicRoughnessTexture");
        r.normal_texture = textures_.reference(m.normalTexture.index, m.normalTexture.texCoord, m.normalTexture.extensions, false,
                                               static_cast<float>(m.normalTexture.scale), place + ".normalTexture");
        r.emissive_texture = textures_.reference(m.emissiveTexture.index, m.emissiveTexture.texCoord, m.emissiveTexture.extensions,
                                                 true, 1.0f, place + ".emissiveTexture");
        r.occlusion_texture = textures_.reference(m.occlusionTexture.index, m.occlusionTexture.texCoord,
                                                  m.occlusionTexture.extensions, false,
                                                  static_cast<float>(m.occlusionTexture.strength), place + ".occlusionTexture");
        return r;
    }

    // 3.5.2: the hierarchy MUST be a set of disjoint strict trees. A cycle would make the walk endless, so
    // it is an error; a node with two parents is merely instanced twice, after one warning.
    void check_hierarchy() const
    {
        const std::size_t n = model_.nodes.size();
        std::vector<int> parents(n, 0);
        for (std::size_t i = 0; i < n; ++i) {
            const std::vector<int>& children = model_.nodes[i].children;
            for (std::size_t c = 0; c < children.size(); ++c) {
                check_index(children[c], n, "nodes", item("nodes", i) + "." + item("children", c));
                ++parents[static_cast<std::size_t>(children[c])];
            }
        }
        for (std::size_t i = 0; i < n; ++i)
            if (parents[i] > 1) {
                warn(item("nodes", i) + " has " + std::to_string(parents[i]) + " parents; instancing it under each");
                break;
            }
        enum class Mark : unsigned char { unvisited, open, done };
        std::vector<Mark> mark(n, Mark::unvisited);
        std::vector<std::pair<std::size_t, std::size_t>> stack; // node, next child to visit
        for (std::size_t start = 0; start < n; ++start) {
            if (mark[start] != Mark::unvisited)
                continue;
            stack.emplace_back(start, 0);
            mark[start] = Mark::open;
            while (!stack.empty()) {
                auto& [node, next] = stack.back();
                const std::vector<int>& children = model_.nodes[node].children;
                if (next == children.size()) {
                    mark[node] = Mark::done;
                    stack.pop_back();
                    continue;
                }
                auto child = static_cast<std::size_t>(children[next++]);
                if (mark[child] == Mark::open)
                    fail(item("nodes", node), "the node hierarchy has a cycle: " + item("nodes", child) +
                                                  " is a child and an ancestor of it");
                if (mark[child] == Mark::unvisited) {
                    mark[child] = Mark::open;
                    stack.emplace_back(child, 0);
                }
            }
        }
    }

    // 3.5.1: `scene` names the scene to display; without it the first scene is as good a choice as any,
    // and a file without scenes is a library whose root nodes are all shown.
    std::vector<int> roots() const
    {
        std::vector<int> r;
        const std::size_t n = model_.nodes.size();
        if (requested_scene_ && *requested_scene_ >= model_.scenes.size())
            fail("--scene " + std::to_string(*requested_scene_),
                 "out of range: the file has " + std::to_string(model_.scenes.size()) + " scene" + (model_.scenes.size() == 1 ? "" : "s") +
                     (model_.scenes.empty() ? "" : " (0 to " + std::to_string(model_.scenes.size() - 1) + ")"));
        if (requested_scene_ || model_.defaultScene >= 0 || !model_.scenes.empty()) {
            int s = requested_scene_ ? int(*requested_scene_) : std::max(model_.defaultScene, 0);
            check_index(s, model_.scenes.size(), "scenes", "scene");
            const std::vector<int>& nodes = model_.scenes[static_cast<std::size_t>(s)].nodes;
            for (std::size_t i = 0; i < nodes.size(); ++i) {
                check_index(nodes[i], n, "nodes", item("scenes", static_cast<std::size_t>(s)) + "." + item("nodes", i));
                r.push_back(nodes[i]);
            }
            return r;
        }
        std::vector<bool> is_child(n, false);
        for (const tinygltf::Node& node : model_.nodes)
            for (int c : node.children)
                is_child[static_cast<std::size_t>(c)] = true;
        for (std::size_t i = 0; i < n; ++i)
            if (!is_child[i])
                r.push_back(static_cast<int>(i));
        return r;
    }

    glm::dmat4 local_transform(const tinygltf::Node& node, std::size_t index) const
    {
        auto check = [&](const std::vector<double>& v, std::size_t size, const char* name) {
            if (!v.empty() && v.size() != size)
                fail(item("nodes", index) + "." + name,
                     "has " + std::to_string(v.size()) + " numbers, expected " + std::to_string(size));
            for (double x : v)
                if (!std::isfinite(x))
                    fail(item("nodes", index) + "." + name, "is not finite");
        };
        check(node.matrix, 16, "matrix");
        check(node.translation, 3, "translation");
        check(node.rotation, 4, "rotation");
        check(node.scale, 3, "scale");
        // 3.5.3: `matrix` is column-major, like glm; otherwise local = T * R * S, rotation as a unit
        // quaternion [x, y, z, w].
        if (node.matrix.size() == 16)
            return glm::make_mat4(node.matrix.data());
        glm::dmat4 m(1.0);
        if (!node.translation.empty())
            m = glm::translate(m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
        if (!node.rotation.empty()) {
            glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
            double len = glm::length(q);
            if (len > 0.0)
                m *= glm::mat4_cast(q / len);
        }
        if (!node.scale.empty())
            m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
        return m;
    }

    void walk(int root)
    {
        struct Entry {
            int node;
            glm::dmat4 parent;
        };
        // Depth-first, children in their listed order, so "the first camera" is well defined; an explicit
        // stack keeps deep hierarchies off the call stack.
        std::vector<Entry> stack{{root, glm::dmat4(1.0)}};
        while (!stack.empty()) {
            Entry e = stack.back();
            stack.pop_back();
            auto index = static_cast<std::size_t>(e.node);
            const tinygltf::Node& node = model_.nodes[index];
            glm::dmat4 world = e.parent * local_transform(node, index);
            visit(node, index, world);
            for (auto c = node.children.rbegin(); c != node.children.rend(); ++c)
                stack.push_back({*c, world});
        }
    }

    void visit(const tinygltf::Node& node, std::size_t index, const glm::dmat4& world)
    {
        const std::string place = item("nodes", index);
        if (node.mesh >= 0) {
            check_index(node.mesh, model_.meshes.size(), "meshes", place + ".mesh");
            if (node.skin >= 0 && !warned_skin_) {
                warn(place + ": skins are not supported; skinned meshes are placed by their node transform");
                warned_skin_ = true;
            }
            int mesh = mesh_index(static_cast<std::size_t>(node.mesh));
            if (mesh >= 0)
                scene_.instances.push_back({static_cast<std::uint32_t>(mesh), glm::mat4(world)});
        }
        if (node.camera >= 0) {
            check_index(node.camera, model_.cameras.size(), "cameras", place + ".camera");
            take_camera(static_cast<std::size_t>(node.camera), place, world);
        }
        if (const tinygltf::Value* e = extension(node.extensions, "KHR_lights_punctual")) {
            if (e->IsObject() && e->Has("light") && e->Get("light").IsNumber()) {
                int light = e->Get("light").GetNumberAsInt();
                check_index(light, model_.lights.size(), "lights", place + ".extensions.KHR_lights_punctual.light");
                take_light(static_cast<std::size_t>(light), place, world);
            }
        }
    }

    void take_camera(std::size_t index, const std::string& place, const glm::dmat4& world)
    {
        const tinygltf::Camera& c = model_.cameras[index];
        if (c.type != "perspective") {
            warn(item("cameras", index) + " on " + place + " is " + (c.type.empty() ? "untyped" : c.type) +
                 "; only perspective cameras are supported, ignoring it");
            return;
        }
        if (scene_.camera)
            return;
        if (!(c.perspective.yfov > 0.0) || !(c.perspective.yfov < glm::pi<double>()))
            fail(item("cameras", index) + ".perspective.yfov", "must be in (0, pi), is " + std::to_string(c.perspective.yfov));
        // 3.10.2: the view is the node's global transform with the scaling ignored. Orthonormalising keeps
        // the viewing direction (-Z) exact and the up vector as close to the node's +Y as it can be; right
        // is rebuilt from the two, so a mirroring transform does not mirror the image.
        glm::dvec3 back(world[2]), up(world[1]);
        if (glm::length(back) == 0.0 || glm::length(glm::cross(up, back)) == 0.0)
            fail(place, "the transform of the camera node is singular");
        back = glm::normalize(back);
        up = glm::normalize(up - glm::dot(up, back) * back);
        glm::dvec3 right = glm::cross(up, back);
        Camera camera;
        camera.camera_to_world = glm::mat4(glm::dmat4(glm::dvec4(right, 0.0), glm::dvec4(up, 0.0), glm::dvec4(back, 0.0), world[3]));
        camera.yfov = static_cast<float>(c.perspective.yfov);
        if (c.perspective.aspectRatio > 0.0)
            camera.aspect = static_cast<float>(c.perspective.aspectRatio);
        scene_.camera = camera;
    }

    void take_light(std::size_t index, const std::string& place, const glm::dmat4& world)
    {
        const tinygltf::Light& l = model_.lights[index];
        const std::string lplace = "extensions.KHR_lights_punctual." + item("lights", index);
        Light light;
        if (l.type == "point")
            light.kind = Light::Kind::point;
        else if (l.type == "spot")
            light.kind = Light::Kind::spot;
        else if (l.type == "directional")
            light.kind = Light::Kind::directional;
        else {
            warn(lplace + " has unknown type \"" + l.type + "\"; ignoring it");
            return;
        }
        // KHR_lights_punctual: a light sits at its node's origin and shines along the node's local -Z.
        light.position = glm::vec3(world[3]);
        glm::dvec3 direction = -glm::dvec3(world[2]);
        if (light.kind != Light::Kind::point) {
            if (!(glm::length(direction) > 0.0))
                fail(place, "the transform of the light node is singular");
            light.direction = glm::vec3(glm::normalize(direction));
        }
        if (l.color.size() == 3)
            light.color = glm::vec3(l.color[0], l.color[1], l.color[2]);
        light.intensity = static_cast<float>(l.intensity);
        light.range = l.range > 0.0 ? static_cast<float>(l.range) : 0.0f;
        if (light.kind == Light::Kind::spot) {
            light.inner_cone = static_cast<float>(l.spot.innerConeAngle);
            light.outer_cone = static_cast<float>(l.spot.outerConeAngle);
        }
        scene_.lights.push_back(light);
    }

    int mesh_index(std::size_t gltf_mesh)
    {
        int& slot = mesh_of_gltf_mesh_[gltf_mesh];
        if (slot == unloaded) {
            Mesh mesh = load_mesh(gltf_mesh);
            if (mesh.triangles.empty()) {
                slot = no_triangles;
            } else {
                slot = static_cast<int>(scene_.meshes.size());
                scene_.meshes.push_back(std::move(mesh));
            }
        }
        return slot;
    }

    struct ViewBytes {
        const unsigned char* data;
        std::size_t length;
        std::size_t stride;
    };

    // Elements of one accessor, tightly packed: stride and byteOffset resolved (3.6.2.4), sparse values
    // substituted (3.6.2.3), every byte range checked against its bufferView and buffer.
    std::vector<unsigned char> gather(std::size_t index, std::size_t element, bool vertex_attribute) const
    {
        const tinygltf::Accessor& a = model_.accessors[index];
        const std::string place = item("accessors", index);
        if (a.count > (std::size_t(1) << 31))
            fail(place, "count " + std::to_string(a.count) + " is too large");
        std::vector<unsigned char> out(a.count * element, 0);
        if (a.bufferView >= 0) {
            const auto [data, length, view_stride] = view(a.bufferView, place + ".bufferView");
            std::size_t stride = view_stride;
            if (!vertex_attribute || stride == 0)
                stride = element; // 3.6.2.1: only vertex attributes may be interleaved.
            if (stride < element)
                fail(place, "byteStride " + std::to_string(stride) + " of " + item("bufferViews", std::size_t(a.bufferView)) +
                                " is smaller than the element size " + std::to_string(element));
            if (!fits(a.byteOffset, stride, a.count, element, length))
                fail(place, std::to_string(a.count) + " elements of " + std::to_string(element) + " bytes from byteOffset " +
                                std::to_string(a.byteOffset) + " with stride " + std::to_string(stride) + " read past the end of " +
                                item("bufferViews", std::size_t(a.bufferView)) + " (" + std::to_string(length) + " bytes)");
            for (std::size_t i = 0; i < a.count; ++i)
                std::memcpy(out.data() + i * element, data + a.byteOffset + i * stride, element);
        }
        if (a.sparse.isSparse) {
            const std::string splace = place + ".sparse";
            if (a.sparse.count < 0 || static_cast<std::size_t>(a.sparse.count) > a.count)
                fail(splace, "count " + std::to_string(a.sparse.count) + " exceeds the accessor's " + std::to_string(a.count) + " elements");
            auto n = static_cast<std::size_t>(a.sparse.count);
            std::size_t isize = index_size(a.sparse.indices.componentType);
            if (isize == 0)
                fail(splace + ".indices", "unsupported componentType " + component_name(a.sparse.indices.componentType));
            if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0)
                fail(splace, "negative byteOffset");
            // Sparse indices and values are tightly packed whatever their bufferViews say.
            const ViewBytes iv = view(a.sparse.indices.bufferView, splace + ".indices.bufferView");
            const ViewBytes vv = view(a.sparse.values.bufferView, splace + ".values.bufferView");
            auto ioffset = static_cast<std::size_t>(a.sparse.indices.byteOffset);
            auto voffset = static_cast<std::size_t>(a.sparse.values.byteOffset);
            if (!fits(ioffset, isize, n, isize, iv.length))
                fail(splace + ".indices", std::to_string(n) + " indices read past the end of " +
                                              item("bufferViews", std::size_t(a.sparse.indices.bufferView)));
            if (!fits(voffset, element, n, element, vv.length))
                fail(splace + ".values", std::to_string(n) + " values read past the end of " +
                                             item("bufferViews", std::size_t(a.sparse.values.bufferView)));
            for (std::size_t i = 0; i < n; ++i) {
                std::uint32_t target = read_index(iv.data + ioffset + i * isize, isize);
                if (target >= a.count)
                    fail(splace + ".indices", "index " + std::to_string(target) + " out of range for " + std::to_string(a.count) + " elements");
                std::memcpy(out.data() + std::size_t(target) * element, vv.data + voffset + i * element, element);
            }
        }
        return out;
    }

    ViewBytes view(int index, const std::string& place) const
    {
        check_index(index, model_.bufferViews.size(), "bufferViews", place);
        const tinygltf::BufferView& v = model_.bufferViews[static_cast<std::size_t>(index)];
        const std::string vplace = item("bufferViews", static_cast<std::size_t>(index));
        check_index(v.buffer, model_.buffers.size(), "buffers", vplace + ".buffer");
        const tinygltf::Buffer& b = model_.buffers[static_cast<std::size_t>(v.buffer)];
        if (!fits(v.byteOffset, 1, v.byteLength, 1, b.data.size()))
            fail(vplace, "bytes " + std::to_string(v.byteOffset) + " to " + std::to_string(v.byteOffset + v.byteLength) +
                             " lie past the end of " + item("buffers", std::size_t(v.buffer)) + " (" + std::to_string(b.data.size()) +
                             " bytes)");
        return {b.data.data() + v.byteOffset, v.byteLength, v.byteStride};
    }

    bool quantization() const
    {
        const std::vector<std::string>& used = model_.extensionsUsed;
        return std::find(used.begin(), used.end(), "KHR_mesh_quantization") != used.end();
    }

    // Why accessor `index` cannot hold vertex attribute `name` (gltf_attributes.h), or "" when it can.
    std::string format_problem(std::size_t index, const std::string& name, AttributeSemantic semantic) const
    {
        const tinygltf::Accessor& a = model_.accessors[index];
        if (attribute_format_allowed(semantic, a.type, a.componentType, a.normalized, quantization()))
            return {};
        std::string is = (a.normalized && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT ? "normalized " : "") +
                         component_name(a.componentType) + " " + type_name(a.type);
        std::string r = name + " must be " + allowed_attribute_formats(semantic, quantization()) + ", is " + is;
        if (!quantization() && attribute_format_allowed(semantic, a.type, a.componentType, a.normalized, true))
            r += " (that format needs the KHR_mesh_quantization extension, which the file does not use)";
        return r;
    }

    // Vertex attribute `name` of accessor `index` as floats (components beyond its type read 0, 3.11
    // decoding of integers), with its format checked: a format the semantic does not allow is an error when
    // `required`, else one warning (ending in `consequence`) and nullopt.
    std::optional<std::vector<glm::vec4>> read_attribute(int index, const std::string& place, const std::string& name,
                                                         AttributeSemantic semantic, bool required,
                                                         const std::string& consequence) const
    {
        check_index(index, model_.accessors.size(), "accessors", place);
        auto i = static_cast<std::size_t>(index);
        const tinygltf::Accessor& a = model_.accessors[i];
        if (std::string problem = format_problem(i, name, semantic); !problem.empty()) {
            if (required)
                fail(place + " (" + item("accessors", i) + ")", problem);
            warn(place + " (" + item("accessors", i) + "): " + problem + "; " + consequence);
            return std::nullopt;
        }
        const std::size_t size = component_bytes(a.componentType), n = component_count(a.type);
        std::vector<unsigned char> bytes = gather(i, n * size, true);
        std::vector<glm::vec4> r(a.count, glm::vec4(0.0f));
        for (std::size_t k = 0; k < a.count; ++k)
            for (std::size_t c = 0; c < n; ++c)
                r[k][int(c)] = decode_component(bytes.data() + (k * n + c) * size, a.componentType, a.normalized);
        return r;
    }

    std::vector<glm::vec3> read_positions(int index, const std::string& place) const
    {
        std::vector<glm::vec4> v = *read_attribute(index, place, "POSITION", AttributeSemantic::position, true, "");
        return std::vector<glm::vec3>(v.begin(), v.end());
    }

    // TEXCOORD_n (3.7.2.1): a format the semantic does not allow is a warning and the mesh goes without this
    // set (nullopt).
    std::optional<std::vector<glm::vec2>> read_texcoords(int index, const std::string& place, const std::string& name) const
    {
        std::optional<std::vector<glm::vec4>> v = read_attribute(index, place, name, AttributeSemantic::texcoord, false, "ignoring it");
        if (!v)
            return std::nullopt;
        return std::vector<glm::vec2>(v->begin(), v->end());
    }

    std::vector<std::uint32_t> read_indices(int index, const std::string& place) const
    {
        check_index(index, model_.accessors.size(), "accessors", place);
        auto i = static_cast<std::size_t>(index);
        const tinygltf::Accessor& a = model_.accessors[i];
        std::size_t size = index_size(a.componentType);
        if (a.type != TINYGLTF_TYPE_SCALAR || size == 0)
            fail(place + " (" + item("accessors", i) + ")",
                 "indices must be unsigned byte, short or int SCALAR, are " + component_name(a.componentType) + " " + type_name(a.type));
        std::vector<unsigned char> bytes = gather(i, size, false);
        std::vector<std::uint32_t> r(a.count);
        for (std::size_t k = 0; k < a.count; ++k)
            r[k] = read_index(bytes.data() + k * size, size);
        return r;
    }

    Mesh load_mesh(std::size_t m)
    {
        const tinygltf::Mesh& gm = model_.meshes[m];
        const std::string mplace = item("meshes", m);
        Mesh mesh;
        mesh.name = gm.name.empty() ? mplace : gm.name;
        std::size_t skipped_lines = 0;
        for (std::size_t p = 0; p < gm.primitives.size(); ++p) {
            const tinygltf::Primitive& prim = gm.primitives[p];
            const std::string place = mplace + "." + item("primitives", p);
            int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
            if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) {
                ++skipped_lines;
                continue;
            }
            if (mode > TINYGLTF_MODE_TRIANGLE_FAN) {
                warn(place + ": unknown mode " + std::to_string(mode) + "; skipping the primitive");
                continue;
            }
            if (!prim.targets.empty() && !warned_morph_) {
                warn(place + ": morph targets are not supported; drawing the mesh unmorphed");
                warned_morph_ = true;
            }
            append_primitive(mesh, prim, place, mode);
        }
        if (skipped_lines > 0)
            warn(mplace + ": skipping " + std::to_string(skipped_lines) + " point or line primitive" + (skipped_lines > 1 ? "s" : "") +
                 " (only triangles are rendered)");
        return mesh;
    }

    void append_primitive(Mesh& mesh, const tinygltf::Primitive& prim, const std::string& place, int mode)
    {
        auto pos_it = prim.attributes.find("POSITION");
        if (pos_it == prim.attributes.end()) {
            // 3.7.2.1: without positions a primitive SHOULD be skipped.
            warn(place + ": no POSITION attribute; skipping the primitive");
            return;
        }
        std::vector<glm::vec3> positions = read_positions(pos_it->second, place + ".attributes.POSITION");
        const std::size_t nv = positions.size();

        std::vector<std::uint32_t> indices;
        if (prim.indices >= 0) {
            indices = read_indices(prim.indices, place + ".indices");
            const std::string index_source = item("accessors", static_cast<std::size_t>(prim.indices));
            for (std::uint32_t i : indices)
                if (i >= nv)
                    fail(place, index_source + ": index " + std::to_string(i) + " out of range for " + std::to_string(nv) + " vertices");
        } else {
            indices.resize(nv);
            for (std::size_t i = 0; i < nv; ++i)
                indices[i] = static_cast<std::uint32_t>(i);
        }

        // 3.7.2.1 topology types; strips alternate the order of the last two vertices so that every
        // triangle keeps the winding of the first.
        std::vector<glm::uvec3> triangles;
        const std::size_t n = indices.size();
        if (mode == TINYGLTF_MODE_TRIANGLES) {
            if (n % 3 != 0)
                warn(place + ": " + std::to_string(n) + " indices are not a multiple of 3; ignoring the last " + std::to_string(n % 3));
            for (std::size_t i = 0; i + 2 < n; i += 3)
                triangles.emplace_back(indices[i], indices[i + 1], indices[i + 2]);
        } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
            for (std::size_t i = 0; i + 2 < n; ++i)
                triangles.emplace_back(indices[i], indices[i + 1 + i % 2], indices[i + 2 - i % 2]);
        } else {
            for (std::size_t i = 0; i + 2 < n; ++i)
                triangles.emplace_back(indices[i + 1], indices[i + 2], indices[0]);
        }

        // 3.6.2.2: NaN and infinities MUST NOT occur. Dropping the triangles that touch them (and the
        // vertices themselves, so that no bounds see them) is kinder than refusing the whole file.
        std::vector<bool> vertex_ok(nv);
        for (std::size_t i = 0; i < nv; ++i)
            vertex_ok[i] = finite(positions[i]);
        std::size_t before = triangles.size();
        std::erase_if(triangles, [&](glm::uvec3 t) { return !vertex_ok[t.x] || !vertex_ok[t.y] || !vertex_ok[t.z]; });
        if (triangles.size() != before)
            warn(place + ": skipping " + std::to_string(before - triangles.size()) + " triangle" + (before - triangles.size() > 1 ? "s" : "") +
                 " with non-finite positions");

        std::uint32_t material = material_index(prim.material, place);

        // Texture coordinate sets 0 and 1; a set the primitive lacks (or has unusable) reads as (0, 0), and a
        // mesh keeps a set only when some primitive has it.
        std::array<std::vector<glm::vec2>, 2> uv;
        std::array<bool, 2> has_uv{false, false};
        for (int set = 0; set < 2; ++set) {
            const std::string name = "TEXCOORD_" + std::to_string(set);
            auto it = prim.attributes.find(name);
            if (it == prim.attributes.end())
                continue;
            std::optional<std::vector<glm::vec2>> t = read_texcoords(it->second, place + ".attributes." + name, name);
            if (!t)
                continue;
            if (t->size() != nv)
                fail(place, name + " has " + std::to_string(t->size()) + " elements but POSITION has " + std::to_string(nv));
            uv[set] = std::move(*t);
            has_uv[set] = true;
        }
        // COLOR_0 (3.7.2.1), RGB (alpha 1) or RGBA: kept on the mesh, not rendered yet.
        std::optional<std::vector<glm::vec4>> colors;
        if (auto it = prim.attributes.find("COLOR_0"); it != prim.attributes.end()) {
            colors = read_attribute(it->second, place + ".attributes.COLOR_0", "COLOR_0", AttributeSemantic::color, false, "ignoring it");
            if (colors && colors->size() != nv)
                fail(place, "COLOR_0 has " + std::to_string(colors->size()) + " elements but POSITION has " + std::to_string(nv));
            if (colors && model_.accessors[std::size_t(it->second)].type == TINYGLTF_TYPE_VEC3)
                for (glm::vec4& c : *colors)
                    c.w = 1.0f;
        }

        std::optional<std::vector<glm::vec3>> normals;
        if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
            std::optional<std::vector<glm::vec4>> n =
                read_attribute(it->second, place + ".attributes.NORMAL", "NORMAL", AttributeSemantic::normal, false, "computing flat normals");
            if (n && n->size() != nv)
                fail(place, "NORMAL has " + std::to_string(n->size()) + " elements but POSITION has " + std::to_string(nv));
            if (n)
                normals = std::vector<glm::vec3>(n->begin(), n->end());
        }

        // TANGENT (3.7.2.1): xyz renormalised, w the handedness. Without NORMAL it MUST be ignored (the flat
        // normals are computed); when a normal-mapped primitive lacks it, or has unusable ones, tangents are
        // generated as MikkTSpace does (mesh_tangents.h) from the texture coordinates of the normal texture.
        std::optional<std::vector<glm::vec4>> tangents;
        if (auto it = prim.attributes.find("TANGENT"); it != prim.attributes.end() && normals) {
            tangents = read_attribute(it->second, place + ".attributes.TANGENT", "TANGENT", AttributeSemantic::tangent, false,
                                      "generating tangents where a normal texture needs them");
            if (tangents && tangents->size() != nv)
                fail(place, "TANGENT has " + std::to_string(tangents->size()) + " elements but POSITION has " + std::to_string(nv));
            std::size_t broken = 0;
            for (std::size_t i = 0; tangents && i < nv; ++i) {
                glm::vec4& t = (*tangents)[i];
                float len = glm::length(glm::vec3(t));
                if (!(len > 1e-20f) || !std::isfinite(len) || !std::isfinite(t.w)) {
                    if (vertex_ok[i])
                        ++broken;
                    t = glm::vec4(0.0f);
                    continue;
                }
                t = glm::vec4(glm::vec3(t) / len, t.w < 0.0f ? -1.0f : 1.0f);
            }
            if (broken > 0) {
                warn(place + ": " + std::to_string(broken) + " zero or non-finite tangent" + (broken > 1 ? "s" : "") +
                     "; generating the primitive's tangents where a normal texture needs them");
                tangents.reset();
            }
        }
        const Material* mat = material < scene_.materials.size() ? &scene_.materials[material] : nullptr;
        const TextureRef* normal_map = mat && mat->normal_texture.present()             ? &mat->normal_texture
                                       : mat && mat->clearcoat_normal_texture.present() ? &mat->clearcoat_normal_texture
                                                                                        : nullptr;
        const bool generate = !tangents && normal_map && normal_map->texcoord < 2 && has_uv[normal_map->texcoord];
        const std::size_t first_vertex = mesh.positions.size(), first_triangle = mesh.triangles.size();
        auto finish = [&]() {
            if (generate)
                generate_tangents(mesh, first_vertex, first_triangle, normal_map->texcoord);
        };

        // Per-vertex arrays a mesh keeps when some primitive has them, defaults for the vertices of those
        // that have not (texture coordinates (0, 0), no tangent, white).
        std::array<std::vector<glm::vec2>*, 2> mesh_uv{&mesh.texcoords0, &mesh.texcoords1};
        for (int set = 0; set < 2; ++set)
            if (has_uv[set] && mesh_uv[set]->size() < mesh.positions.size())
                mesh_uv[set]->resize(mesh.positions.size(), glm::vec2(0.0f)); // earlier primitives without the set
        if (tangents && mesh.tangents.size() < mesh.positions.size())
            mesh.tangents.resize(mesh.positions.size(), glm::vec4(0.0f));
        if (colors && mesh.colors.size() < mesh.positions.size())
            mesh.colors.resize(mesh.positions.size(), glm::vec4(1.0f));
        auto push_uv = [&](std::size_t vertex) {
            for (int set = 0; set < 2; ++set)
                if (has_uv[set] || !mesh_uv[set]->empty())
                    mesh_uv[set]->push_back(has_uv[set] ? uv[set][vertex] : glm::vec2(0.0f));
            if (tangents || !mesh.tangents.empty())
                mesh.tangents.push_back(tangents && normals ? (*tangents)[vertex] : glm::vec4(0.0f));
            if (colors || !mesh.colors.empty())
                mesh.colors.push_back(colors ? (*colors)[vertex] : glm::vec4(1.0f));
        };

        if (!normals) {
            // 3.7.2.1: without normals, client implementations MUST calculate flat normals; every
            // triangle gets its own three vertices carrying its face normal.
            for (glm::uvec3 t : triangles) {
                glm::vec3 a = positions[t.x], b = positions[t.y], c = positions[t.z];
                glm::vec3 face = glm::cross(b - a, c - a);
                float len = glm::length(face);
                face = len > 0.0f && std::isfinite(len) ? face / len : glm::vec3(0.0f, 0.0f, 1.0f);
                auto first = static_cast<std::uint32_t>(mesh.positions.size());
                for (int k = 0; k < 3; ++k) {
                    mesh.positions.push_back(positions[t[k]]);
                    mesh.normals.push_back(face);
                    push_uv(t[k]);
                }
                mesh.triangles.emplace_back(first, first + 1, first + 2);
                mesh.triangle_materials.push_back(material);
            }
            finish();
            return;
        }

        // Given normals are renormalised (3.7.2.1 asks for unit vectors, quantisers and exporters are not
        // always exact). Unusable ones fall back to the area-weighted average of the adjacent face normals:
        // the cross product's length is twice the triangle's area, so summing unnormalised cross products
        // weights by area.
        std::vector<glm::vec3> fallback(nv, glm::vec3(0.0f));
        for (glm::uvec3 t : triangles) {
            glm::vec3 fn = glm::cross(positions[t.y] - positions[t.x], positions[t.z] - positions[t.x]);
            if (finite(fn))
                for (int k = 0; k < 3; ++k)
                    fallback[t[k]] += fn;
        }
        std::vector<std::uint32_t> remap(nv, 0);
        std::size_t repaired = 0;
        for (std::size_t i = 0; i < nv; ++i) {
            if (!vertex_ok[i])
                continue;
            glm::vec3 nrm = (*normals)[i];
            float len = glm::length(nrm);
            if (!(len > 1e-20f) || !std::isfinite(len)) {
                ++repaired;
                nrm = fallback[i];
                len = glm::length(nrm);
                if (!(len > 0.0f) || !std::isfinite(len)) {
                    nrm = glm::vec3(0.0f, 0.0f, 1.0f);
                    len = 1.0f;
                }
            }
            remap[i] = static_cast<std::uint32_t>(mesh.positions.size());
            mesh.positions.push_back(positions[i]);
            mesh.normals.push_back(nrm / len);
            push_uv(i);
        }
        if (repaired > 0)
            warn(place + ": replacing " + std::to_string(repaired) + " zero or non-finite normal" + (repaired > 1 ? "s" : "") +
                 " by the average of the adjacent faces");
        for (glm::uvec3 t : triangles) {
            mesh.triangles.emplace_back(remap[t.x], remap[t.y], remap[t.z]);
            mesh.triangle_materials.push_back(material);
        }
        finish();
    }

    std::uint32_t material_index(int material, const std::string& place)
    {
        if (material < 0) {
            needs_default_material_ = true;
            return static_cast<std::uint32_t>(model_.materials.size());
        }
        check_index(material, model_.materials.size(), "materials", place + ".material");
        return static_cast<std::uint32_t>(material);
    }

    const tinygltf::Model& model_;
    std::string file_;
    std::ostream& warnings_;
    Scene scene_;
    GltfTextures textures_;
    std::vector<int> mesh_of_gltf_mesh_;
    std::optional<std::uint32_t> requested_scene_; // --scene N; else the default scene
    bool needs_default_material_ = false;
    bool warned_skin_ = false;
    bool warned_morph_ = false;
};

std::string first_line(const std::string& text)
{
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back())))
            line.pop_back();
        std::size_t start = 0;
        while (start < line.size() && std::isspace(static_cast<unsigned char>(line[start])))
            ++start;
        if (start < line.size())
            return line.substr(start);
    }
    return {};
}

// When tinygltf rejects a file, the cause is often an extension the file requires and tinygltf cannot
// read either (KHR_draco_mesh_compression leaves accessors without bufferViews, for one). Naming that
// extension tells the user more than tinygltf's symptom does, so the JSON is looked at once more.
std::optional<std::string> unsupported_required_extension(const std::filesystem::path& path, bool binary)
{
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (binary) {
        // 4.4.3.2: the JSON chunk comes first; its data follows the 12-byte header and its own 8-byte chunk header.
        std::uint32_t length = 0;
        if (bytes.size() < 20)
            return std::nullopt;
        std::memcpy(&length, bytes.data() + 12, 4);
        if (length > bytes.size() - 20)
            return std::nullopt;
        bytes = bytes.substr(20, length);
    }
    nlohmann::json j = nlohmann::json::parse(bytes, nullptr, false);
    if (!j.is_object() || !j.contains("extensionsRequired") || !j["extensionsRequired"].is_array())
        return std::nullopt;
    for (const nlohmann::json& e : j["extensionsRequired"])
        if (e.is_string() && !is_supported(e.get<std::string>()))
            return e.get<std::string>();
    return std::nullopt;
}

// tinygltf quotes whole data URIs in some messages; a one-line error must stay readable.
std::string abbreviated(std::string line)
{
    constexpr std::size_t keep = 16;
    for (std::size_t at = line.find(";base64,"); at != std::string::npos; at = line.find(";base64,", at + 1)) {
        std::size_t begin = at + 8, end = begin;
        while (end < line.size() && (std::isalnum(static_cast<unsigned char>(line[end])) || line[end] == '+' || line[end] == '/' || line[end] == '='))
            ++end;
        if (end - begin > keep)
            line.replace(begin + keep, end - begin - keep, "...");
    }
    constexpr std::size_t max_length = 300;
    if (line.size() > max_length)
        line = line.substr(0, max_length) + "...";
    return line;
}

} // namespace

Scene load_gltf(const std::filesystem::path& path, std::ostream& warnings, std::optional<std::uint32_t> scene)
{
    const std::string file = path.string();
    std::error_code ec;
    std::filesystem::file_status status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status))
        throw SceneError(file + ": cannot open: no such file");
    if (std::filesystem::is_directory(status))
        throw SceneError(file + ": cannot open: is a directory");

    // 4.4.2: binary glTF begins with the magic "glTF"; anything else is taken for JSON, so that a
    // mis-named file still loads.
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw SceneError(file + ": cannot open: " + std::strerror(errno));
    std::array<char, 12> header{};
    in.read(header.data(), header.size());
    const auto got = static_cast<std::size_t>(in.gcount());
    in.close();
    if (got == 0)
        throw SceneError(file + ": the file is empty");
    const bool binary = got >= 4 && std::string_view(header.data(), 4) == "glTF";
    if (binary) {
        // The header's length field covers the whole file; a shorter file was cut off in transfer.
        if (got < header.size())
            throw SceneError(file + ": truncated binary glTF: the file has " + std::to_string(got) + " bytes, less than the 12-byte header");
        std::uint32_t declared = 0;
        std::memcpy(&declared, header.data() + 8, 4);
        std::uintmax_t size = std::filesystem::file_size(path, ec);
        if (!ec && size < declared)
            throw SceneError(file + ": truncated binary glTF: the header declares " + std::to_string(declared) + " bytes, the file has " +
                             std::to_string(size));
    }

    tinygltf::TinyGLTF parser;
    parser.SetImageLoader(&decode_gltf_image, nullptr);
    tinygltf::Model model;
    std::string error, warning;
    bool ok = binary ? parser.LoadBinaryFromFile(&model, &error, &warning, file)
                     : parser.LoadASCIIFromFile(&model, &error, &warning, file);
    if (!ok) {
        if (std::optional<std::string> e = unsupported_required_extension(path, binary))
            throw SceneError(file + ": extensionsRequired: extension " + *e + " is not supported");
        std::string line = abbreviated(first_line(error));
        throw SceneError(file + ": " + (line.empty() ? std::string("cannot parse the glTF file") : line));
    }
    std::istringstream lines(warning);
    for (std::string line; std::getline(lines, line);)
        if (!first_line(line).empty())
            warnings << file << ": " << abbreviated(first_line(line)) << '\n';
    return Loader(model, file, warnings, scene).load();
}

} // namespace rs
