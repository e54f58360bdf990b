#include "scene/gltf_loader.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string_view>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "scene/gltf_textures.h"

namespace rs {
namespace {

// Extensions this loader understands. Of KHR_materials_volume only thicknessFactor > 0 is read: it marks a
// transmissive mesh as a closed solid that refracts rather than an infinitely thin wall (the path tracer's
// BSDF, shaders/shared/bsdf.h); its attenuation is not read.
constexpr std::array<std::string_view, 7> supported_extensions = {
    "KHR_lights_punctual",   "KHR_materials_emissive_strength", "KHR_materials_specular",
    "KHR_materials_ior",     "KHR_materials_transmission",      "KHR_materials_volume",
    "KHR_texture_transform",
};

bool is_supported(std::string_view extension)
{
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
    Loader(const tinygltf::Model& model, std::string file, std::ostream& warnings)
        : model_(model), file_(std::move(file)), warnings_(warnings), textures_(model, file_, warnings, scene_.textures)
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
            throw SceneError(file_ + ": no triangles in the default scene");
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
        for (const std::string& name : model_.extensionsUsed)
            if (!is_supported(name))
                warn("extension " + name + " is not supported; ignoring it");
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
        if (const tinygltf::Value* e = extension(m.extensions, "KHR_materials_transmission"))
            r.transmission = static_cast<float>(number(*e, "transmissionFactor", 0.0));
        // KHR_materials_volume: thicknessFactor 0 (its default) means thin-walled, anything more a volume.
        if (const tinygltf::Value* e = extension(m.extensions, "KHR_materials_volume"))
            r.volume = number(*e, "thicknessFactor", 0.0) > 0.0;
        r.double_sided = m.doubleSided;
        const std::string place = item("materials", index);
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
        if (model_.defaultScene >= 0 || !model_.scenes.empty()) {
            int s = std::max(model_.defaultScene, 0);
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

    std::vector<glm::vec3> read_vec3(int index, const std::string& place, const char* semantic) const
    {
        check_index(index, model_.accessors.size(), "accessors", place);
        auto i = static_cast<std::size_t>(index);
        const tinygltf::Accessor& a = model_.accessors[i];
        if (a.type != TINYGLTF_TYPE_VEC3 || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
            fail(place + " (" + item("accessors", i) + ")", std::string(semantic) + " must be float VEC3, is " +
                                                              component_name(a.componentType) + " " + type_name(a.type));
        std::vector<unsigned char> bytes = gather(i, 12, true);
        std::vector<glm::vec3> r(a.count);
        if (!bytes.empty())
            std::memcpy(r.data(), bytes.data(), bytes.size());
        return r;
    }

    // TEXCOORD_n (3.7.2.1): float, or normalized unsigned byte / short VEC2 (value / 255 or / 65535).
    // Any other type is a warning and the mesh goes without this set (nullopt).
    std::optional<std::vector<glm::vec2>> read_texcoords(int index, const std::string& place) const
    {
        check_index(index, model_.accessors.size(), "accessors", place);
        auto i = static_cast<std::size_t>(index);
        const tinygltf::Accessor& a = model_.accessors[i];
        std::size_t component = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT            ? 4
                                : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                                : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE  ? 1
                                                                                            : 0;
        if (a.type != TINYGLTF_TYPE_VEC2 || component == 0 || (component < 4 && !a.normalized)) {
            warn(place + " (" + item("accessors", i) + ") is " + component_name(a.componentType) + " " + type_name(a.type) +
                 ", not float or normalized unsigned VEC2; ignoring it");
            return std::nullopt;
        }
        std::vector<unsigned char> bytes = gather(i, 2 * component, true);
        std::vector<glm::vec2> r(a.count);
        for (std::size_t k = 0; k < a.count; ++k)
            for (std::size_t c = 0; c < 2; ++c) {
                const unsigned char* p = bytes.data() + (2 * k + c) * component;
                if (component == 4)
                    std::memcpy(&r[k][int(c)], p, 4);
                else
                    r[k][int(c)] = float(read_index(p, component)) / (component == 1 ? 255.0f : 65535.0f);
            }
        return r;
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
        std::vector<glm::vec3> positions = read_vec3(pos_it->second, place + ".attributes.POSITION", "POSITION");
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
            std::optional<std::vector<glm::vec2>> t = read_texcoords(it->second, place + ".attributes." + name);
            if (!t)
                continue;
            if (t->size() != nv)
                fail(place, name + " has " + std::to_string(t->size()) + " elements but POSITION has " + std::to_string(nv));
            uv[set] = std::move(*t);
            has_uv[set] = true;
        }
        std::array<std::vector<glm::vec2>*, 2> mesh_uv{&mesh.texcoords0, &mesh.texcoords1};
        for (int set = 0; set < 2; ++set)
            if (has_uv[set] && mesh_uv[set]->size() < mesh.positions.size())
                mesh_uv[set]->resize(mesh.positions.size(), glm::vec2(0.0f)); // earlier primitives without the set
        auto push_uv = [&](std::size_t vertex) {
            for (int set = 0; set < 2; ++set)
                if (has_uv[set] || !mesh_uv[set]->empty())
                    mesh_uv[set]->push_back(has_uv[set] ? uv[set][vertex] : glm::vec2(0.0f));
        };

        std::optional<std::vector<glm::vec3>> normals;
        if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
            check_index(it->second, model_.accessors.size(), "accessors", place + ".attributes.NORMAL");
            const tinygltf::Accessor& a = model_.accessors[static_cast<std::size_t>(it->second)];
            if (a.type == TINYGLTF_TYPE_VEC3 && a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
                normals = read_vec3(it->second, place + ".attributes.NORMAL", "NORMAL");
                if (normals->size() != nv)
                    fail(place, "NORMAL has " + std::to_string(normals->size()) + " elements but POSITION has " + std::to_string(nv));
            } else {
                warn(place + ": NORMAL is " + component_name(a.componentType) + " " + type_name(a.type) +
                     ", not float VEC3; computing flat normals");
            }
        }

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

Scene load_gltf(const std::filesystem::path& path, std::ostream& warnings)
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
    return Loader(model, file, warnings).load();
}

} // namespace rs
