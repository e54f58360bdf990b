#include "scene/json_scene_loader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <string_view>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "scene/gltf_loader.h"
#include "scene/material.h"

namespace rs {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

std::string format_number(double x)
{
    if (x == std::floor(x) && std::abs(x) < 1e15)
        return std::to_string(static_cast<long long>(x));
    std::ostringstream s;
    s << x;
    return s.str();
}

// A value of the document with its JSON path, for messages such as "materials[2].ior: expected ...".
class Value {
public:
    Value(const json& value, std::string path, const std::string& file) : value_(value), path_(std::move(path)), file_(file) {}

    [[noreturn]] void fail(const std::string& problem) const
    {
        throw SceneError(file_ + ": " + (path_.empty() ? "" : path_ + ": ") + problem);
    }

    const std::string& path() const { return path_; }
    const json& raw() const { return value_; }
    bool is_object() const { return value_.is_object(); }
    bool is_array() const { return value_.is_array(); }
    bool is_string() const { return value_.is_string(); }
    bool is_number() const { return value_.is_number(); }

    bool has(std::string_view key) const { return value_.is_object() && value_.contains(key); }

    Value operator[](std::string_view key) const
    {
        if (!has(key))
            fail("missing key '" + std::string(key) + "'");
        return Value(value_.at(key), (path_.empty() ? "" : path_ + ".") + std::string(key), file_);
    }

    std::size_t size() const { return value_.size(); }
    Value item(std::size_t i) const { return Value(value_.at(i), path_ + "[" + std::to_string(i) + "]", file_); }

    void expect_object() const
    {
        if (!value_.is_object())
            fail("expected an object");
    }
    void expect_array() const
    {
        if (!value_.is_array())
            fail("expected an array");
    }

    // An object whose keys are all in `allowed`.
    void only_keys(std::initializer_list<std::string_view> allowed) const
    {
        expect_object();
        for (auto it = value_.begin(); it != value_.end(); ++it) {
            if (std::find(allowed.begin(), allowed.end(), it.key()) != allowed.end())
                continue;
            std::string list;
            for (std::string_view k : allowed)
                list += (list.empty() ? "" : ", ") + std::string(k);
            Value(it.value(), (path_.empty() ? "" : path_ + ".") + it.key(), file_)
                .fail("unknown key (expected one of: " + list + ")");
        }
    }

    std::string string() const
    {
        if (!value_.is_string())
            fail("expected a string");
        return value_.get<std::string>();
    }

    bool boolean() const
    {
        if (!value_.is_boolean())
            fail("expected true or false");
        return value_.get<bool>();
    }

    // A finite number; lo/hi bounds are checked when finite, *_open makes them exclusive.
    float number(double lo = -std::numeric_limits<double>::infinity(), bool lo_open = false,
                 double hi = std::numeric_limits<double>::infinity(), bool hi_open = false) const
    {
        bool ok = value_.is_number();
        double x = ok ? value_.get<double>() : 0.0;
        ok = ok && std::isfinite(x) && std::abs(x) <= double(std::numeric_limits<float>::max());
        ok = ok && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
        if (!ok)
            fail("expected " + describe_range("a number", lo, lo_open, hi, hi_open));
        return float(x);
    }

    std::uint32_t integer(std::uint32_t lo, std::uint32_t hi) const
    {
        bool ok = value_.is_number_integer() && (value_.is_number_unsigned() || value_.get<std::int64_t>() >= 0);
        std::uint64_t x = ok ? value_.get<std::uint64_t>() : 0;
        if (!ok || x < lo || x > hi)
            fail("expected " + describe_range("an integer", lo, false, hi, false));
        return std::uint32_t(x);
    }

    glm::vec3 vec3() const
    {
        if (!value_.is_array() || value_.size() != 3)
            fail("expected an array of 3 numbers");
        glm::vec3 v;
        for (int k = 0; k < 3; ++k)
            v[k] = item(std::size_t(k)).number();
        return v;
    }

    glm::vec3 direction() const
    {
        glm::vec3 v = vec3();
        float len = glm::length(v);
        if (!(len > 0.0f) || !std::isfinite(len))
            fail("expected a non-zero vector of 3 numbers");
        return v / len;
    }

    // A colour: one number >= 0 for grey, or an array of 3 numbers >= 0.
    glm::vec3 color() const
    {
        if (value_.is_number())
            return glm::vec3(number(0.0));
        if (!value_.is_array() || value_.size() != 3)
            fail("expected a colour: a number >= 0 or an array of 3 numbers >= 0");
        glm::vec3 c;
        for (int k = 0; k < 3; ++k)
            c[k] = item(std::size_t(k)).number(0.0);
        return c;
    }

private:
    static std::string describe_range(const std::string& what, double lo, bool lo_open, double hi, bool hi_open)
    {
        bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
        if (has_lo && has_hi && !lo_open && !hi_open)
            return what + " in [" + format_number(lo) + ", " + format_number(hi) + "]";
        if (has_lo && has_hi)
            return what + " in " + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + (hi_open ? ")" : "]");
        if (has_lo)
            return what + (lo_open ? " > " : " >= ") + format_number(lo);
        if (has_hi)
            return what + (hi_open ? " < " : " <= ") + format_number(hi);
        return what;
    }

    const json& value_;
    std::string path_;
    const std::string& file_;
};

constexpr float kInf = std::numeric_limits<float>::infinity();

// The two unit vectors u, v with u x v = n that planes and disks span: u is world X projected into the plane
// (world Z when n is nearly X), so a floor's edges follow the world axes.
void tangents(glm::vec3 n, glm::vec3& u, glm::vec3& v)
{
    glm::vec3 axis = std::abs(n.x) < 0.9f ? glm::vec3(1.0f, 0.0f, 0.0f) : glm::vec3(0.0f, 0.0f, 1.0f);
    u = glm::normalize(axis - glm::dot(axis, n) * n);
    v = glm::cross(n, u);
}

class Loader {
public:
    Loader(const std::string& name, const fs::path& base, std::ostream& warnings)
        : name_(name), base_(base), warnings_(warnings)
    {
    }

    Scene load(const json& document)
    {
        Value root(document, "", name_);
        if (!root.is_object())
            root.fail("expected a JSON object at the top level");
        root.only_keys({"camera", "render", "environment", "materials", "lights", "objects"});
        if (root.has("materials"))
            read_materials(root["materials"]);
        if (root.has("camera"))
            read_camera(root["camera"]);
        if (root.has("render"))
            read_render(root["render"]);
        if (root.has("environment"))
            read_environment(root["environment"]);
        if (root.has("objects")) {
            Value objects = root["objects"];
            objects.expect_array();
            for (std::size_t i = 0; i < objects.size(); ++i)
                read_object(objects.item(i));
        }
        if (root.has("lights")) {
            Value lights = root["lights"];
            lights.expect_array();
            for (std::size_t i = 0; i < lights.size(); ++i)
                read_light(lights.item(i));
        }
        return std::move(scene_);
    }

private:
    // ---- materials -------------------------------------------------------------------------------------

    void read_materials(const Value& list)
    {
        list.expect_array();
        for (std::size_t i = 0; i < list.size(); ++i) {
            Value m = list.item(i);
            scene_.materials.push_back(read_material(m));
            if (m.has("name")) {
                const std::string& name = scene_.materials.back().name;
                auto [it, inserted] = material_names_.emplace(name, std::uint32_t(i));
                if (!inserted)
                    m["name"].fail("'" + name + "' is already the name of materials[" + std::to_string(it->second) + "]");
            }
        }
        file_materials_ = list.size();
    }

    Material read_material(const Value& v)
    {
        v.only_keys({"name", "ka", "kd", "ks", "q", "k_refl", "k_trans", "ior", "fresnel", "f0", "glossy_exponent",
                     "base_color", "metallic", "roughness", "specular", "specular_color", "transmission", "thin_walled",
                     "emission", "double_sided", "checker"});
        Material m;
        // Native PBR defaults: a rough dielectric (glTF's default is a rough metal, which surprises here).
        m.base_color = glm::vec3(0.8f);
        m.metallic = 0.0f;
        m.roughness = 1.0f;
        m.volume = true;
        if (v.has("name"))
            m.name = v["name"].string();
        if (v.has("ior"))
            m.ior = v["ior"].number(0.0, true);

        const bool classic = v.has("ka") || v.has("kd") || v.has("ks") || v.has("q") || v.has("k_refl") ||
                             v.has("k_trans") || v.has("fresnel") || v.has("f0") || v.has("glossy_exponent");
        if (classic) {
            ClassicMaterial c;
            if (v.has("kd"))
                c.kd = v["kd"].color();
            if (v.has("ks"))
                c.ks = v["ks"].color();
            c.ka = v.has("ka") ? v["ka"].color() : ambient_fraction * glm::min(c.kd + c.ks, glm::vec3(1.0f));
            c.q = v.has("q") ? v["q"].number(0.0, true) : 32.0f;
            if (v.has("k_refl"))
                c.k_refl = v["k_refl"].color();
            if (v.has("k_trans"))
                c.k_trans = v["k_trans"].color();
            if (v.has("fresnel"))
                c.fresnel = v["fresnel"].boolean();
            if (v.has("f0"))
                c.f0 = v["f0"].number(0.0, false, 1.0, false);
            if (v.has("glossy_exponent"))
                c.glossy_exponent = v["glossy_exponent"].number(0.0);
            pbr_from_classic(c, m);
            m.classic = c;
        }
        if (v.has("base_color"))
            m.base_color = v["base_color"].color();
        if (v.has("metallic"))
            m.metallic = v["metallic"].number(0.0, false, 1.0, false);
        if (v.has("roughness"))
            m.roughness = v["roughness"].number(0.0, false, 1.0, false);
        if (v.has("specular"))
            m.specular = v["specular"].number(0.0, false, 1.0, false);
        if (v.has("specular_color"))
            m.specular_color = v["specular_color"].color();
        if (v.has("transmission"))
            m.transmission = v["transmission"].number(0.0, false, 1.0, false);
        if (v.has("thin_walled"))
            m.volume = !v["thin_walled"].boolean();
        if (v.has("emission"))
            m.emission = v["emission"].color();
        if (v.has("double_sided"))
            m.double_sided = v["double_sided"].boolean();
        if (v.has("checker")) {
            Value c = v["checker"];
            c.only_keys({"color", "scale"});
            Checker checker;
            checker.color = c["color"].color();
            checker.scale = c.has("scale") ? c["scale"].number(0.0, true) : 1.0f;
            m.checker = checker;
        }
        return m;
    }

    // A material by name or by index into "materials".
    std::uint32_t material_ref(const Value& v)
    {
        if (v.is_string()) {
            auto it = material_names_.find(v.string());
            if (it == material_names_.end())
                v.fail("no material named '" + v.string() + "'");
            return it->second;
        }
        if (v.raw().is_number_integer()) {
            std::int64_t i = v.raw().get<std::int64_t>();
            if (i < 0 || std::size_t(i) >= file_materials_)
                v.fail("materials has no entry " + std::to_string(i) + " (it has " + std::to_string(file_materials_) + ")");
            return std::uint32_t(i);
        }
        v.fail("expected a material name or an index into materials");
    }

    // ---- camera, render settings, environment ----------------------------------------------------------

    void read_camera(const Value& v)
    {
        v.only_keys({"position", "look_at", "up", "fov", "aperture", "focus_distance"});
        glm::vec3 eye = v["position"].vec3();
        glm::vec3 target = v["look_at"].vec3();
        glm::vec3 up = v.has("up") ? v["up"].direction() : glm::vec3(0.0f, 1.0f, 0.0f);
        glm::vec3 forward = target - eye;
        float distance = glm::length(forward);
        if (!(distance > 0.0f))
            v["look_at"].fail("equals camera.position: the camera looks nowhere");
        forward /= distance;
        if (glm::length(glm::cross(forward, up)) < 1e-6f)
            (v.has("up") ? v["up"] : v["look_at"]).fail("the up vector is parallel to the viewing direction");
        Camera camera;
        camera.camera_to_world = glm::inverse(glm::lookAt(eye, target, up));
        camera.yfov = glm::radians(v.has("fov") ? v["fov"].number(0.0, true, 180.0, true) : 40.0f);
        camera.aperture_radius = v.has("aperture") ? v["aperture"].number(0.0) : 0.0f;
        camera.focus_distance = v.has("focus_distance") ? v["focus_distance"].number(0.0, true) : distance;
        scene_.camera = camera;
    }

    void read_render(const Value& v)
    {
        v.only_keys({"integrator", "width", "height", "spp", "seed", "max_depth", "min_contribution", "shadow_rays",
                     "glossy_rays", "sampler"});
        RenderSettings& r = scene_.render;
        if (v.has("integrator")) {
            r.integrator = v["integrator"].string();
            if (r.integrator->empty())
                v["integrator"].fail("expected an integrator name");
        }
        if (v.has("width"))
            r.width = v["width"].integer(1, 16384);
        if (v.has("height"))
            r.height = v["height"].integer(1, 16384);
        if (v.has("spp"))
            r.spp = v["spp"].integer(1, 1u << 20);
        if (v.has("seed"))
            r.seed = v["seed"].integer(0, std::numeric_limits<std::uint32_t>::max());
        if (v.has("max_depth"))
            r.max_depth = v["max_depth"].integer(0, 64);
        if (v.has("min_contribution"))
            r.min_contribution = v["min_contribution"].number(0.0, false, 1.0, false);
        if (v.has("shadow_rays"))
            r.shadow_rays = v["shadow_rays"].integer(1, 1024);
        if (v.has("glossy_rays"))
            r.glossy_rays = v["glossy_rays"].integer(1, 1024);
        if (v.has("sampler")) {
            const std::string sampler = v["sampler"].string();
            if (sampler != "sobol" && sampler != "independent")
                v["sampler"].fail("expected \"sobol\" or \"independent\", not \"" + sampler + "\"");
            r.low_discrepancy = sampler == "sobol";
        }
    }

    void read_environment(const Value& v)
    {
        v.only_keys({"color", "map", "rotation"});
        if (v.has("color"))
            scene_.environment.color = v["color"].color();
        if (v.has("map")) {
            fs::path map = resolve(v["map"]);
            scene_.environment.map_path = map.string();
        }
        if (v.has("rotation"))
            scene_.environment.rotation_y = glm::radians(v["rotation"].number());
    }

    // A file named relative to the scene file; it must exist.
    fs::path resolve(const Value& v) const
    {
        std::string name = v.string();
        if (name.empty())
            v.fail("expected a file name");
        fs::path p = fs::path(name).is_absolute() ? fs::path(name) : base_ / name;
        std::error_code ec;
        if (!fs::is_regular_file(p, ec))
            v.fail("no such file '" + p.string() + "'");
        return p;
    }

    // ---- objects ---------------------------------------------------------------------------------------

    void read_object(const Value& v)
    {
        v.expect_object();
        std::string type = v["type"].string();
        if (type == "sphere") {
            v.only_keys({"type", "center", "radius", "material"});
            Shape s;
            s.kind = Shape::Kind::sphere;
            s.center = v["center"].vec3();
            s.radius = v["radius"].number(0.0, true);
            s.material = material_ref(v["material"]);
            scene_.shapes.push_back(s);
        } else if (type == "plane") {
            v.only_keys({"type", "center", "normal", "size", "material"});
            Shape s;
            s.kind = Shape::Kind::plane;
            s.center = v.has("center") ? v["center"].vec3() : glm::vec3(0.0f);
            glm::vec3 n = v["normal"].direction();
            glm::vec2 size(default_plane_size);
            if (v.has("size")) {
                Value size_value = v["size"];
                if (size_value.is_number()) {
                    size = glm::vec2(size_value.number(0.0, true));
                } else {
                    if (!size_value.is_array() || size_value.size() != 2)
                        size_value.fail("expected a number > 0 or an array of 2 numbers > 0");
                    size = glm::vec2(size_value.item(0).number(0.0, true), size_value.item(1).number(0.0, true));
                }
            }
            glm::vec3 u, w;
            tangents(n, u, w);
            s.u = 0.5f * size.x * u;
            s.v = 0.5f * size.y * w;
            s.material = material_ref(v["material"]);
            scene_.shapes.push_back(s);
        } else if (type == "mesh") {
            v.only_keys({"type", "file", "transform", "material"});
            glm::mat4 placement = v.has("transform") ? read_transform(v["transform"]) : glm::mat4(1.0f);
            std::optional<std::uint32_t> material;
            if (v.has("material"))
                material = material_ref(v["material"]);
            place_mesh_file(v["file"], placement, material);
        } else {
            v["type"].fail("unknown object type '" + type + "' (expected sphere, plane or mesh)");
        }
    }

    // {"translate": [x, y, z], "rotate": [x, y, z] degrees, "scale": s or [x, y, z]}, applied as
    // T Rz Ry Rx S (scale first, then rotation about X, Y, Z, then translation); or 16 numbers, a
    // column-major matrix as glTF writes it.
    glm::mat4 read_transform(const Value& v)
    {
        if (v.is_array()) {
            if (v.size() != 16)
                v.fail("expected an object {translate, rotate, scale} or an array of 16 numbers (column-major)");
            glm::mat4 m;
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r)
                    m[c][r] = v.item(std::size_t(4 * c + r)).number();
            if (!(std::abs(glm::determinant(glm::mat3(m))) > 0.0f))
                v.fail("the matrix is singular");
            return m;
        }
        if (!v.is_object())
            v.fail("expected an object {translate, rotate, scale} or an array of 16 numbers (column-major)");
        v.only_keys({"translate", "rotate", "scale"});
        glm::mat4 m(1.0f);
        if (v.has("translate"))
            m = glm::translate(m, v["translate"].vec3());
        if (v.has("rotate")) {
            glm::vec3 r = glm::radians(v["rotate"].vec3());
            m = glm::rotate(m, r.z, glm::vec3(0, 0, 1));
            m = glm::rotate(m, r.y, glm::vec3(0, 1, 0));
            m = glm::rotate(m, r.x, glm::vec3(1, 0, 0));
        }
        if (v.has("scale")) {
            Value s = v["scale"];
            glm::vec3 scale = s.is_number() ? glm::vec3(s.number()) : s.vec3();
            if (scale.x == 0.0f || scale.y == 0.0f || scale.z == 0.0f)
                s.fail("expected non-zero scale factors");
            m = glm::scale(m, scale);
        }
        return m;
    }

    // A glTF file is loaded once, however often it is placed; its meshes are copied once more for each
    // material that overrides theirs.
    struct MeshFile {
        std::vector<Instance> instances;                    // the file's own node placements, mesh indices into scene_
        std::map<std::uint32_t, std::uint32_t> overridden;  // material -> index of the first copied mesh
        std::uint32_t first_mesh = 0;
        std::uint32_t mesh_count = 0;
    };

    void place_mesh_file(const Value& file, const glm::mat4& placement, std::optional<std::uint32_t> material)
    {
        fs::path path = resolve(file);
        std::error_code ec;
        fs::path key = fs::weakly_canonical(path, ec);
        if (ec)
            key = path;
        auto it = mesh_files_.find(key.string());
        if (it == mesh_files_.end()) {
            Scene loaded;
            try {
                loaded = load_gltf(path, warnings_);
            } catch (const SceneError& e) {
                file.fail(e.what());
            }
            if (!loaded.lights.empty() || loaded.camera)
                warnings_ << name_ << ": " << file.path() << ": the lights and camera of " << path.string()
                          << " are not used (a native scene places only its meshes)\n";
            MeshFile mf;
            const std::uint32_t material_base = std::uint32_t(scene_.materials.size());
            // The file's materials index its own textures; here they follow the scene's earlier ones.
            const std::int32_t texture_base = std::int32_t(scene_.textures.size());
            for (Material& m : loaded.materials)
                for (TextureRef* ref : {&m.base_color_texture, &m.metallic_roughness_texture, &m.normal_texture,
                                        &m.emissive_texture, &m.occlusion_texture, &m.clearcoat_texture,
                                        &m.clearcoat_roughness_texture, &m.clearcoat_normal_texture,
                                        &m.transmission_texture})
                    if (ref->present())
                        ref->texture += texture_base;
            scene_.textures.insert(scene_.textures.end(), std::make_move_iterator(loaded.textures.begin()),
                                   std::make_move_iterator(loaded.textures.end()));
            scene_.materials.insert(scene_.materials.end(), loaded.materials.begin(), loaded.materials.end());
            mf.first_mesh = std::uint32_t(scene_.meshes.size());
            mf.mesh_count = std::uint32_t(loaded.meshes.size());
            for (Mesh& mesh : loaded.meshes) {
                for (std::uint32_t& m : mesh.triangle_materials)
                    m += material_base;
                scene_.meshes.push_back(std::move(mesh));
            }
            for (Instance inst : loaded.instances) {
                inst.mesh += mf.first_mesh;
                mf.instances.push_back(inst);
            }
            it = mesh_files_.emplace(key.string(), std::move(mf)).first;
        }
        MeshFile& mf = it->second;
        std::uint32_t shift = 0; // from the file's meshes to the ones used here
        if (material) {
            auto o = mf.overridden.find(*material);
            if (o == mf.overridden.end()) {
                std::uint32_t first = std::uint32_t(scene_.meshes.size());
                for (std::uint32_t k = 0; k < mf.mesh_count; ++k) {
                    Mesh copy = scene_.meshes[mf.first_mesh + k];
                    std::fill(copy.triangle_materials.begin(), copy.triangle_materials.end(), *material);
                    scene_.meshes.push_back(std::move(copy));
                }
                o = mf.overridden.emplace(*material, first).first;
            }
            shift = o->second - mf.first_mesh;
        }
        if (mf.instances.empty())
            warnings_ << name_ << ": " << file.path() << ": " << path.string() << " has no triangles to place\n";
        for (const Instance& inst : mf.instances)
            scene_.instances.push_back({inst.mesh + shift, placement * inst.object_to_world});
    }

    // ---- lights ----------------------------------------------------------------------------------------

    void read_light(const Value& v)
    {
        v.expect_object();
        std::string type = v["type"].string();
        Light light;
        if (type == "point" || type == "spot") {
            if (type == "point")
                v.only_keys({"type", "position", "color", "intensity", "range"});
            else
                v.only_keys({"type", "position", "direction", "color", "intensity", "range", "inner_cone", "outer_cone"});
            light.kind = type == "point" ? Light::Kind::point : Light::Kind::spot;
            light.position = v["position"].vec3();
            read_punctual_power(v, light);
            if (v.has("range"))
                light.range = v["range"].number(0.0);
            if (type == "spot") {
                light.direction = v["direction"].direction();
                light.outer_cone = glm::radians(v.has("outer_cone") ? v["outer_cone"].number(0.0, true, 90.0, false) : 45.0f);
                light.inner_cone = glm::radians(v.has("inner_cone") ? v["inner_cone"].number(0.0, false, 90.0, false) : 0.0f);
                if (light.inner_cone >= light.outer_cone)
                    v["inner_cone"].fail("expected an angle below outer_cone");
            }
            scene_.lights.push_back(light);
            return;
        }
        if (type == "directional") {
            v.only_keys({"type", "direction", "color", "intensity"});
            light.kind = Light::Kind::directional;
            light.direction = v["direction"].direction();
            read_punctual_power(v, light);
            scene_.lights.push_back(light);
            return;
        }

        // Area lights: an emissive material of their own and the primitives that carry it.
        Material emitter;
        emitter.name = "light " + v.path();
        emitter.base_color = glm::vec3(0.0f);
        emitter.metallic = 0.0f;
        emitter.specular = 0.0f;
        emitter.classic = ClassicMaterial{};
        emitter.classic->q = 1.0f;
        const std::uint32_t material = std::uint32_t(scene_.materials.size());
        light.kind = Light::Kind::area;
        light.material = material;
        if (type == "quad") {
            v.only_keys({"type", "corner", "edge_u", "edge_v", "radiance", "double_sided"});
            glm::vec3 corner = v["corner"].vec3();
            glm::vec3 eu = v["edge_u"].vec3();
            glm::vec3 ev = v["edge_v"].vec3();
            glm::vec3 n = glm::cross(eu, ev);
            if (!(glm::length(n) > 0.0f))
                v["edge_v"].fail("parallel to edge_u: the quad has no area");
            n = glm::normalize(n);
            Mesh mesh;
            mesh.name = emitter.name;
            mesh.positions = {corner, corner + eu, corner + eu + ev, corner + ev};
            mesh.normals.assign(4, n);
            mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
            mesh.triangle_materials = {material, material};
            scene_.meshes.push_back(std::move(mesh));
            scene_.instances.push_back({std::uint32_t(scene_.meshes.size() - 1), glm::mat4(1.0f)});
            light.position = corner + 0.5f * (eu + ev);
            light.direction = -n;
        } else if (type == "disk") {
            v.only_keys({"type", "center", "normal", "radius", "radiance", "double_sided"});
            Shape s;
            s.kind = Shape::Kind::disk;
            s.center = v["center"].vec3();
            glm::vec3 n = v["normal"].direction();
            float r = v["radius"].number(0.0, true);
            glm::vec3 u, w;
            tangents(n, u, w);
            s.u = r * u;
            s.v = r * w;
            s.material = material;
            scene_.shapes.push_back(s);
            light.position = s.center;
            light.direction = -n;
        } else if (type == "sphere") {
            v.only_keys({"type", "center", "radius", "radiance"});
            Shape s;
            s.kind = Shape::Kind::sphere;
            s.center = v["center"].vec3();
            s.radius = v["radius"].number(0.0, true);
            s.material = material;
            scene_.shapes.push_back(s);
            light.position = s.center;
        } else {
            v["type"].fail("unknown light type '" + type + "' (expected point, spot, directional, quad, disk or sphere)");
        }
        emitter.emission = v["radiance"].color();
        emitter.double_sided = v.has("double_sided") && v["double_sided"].boolean();
        scene_.materials.push_back(emitter);
        scene_.lights.push_back(light);
    }

    // KHR_lights_punctual's units: intensity in W/sr (point, spot) or W/m^2 (directional), times color.
    static void read_punctual_power(const Value& v, Light& light)
    {
        light.color = v.has("color") ? v["color"].color() : glm::vec3(1.0f);
        light.intensity = v.has("intensity") ? v["intensity"].number(0.0) : 1.0f;
    }

    static constexpr float default_plane_size = 1000.0f; // metres, when a plane gives no size

    std::string name_;
    fs::path base_;
    std::ostream& warnings_;
    Scene scene_;
    std::map<std::string, std::uint32_t> material_names_;
    std::map<std::string, MeshFile> mesh_files_;
    std::size_t file_materials_ = 0; // the materials the file lists, not those of lights or glTF files
};

} // namespace

Scene parse_json_scene(const std::string& text, const std::string& name, const fs::path& base, std::ostream& warnings)
{
    json document;
    try {
        document = json::parse(text, nullptr, true, /*ignore_comments=*/true);
    } catch (const json::parse_error& e) {
        // nlohmann's message: "[json.exception.parse_error.101] parse error at line L, column C: ..."
        std::string what = e.what();
        std::size_t at = what.find("parse error at ");
        throw SceneError(name + ": " + (at == std::string::npos ? what : what.substr(at + 15)));
    }
    Loader loader(name, base, warnings);
    return loader.load(document);
}

Scene load_json_scene(const fs::path& path, std::ostream& warnings)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw SceneError(path.string() + ": cannot open the file");
    std::stringstream text;
    text << in.rdbuf();
    if (in.bad())
        throw SceneError(path.string() + ": read error");
    return parse_json_scene(text.str(), path.string(), path.parent_path(), warnings);
}

} // namespace rs
