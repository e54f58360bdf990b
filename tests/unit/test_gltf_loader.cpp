// glTF loading (host/scene/gltf_loader.h), scene defaults (scene_defaults.h) and the material mapping
// (material.h). Most tests write the small glTF files they need; the rest read Debian's assimp test models,
// the shared reference scenes and the project's own scenes, skipping when those are absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_access.hpp>
#include <nlohmann/json.hpp>

#include "packed/packed_scene.h"
#include "scene/gltf_loader.h"
#include "scene/material.h"
#include "scene/scene_defaults.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace rs {
namespace {

constexpr int kUByte = 5121, kUShort = 5123, kUInt = 5125, kFloat = 5126;

using test::base64;

void write_bytes(const fs::path& path, const std::string& bytes)
{
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_bytes(const fs::path& path)
{
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// Builds a glTF document with one binary buffer, then writes it as .gltf (data URI or external .bin) or .glb.
struct Gltf {
    json j = {{"asset", {{"version", "2.0"}}}};
    std::vector<unsigned char> bin;

    int view(const void* data, std::size_t bytes, std::size_t stride = 0)
    {
        while (bin.size() % 4)
            bin.push_back(0);
        json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
        if (stride)
            v["byteStride"] = stride;
        const auto* p = static_cast<const unsigned char*>(data);
        bin.insert(bin.end(), p, p + bytes);
        j["bufferViews"].push_back(v);
        return int(j["bufferViews"].size()) - 1;
    }

    int accessor(json a)
    {
        j["accessors"].push_back(std::move(a));
        return int(j["accessors"].size()) - 1;
    }

    int vec3(const std::vector<glm::vec3>& v)
    {
        int bv = view(v.data(), v.size() * sizeof(glm::vec3));
        glm::vec3 lo(1e30f), hi(-1e30f);
        for (glm::vec3 p : v) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        json a = {{"bufferView", bv}, {"componentType", kFloat}, {"count", v.size()}, {"type", "VEC3"}};
        if (std::isfinite(lo.x + lo.y + lo.z + hi.x + hi.y + hi.z)) {
            a["min"] = {lo.x, lo.y, lo.z};
            a["max"] = {hi.x, hi.y, hi.z};
        }
        return accessor(a);
    }

    template <class T>
    int indices(const std::vector<T>& v)
    {
        int bv = view(v.data(), v.size() * sizeof(T));
        int type = sizeof(T) == 1 ? kUByte : sizeof(T) == 2 ? kUShort : kUInt;
        return accessor({{"bufferView", bv}, {"componentType", type}, {"count", v.size()}, {"type", "SCALAR"}});
    }

    int mesh(json primitives)
    {
        j["meshes"].push_back({{"primitives", std::move(primitives)}});
        return int(j["meshes"].size()) - 1;
    }

    int node(json n)
    {
        j["nodes"].push_back(std::move(n));
        return int(j["nodes"].size()) - 1;
    }

    void scene(const std::vector<int>& roots)
    {
        j["scenes"] = json::array({{{"nodes", roots}}});
        j["scene"] = 0;
    }

    json document_with_uri(const std::string& uri) const
    {
        json d = j;
        if (bin.empty())
            return d;
        d["buffers"] = json::array({{{"byteLength", bin.size()}}});
        if (!uri.empty())
            d["buffers"][0]["uri"] = uri;
        return d;
    }

    fs::path write(const fs::path& path) const
    {
        write_bytes(path, document_with_uri("data:application/octet-stream;base64," + base64(bin)).dump(1));
        return path;
    }

    fs::path write_external(const fs::path& path) const
    {
        fs::path bin_path = path;
        bin_path.replace_extension(".bin");
        write_bytes(bin_path, std::string(bin.begin(), bin.end()));
        write_bytes(path, document_with_uri(bin_path.filename().string()).dump(1));
        return path;
    }

    fs::path write_glb(const fs::path& path) const
    {
        std::string text = document_with_uri("").dump();
        while (text.size() % 4)
            text += ' ';
        std::string payload(bin.begin(), bin.end());
        while (payload.size() % 4)
            payload += '\0';
        auto u32 = [](std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
        std::string out = "glTF" + u32(2) + u32(std::uint32_t(12 + 8 + text.size() + 8 + payload.size()));
        out += u32(std::uint32_t(text.size())) + u32(0x4E4F534A) + text;
        out += u32(std::uint32_t(payload.size())) + u32(0x004E4942) + payload;
        write_bytes(path, out);
        return path;
    }
};

// A unit quad in the XY plane facing +Z, indices 0 1 2, 0 2 3.
const std::vector<glm::vec3> quad_positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
const std::vector<glm::vec3> quad_normals(4, glm::vec3(0, 0, 1));

json quad_primitive(Gltf& g, bool with_normals = true)
{
    json attributes = {{"POSITION", g.vec3(quad_positions)}};
    if (with_normals)
        attributes["NORMAL"] = g.vec3(quad_normals);
    return {{"attributes", attributes}, {"indices", g.indices(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 3})}};
}

// A file with one quad on one root node.
Gltf quad_file()
{
    Gltf g;
    int m = g.mesh(json::array({quad_primitive(g)}));
    g.scene({g.node({{"mesh", m}})});
    return g;
}

struct Loaded {
    Scene scene;
    std::string warnings;
};

Loaded load(const fs::path& path)
{
    std::ostringstream w;
    Scene s = load_gltf(path, w);
    return {std::move(s), w.str()};
}

// The SceneError message of loading `path`, or "" when it loads.
std::string error_of(const fs::path& path)
{
    try {
        std::ostringstream w;
        load_gltf(path, w);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::size_t line_count(const std::string& text) { return std::size_t(std::count(text.begin(), text.end(), '\n')); }

// Checks that an error names the file, says `what`, and fits on one line.
void expect_error(const fs::path& path, const std::vector<std::string>& parts)
{
    std::string message = error_of(path);
    ASSERT_FALSE(message.empty()) << path << " loaded, but should not have";
    EXPECT_TRUE(contains(message, path.string())) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& part : parts)
        EXPECT_TRUE(contains(message, part)) << "'" << part << "' missing from: " << message;
}

glm::vec3 face_normal(const TriangleSoup& soup, std::size_t t)
{
    glm::vec3 a = soup.positions[3 * t], b = soup.positions[3 * t + 1], c = soup.positions[3 * t + 2];
    return glm::cross(b - a, c - a);
}

void expect_near(glm::vec3 a, glm::vec3 b, float tolerance = 1e-5f)
{
    EXPECT_NEAR(a.x, b.x, tolerance) << "x";
    EXPECT_NEAR(a.y, b.y, tolerance) << "y";
    EXPECT_NEAR(a.z, b.z, tolerance) << "z";
}

// ---- Independent expectations for real files: counts read with nlohmann::json straight from the file.

json read_document(const fs::path& path)
{
    std::string bytes = read_bytes(path);
    if (bytes.compare(0, 4, "glTF") == 0) {
        std::uint32_t length;
        std::memcpy(&length, bytes.data() + 12, 4);
        return json::parse(bytes.substr(20, length));
    }
    return json::parse(bytes);
}

struct Counts {
    std::size_t triangles = 0;
    std::size_t instances = 0;
};

Counts reference_counts(const fs::path& path)
{
    json d = read_document(path);
    Counts c;
    std::function<void(int)> visit = [&](int n) {
        const json& node = d["nodes"][std::size_t(n)];
        if (node.contains("mesh")) {
            std::size_t triangles = 0;
            for (const json& p : d["meshes"][node["mesh"].get<std::size_t>()]["primitives"]) {
                int mode = p.value("mode", 4);
                std::size_t n_indices = p.contains("indices") ? d["accessors"][p["indices"].get<std::size_t>()]["count"].get<std::size_t>()
                                                              : d["accessors"][p["attributes"]["POSITION"].get<std::size_t>()]["count"].get<std::size_t>();
                if (mode == 4)
                    triangles += n_indices / 3;
                else if ((mode == 5 || mode == 6) && n_indices >= 3)
                    triangles += n_indices - 2;
            }
            if (triangles > 0) {
                c.triangles += triangles;
                ++c.instances;
            }
        }
        for (const json& child : node.value("children", json::array()))
            visit(child.get<int>());
    };
    std::size_t scene = d.value("scene", 0);
    for (const json& n : d["scenes"][scene]["nodes"])
        visit(n.get<int>());
    return c;
}

// ============================================================================================== geometry

TEST(GltfLoader, IndexComponentTypesAndNonIndexed)
{
    fs::path dir = test::scratch_dir();
    const std::vector<unsigned> expected = {0, 1, 2, 0, 2, 3};
    auto check = [&](const Gltf& g, const std::string& name, std::size_t vertices) {
        SCOPED_TRACE(name);
        Loaded l = load(g.write(dir / name));
        ASSERT_EQ(l.scene.meshes.size(), 1u);
        const Mesh& m = l.scene.meshes[0];
        EXPECT_EQ(m.positions.size(), vertices);
        EXPECT_EQ(m.normals.size(), vertices);
        ASSERT_EQ(m.triangles.size(), 2u);
        EXPECT_EQ(l.scene.triangle_count(), 2u);
        EXPECT_EQ(m.triangle_materials.size(), 2u);
        if (vertices == 4) {
            for (std::size_t t = 0; t < 2; ++t)
                for (int k = 0; k < 3; ++k)
                    EXPECT_EQ(m.triangles[t][k], expected[3 * t + std::size_t(k)]);
        }
        EXPECT_TRUE(l.warnings.empty()) << l.warnings;
    };
    auto with_indices = [&](auto indices, const std::string& name) {
        Gltf g;
        json p = {{"attributes", {{"POSITION", g.vec3(quad_positions)}, {"NORMAL", g.vec3(quad_normals)}}}, {"indices", g.indices(indices)}};
        g.scene({g.node({{"mesh", g.mesh(json::array({p}))}})});
        check(g, name, 4);
    };
    with_indices(std::vector<std::uint8_t>{0, 1, 2, 0, 2, 3}, "u8.gltf");
    with_indices(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 3}, "u16.gltf");
    with_indices(std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}, "u32.gltf");

    Gltf g;
    std::vector<glm::vec3> soup;
    for (unsigned i : expected)
        soup.push_back(quad_positions[i]);
    json p = {{"attributes", {{"POSITION", g.vec3(soup)}, {"NORMAL", g.vec3(std::vector<glm::vec3>(6, {0, 0, 1}))}}}};
    g.scene({g.node({{"mesh", g.mesh(json::array({p}))}})});
    check(g, "non-indexed.gltf", 6);
    Loaded l = load(dir / "non-indexed.gltf");
    EXPECT_EQ(l.scene.meshes[0].triangles[1], glm::uvec3(3, 4, 5));
}

TEST(GltfLoader, StripsAndFansKeepTheFrontFace)
{
    fs::path dir = test::scratch_dir();
    // Strip: a 2 x 1 band zigzagging top, bottom, top, ...; the first triangle is counter-clockwise.
    std::vector<glm::vec3> strip = {{0, 1, 0}, {0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {2, 1, 0}, {2, 0, 0}};
    // Fan: centre, then five points counter-clockwise on a half circle.
    std::vector<glm::vec3> fan = {{0, 0, 0}};
    for (int i = 0; i <= 4; ++i) {
        float a = glm::pi<float>() * float(i) / 4.0f;
        fan.emplace_back(std::cos(a), std::sin(a), 0.0f);
    }
    for (bool indexed : {false, true}) {
        for (int mode : {5, 6}) {
            SCOPED_TRACE("mode " + std::to_string(mode) + (indexed ? " indexed" : ""));
            const std::vector<glm::vec3>& v = mode == 5 ? strip : fan;
            Gltf g;
            json p = {{"attributes", {{"POSITION", g.vec3(v)}}}, {"mode", mode}};
            if (indexed) {
                std::vector<std::uint32_t> idx(v.size());
                for (std::size_t i = 0; i < v.size(); ++i)
                    idx[i] = std::uint32_t(i);
                p["indices"] = g.indices(idx);
            }
            g.scene({g.node({{"mesh", g.mesh(json::array({p}))}})});
            Loaded l = load(g.write(dir / "topology.gltf"));
            TriangleSoup soup = flatten(l.scene);
            ASSERT_EQ(soup.size(), v.size() - 2);
            float area = 0.0f;
            for (std::size_t t = 0; t < soup.size(); ++t) {
                glm::vec3 n = face_normal(soup, t);
                EXPECT_GT(n.z, 0.0f) << "triangle " << t << " is back-facing";
                area += 0.5f * glm::length(n);
                // No NORMAL: flat normals on the front side.
                for (int k = 0; k < 3; ++k)
                    expect_near(soup.normals[3 * t + std::size_t(k)], {0, 0, 1});
            }
            float expected_area = mode == 5 ? 2.0f : 4.0f * 0.5f * std::sin(glm::pi<float>() / 4.0f);
            EXPECT_NEAR(area, expected_area, 1e-5f);
        }
    }
}

TEST(GltfLoader, PointsAndLinesAreSkippedWithOneWarningPerMesh)
{
    Gltf g;
    json tri = quad_primitive(g);
    json lines = {{"attributes", {{"POSITION", tri["attributes"]["POSITION"]}}}, {"mode", 1}};
    json points = {{"attributes", {{"POSITION", tri["attributes"]["POSITION"]}}}, {"mode", 0}};
    int m0 = g.mesh(json::array({tri, lines, points}));
    int m1 = g.mesh(json::array({lines}));
    g.scene({g.node({{"mesh", m0}}), g.node({{"mesh", m1}})});
    Loaded l = load(g.write(test::scratch_dir() / "lines.gltf"));
    EXPECT_EQ(l.scene.triangle_count(), 2u);
    EXPECT_EQ(l.scene.meshes.size(), 1u);
    EXPECT_EQ(l.scene.instances.size(), 1u);
    EXPECT_EQ(line_count(l.warnings), 2u) << l.warnings;
    EXPECT_TRUE(contains(l.warnings, "meshes[0]: skipping 2 point or line primitives")) << l.warnings;
    EXPECT_TRUE(contains(l.warnings, "meshes[1]: skipping 1 point or line primitive ")) << l.warnings;
}

TEST(GltfLoader, TrianglesIndexCountNotMultipleOfThreeWarns)
{
    Gltf g;
    json p = {{"attributes", {{"POSITION", g.vec3(quad_positions)}}}, {"indices", g.indices(std::vector<std::uint8_t>{0, 1, 2, 0, 2})}};
    g.scene({g.node({{"mesh", g.mesh(json::array({p}))}})});
    Loaded l = load(g.write(test::scratch_dir() / "five.gltf"));
    EXPECT_EQ(l.scene.triangle_count(), 1u);
    EXPECT_TRUE(contains(l.warnings, "not a multiple of 3")) << l.warnings;
}

// ============================================================================================ transforms

// World position of the first vertex of the first triangle of instance `i`.
glm::vec3 world_vertex(const Scene& s, std::size_t i, glm::vec3 local)
{
    return glm::vec3(s.instances[i].object_to_world * glm::vec4(local, 1.0f));
}

TEST(GltfLoader, TrsMatrixAndHierarchy)
{
    const float s45 = std::sqrt(0.5f);
    Gltf g;
    std::vector<glm::vec3> tri = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    json p = {{"attributes", {{"POSITION", g.vec3(tri)}}}};
    int m = g.mesh(json::array({p}));
    // T * R * S: (1,0,0) -> scale (2,1,1) -> (2,0,0) -> 90 degrees about Z -> (0,2,0) -> + (1,2,3).
    int trs = g.node({{"mesh", m}, {"translation", {1, 2, 3}}, {"rotation", {0, 0, s45, s45}}, {"scale", {2, 1, 1}}});
    // The same transform as a column-major matrix.
    int mat = g.node({{"mesh", m}, {"matrix", {0, 2, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 1, 2, 3, 1}}});
    // Parent: translate (10,0,0) and scale 2; child: 90 degrees about Y. (1,0,0) -> (0,0,-1) -> (0,0,-2) -> (10,0,-2).
    int child = g.node({{"mesh", m}, {"rotation", {0, s45, 0, s45}}});
    int parent = g.node({{"children", {child}}, {"translation", {10, 0, 0}}, {"scale", {2, 2, 2}}});
    g.scene({trs, mat, parent});
    Loaded l = load(g.write(test::scratch_dir() / "transforms.gltf"));
    ASSERT_EQ(l.scene.instances.size(), 3u);
    EXPECT_EQ(l.scene.meshes.size(), 1u);
    TriangleSoup soup = flatten(l.scene);
    ASSERT_EQ(soup.size(), 3u);
    expect_near(soup.positions[0], {1, 4, 3});
    expect_near(soup.positions[3], {1, 4, 3});
    expect_near(soup.positions[6], {10, 0, -2});
    // The other two vertices of the TRS instance: (0,1,0) -> (-1,0,0) + T; (0,0,1) -> (0,0,1) + T.
    expect_near(soup.positions[1], {0, 2, 3});
    expect_near(soup.positions[2], {1, 2, 4});
    expect_near(world_vertex(l.scene, 2, {0, 0, 1}), {12, 0, 0});
}

TEST(GltfLoader, MirroredNodeKeepsFrontFaceAndNormals)
{
    Gltf g;
    int m = g.mesh(json::array({quad_primitive(g)}));
    g.scene({g.node({{"mesh", m}, {"scale", {-1, 1, 1}}})});
    Loaded l = load(g.write(test::scratch_dir() / "mirror.gltf"));
    EXPECT_LT(glm::determinant(glm::mat3(l.scene.instances[0].object_to_world)), 0.0f);
    TriangleSoup soup = flatten(l.scene);
    ASSERT_EQ(soup.size(), 2u);
    for (std::size_t t = 0; t < 2; ++t) {
        glm::vec3 n = glm::normalize(face_normal(soup, t));
        expect_near(n, {0, 0, 1});
        for (int k = 0; k < 3; ++k)
            EXPECT_GT(glm::dot(n, soup.normals[3 * t + std::size_t(k)]), 0.99f);
        EXPECT_LE(soup.positions[3 * t].x, 0.0f);
    }
}

TEST(GltfLoader, MeshUsedByManyNodesIsLoadedOnce)
{
    Gltf g;
    int m = g.mesh(json::array({quad_primitive(g)}));
    int a = g.node({{"mesh", m}});
    int b = g.node({{"mesh", m}, {"translation", {3, 0, 0}}});
    int c = g.node({{"mesh", m}, {"translation", {0, 3, 0}}});
    int root = g.node({{"children", {b, c}}});
    g.scene({a, root});
    Loaded l = load(g.write(test::scratch_dir() / "instances.gltf"));
    EXPECT_EQ(l.scene.meshes.size(), 1u);
    ASSERT_EQ(l.scene.instances.size(), 3u);
    EXPECT_EQ(l.scene.triangle_count(), 6u);
    for (const Instance& i : l.scene.instances)
        EXPECT_EQ(i.mesh, 0u);
    expect_near(glm::vec3(l.scene.instances[1].object_to_world[3]), {3, 0, 0});
}

// ... and is packed once, as a bottom-level BVH the three nodes place (docs/instancing.md).
TEST(GltfLoader, MeshUsedByManyNodesIsPackedAsInstances)
{
    Gltf g;
    int m = g.mesh(json::array({quad_primitive(g)}));
    int a = g.node({{"mesh", m}});
    int b = g.node({{"mesh", m}, {"translation", {3, 0, 0}}});
    int c = g.node({{"mesh", m}, {"translation", {0, 3, 0}}, {"scale", {2, 2, 2}}});
    g.scene({a, b, c});
    Loaded l = load(g.write(test::scratch_dir() / "packed_instances.gltf"));
    const PackedScene packed = pack_scene(l.scene);
    EXPECT_EQ(packed.instancing.instanced_meshes, 1u);
    EXPECT_EQ(packed.instancing.instances, 3u); // no world BLAS: nothing else is in the scene
    EXPECT_EQ(packed.instancing.blas_triangles, 2u);
    EXPECT_EQ(packed.instancing.instanced_triangles, 6u);
    EXPECT_EQ(packed.triangles.size(), 2u); // one copy, in object space
    ASSERT_EQ(packed.instances.size(), 4u);  // instance 0 is the (empty) world BLAS
    const glm::vec3 translations[] = {{0, 0, 0}, {3, 0, 0}, {0, 3, 0}};
    for (std::size_t i = 1; i < 4; ++i) {
        EXPECT_EQ(packed.instances[i].blas.w, 0u) << "placement " << i;
        for (int row = 0; row < 3; ++row)
            EXPECT_FLOAT_EQ(packed.instances[i].object_to_world[row].w, translations[i - 1][row]) << "placement " << i;
    }
    EXPECT_FLOAT_EQ(packed.instances[3].object_to_world[0].x, 2.0f);
    EXPECT_FLOAT_EQ(packed.instances[3].world_to_object[0].x, 0.5f);
}

TEST(GltfLoader, PrimitivesOfAMeshShareOneMeshWithTriangleMaterials)
{
    Gltf g;
    g.j["materials"] = json::array({{{"name", "a"}}, {{"name", "b"}}});
    json p0 = quad_primitive(g);
    p0["material"] = 1;
    json p1 = quad_primitive(g);
    p1["material"] = 0;
    g.scene({g.node({{"mesh", g.mesh(json::array({p0, p1}))}})});
    Loaded l = load(g.write(test::scratch_dir() / "two-primitives.gltf"));
    ASSERT_EQ(l.scene.meshes.size(), 1u);
    const Mesh& m = l.scene.meshes[0];
    EXPECT_EQ(m.positions.size(), 8u);
    ASSERT_EQ(m.triangles.size(), 4u);
    EXPECT_EQ(m.triangle_materials, (std::vector<std::uint32_t>{1, 1, 0, 0}));
    EXPECT_EQ(m.triangles[2], glm::uvec3(4, 5, 6));
    EXPECT_EQ(l.scene.materials.size(), 2u) << "no default material unless a primitive lacks one";
}

TEST(GltfLoader, DefaultSceneSelection)
{
    fs::path dir = test::scratch_dir();
    Gltf g;
    int m = g.mesh(json::array({quad_primitive(g)}));
    int n0 = g.node({{"mesh", m}});
    int n1 = g.node({{"mesh", m}, {"translation", {5, 0, 0}}});
    g.j["scenes"] = json::array({{{"nodes", {n0}}}, {{"nodes", {n1}}}});
    g.j["scene"] = 1;
    Loaded l = load(g.write(dir / "scene1.gltf"));
    ASSERT_EQ(l.scene.instances.size(), 1u);
    expect_near(glm::vec3(l.scene.instances[0].object_to_world[3]), {5, 0, 0});

    g.j.erase("scene");
    l = load(g.write(dir / "scenes0.gltf"));
    ASSERT_EQ(l.scene.instances.size(), 1u);
    expect_near(glm::vec3(l.scene.instances[0].object_to_world[3]), {0, 0, 0});

    // No scenes: every root node.
    g.j.erase("scenes");
    int child = g.node({{"mesh", m}});
    g.j["nodes"][std::size_t(n0)]["children"] = {child};
    l = load(g.write(dir / "no-scenes.gltf"));
    EXPECT_EQ(l.scene.instances.size(), 3u);
}

// ============================================================================================== normals

TEST(GltfLoader, MissingNormalsGiveFlatNormals)
{
    // A tent: two triangles sharing the edge along Y at x = 0, one sloping each way.
    Gltf g;
    std::vector<glm::vec3> v = {{0, 0, 1}, {0, 1, 1}, {-1, 0, 0}, {1, 0, 0}};
    json p = {{"attributes", {{"POSITION", g.vec3(v)}}}, {"indices", g.indices(std::vector<std::uint16_t>{0, 1, 2, 1, 0, 3})}};
    g.scene({g.node({{"mesh", g.mesh(json::array({p}))}})});
    Loaded l = load(g.write(test::scratch_dir() / "tent.gltf"));
    const Mesh& m = l.scene.meshes[0];
    ASSERT_EQ(m.triangles.size(), 2u);
    EXPECT_EQ(m.positions.size(), 6u) << "flat shading needs its own vertices per triangle";
    for (std::size_t t = 0; t < 2; ++t) {
        glm::uvec3 tri = m.triangles[t];
        glm::vec3 face = glm::normalize(glm::cross(m.positions[tri.y] - m.positions[tri.x], m.positions[tri.z] - m.positions[tri.x]));
        for (int k = 0; k < 3; ++k)
            expect_near(m.normals[tri[k]], face);
    }
    expect_near(m.normals[m.triangles[0].x], glm::normalize(glm::vec3(-1, 0, 1)));
    expect_near(m.normals[m.triangles[1].x], glm::normalize(glm::vec3(1, 0, 1)));
}

TEST(GltfLoader, GivenNormalsAreNormalisedAndBrokenOnesRepaired)
{
    Gltf g;
    std::vector<glm::vec3> n = {{0, 0, 2}, {0, 0, 0}, {0, 0, 0.5f}, {0, 0, 1}};
    json p = {{"attributes", {{"POSITION", g.vec3(quad_positions)}, {"NORMAL", g.vec3(n)}}},
              {"indices", g.indices(std::vector<std::uint8_t>{0, 1, 2, 0, 2, 3})}};
    g.scene({g.node({{"mesh", g.mesh(json::array({p}))}})});
    Loaded l = load(g.write(test::scratch_dir() / "normals.gltf"));
    const Mesh& m = l.scene.meshes[0];
    ASSERT_EQ(m.normals.size(), 4u);
    for (glm::vec3 v : m.normals)
        expect_near(v, {0, 0, 1});
    EXPECT_TRUE(contains(l.warnings, "replacing 1 zero or non-finite normal")) << l.warnings;
}

TEST(GltfLoader, NonFinitePositionsDropTheirTriangles)
{
    Gltf g;
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<glm::vec3> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}, {6, 5, 5}, {inf, 5, 5}};
    json p = {{"attributes", {{"POSITION", g.vec3(v)}, {"NORMAL", g.vec3(std::vector<glm::vec3>(6, {0, 0, 1}))}}}};
    g.scene({g.node({{"mesh", g.mesh(json::array({p}))}})});
    Loaded l = load(g.write(test::scratch_dir() / "infinite.gltf"));
    EXPECT_EQ(l.scene.triangle_count(), 1u);
    EXPECT_TRUE(contains(l.warnings, "skipping 1 triangle with non-finite positions")) << l.warnings;
    for (glm::vec3 q : l.scene.meshes[0].positions)
        EXPECT_TRUE(std::isfinite(q.x + q.y + q.z));
    Bounds b = l.scene.world_bounds();
    expect_near(b.max, {6, 5, 5});
}

// ============================================================================================= accessors

TEST(GltfLoader, InterleavedAttributesWithByteStride)
{
    Gltf g;
    std::vector<float> interleaved;
    for (std::size_t i = 0; i < 4; ++i) {
        for (int k = 0; k < 3; ++k)
            interleaved.push_back(quad_positions[i][k]);
        for (float k : {0.0f, 0.0f, 1.0f})
            interleaved.push_back(k);
        interleaved.push_back(-7.0f); // padding that must not be read
    }
    int bv = g.view(interleaved.data(), interleaved.size() * 4, 28);
    int pos = g.accessor({{"bufferView", bv}, {"componentType", kFloat}, {"count", 4}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}});
    int nrm = g.accessor({{"bufferView", bv}, {"byteOffset", 12}, {"componentType", kFloat}, {"count", 4}, {"type", "VEC3"}});
    json p = {{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}, {"indices", g.indices(std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3})}};
    g.scene({g.node({{"mesh", g.mesh(json::array({p}))}})});
    Loaded l = load(g.write(test::scratch_dir() / "interleaved.gltf"));
    const Mesh& m = l.scene.meshes[0];
    ASSERT_EQ(m.positions.size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) {
        expect_near(m.positions[i], quad_positions[i]);
        expect_near(m.normals[i], {0, 0, 1});
    }
}

TEST(GltfLoader, SparseAccessorsSubstituteValues)
{
    Gltf g;
    std::vector<std::uint16_t> sparse_indices = {1, 3};
    std::vector<glm::vec3> sparse_values = {{2, 0, 0}, {0, 2, 0}};
    int si = g.view(sparse_indices.data(), 4);
    int sv = g.view(sparse_values.data(), sizeof(glm::vec3) * 2);
    json sparse = {{"count", 2}, {"indices", {{"bufferView", si}, {"componentType", kUShort}}}, {"values", {{"bufferView", sv}}}};
    // Dense base plus substitution.
    int base = g.vec3(quad_positions);
    g.j["accessors"][std::size_t(base)]["sparse"] = sparse;
    // No bufferView: zeros plus substitution (3.6.2.3).
    int zeros = g.accessor({{"componentType", kFloat}, {"count", 4}, {"type", "VEC3"}, {"sparse", sparse}, {"min", {0, 0, 0}}, {"max", {2, 2, 0}}});
    json idx = g.indices(std::vector<std::uint8_t>{0, 1, 2, 0, 2, 3});
    json p0 = {{"attributes", {{"POSITION", base}}}, {"indices", idx}};
    json p1 = {{"attributes", {{"POSITION", zeros}}}, {"indices", idx}};
    g.scene({g.node({{"mesh", g.mesh(json::array({p0}))}}), g.node({{"mesh", g.mesh(json::array({p1}))}})});
    Loaded l = load(g.write(test::scratch_dir() / "sparse.gltf"));
    ASSERT_EQ(l.scene.meshes.size(), 2u);
    // Flat normals unweld the vertices: triangle 0 is vertices 0, 1, 2 of the accessor.
    const Mesh& a = l.scene.meshes[0];
    expect_near(a.positions[a.triangles[0].x], {0, 0, 0});
    expect_near(a.positions[a.triangles[0].y], {2, 0, 0});
    expect_near(a.positions[a.triangles[0].z], {1, 1, 0});
    expect_near(a.positions[a.triangles[1].z], {0, 2, 0});
    const Mesh& b = l.scene.meshes[1];
    expect_near(b.positions[b.triangles[0].x], {0, 0, 0});
    expect_near(b.positions[b.triangles[0].y], {2, 0, 0});
    expect_near(b.positions[b.triangles[0].z], {0, 0, 0});
    expect_near(b.positions[b.triangles[1].z], {0, 2, 0});
}

TEST(GltfLoader, ExternalBinAndGlbAndMagicBytes)
{
    fs::path dir = test::scratch_dir();
    Gltf g = quad_file();
    EXPECT_EQ(load(g.write_external(dir / "external.gltf")).scene.triangle_count(), 2u);
    EXPECT_TRUE(fs::exists(dir / "external.bin"));
    EXPECT_EQ(load(g.write_glb(dir / "binary.glb")).scene.triangle_count(), 2u);
    // The magic bytes decide, not the name.
    EXPECT_EQ(load(g.write_glb(dir / "binary-named.gltf")).scene.triangle_count(), 2u);
    EXPECT_EQ(load(g.write(dir / "json-named.glb")).scene.triangle_count(), 2u);
}

TEST(GltfLoader, ImagesAreNotDecoded)
{
    Gltf g = quad_file();
    g.j["images"] = json::array({{{"uri", "missing.png"}}, {{"uri", "data:image/png;base64,AAAA"}}});
    g.j["textures"] = json::array({{{"source", 0}}, {{"source", 1}}});
    g.j["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 1}}}}}}});
    g.j["meshes"][0]["primitives"][0]["material"] = 0;
    Loaded l = load(g.write(test::scratch_dir() / "images.gltf"));
    EXPECT_EQ(l.scene.triangle_count(), 2u);
}

// ============================================================================================ materials

TEST(GltfLoader, MaterialFactorsAndExtensions)
{
    Gltf g;
    g.j["extensionsUsed"] = {"KHR_materials_emissive_strength", "KHR_materials_specular", "KHR_materials_ior",
                             "KHR_materials_transmission", "KHR_materials_volume"};
    g.j["materials"] = json::array({
        {{"name", "everything"},
         {"pbrMetallicRoughness", {{"baseColorFactor", {0.1, 0.2, 0.3, 0.4}}, {"metallicFactor", 0.25}, {"roughnessFactor", 0.6}}},
         {"emissiveFactor", {0.5, 0.25, 1.0}},
         {"doubleSided", true},
         {"extensions",
          {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4.0}}},
           {"KHR_materials_specular", {{"specularFactor", 0.7}, {"specularColorFactor", {0.9, 0.8, 0.7}}}},
           {"KHR_materials_ior", {{"ior", 1.33}}},
           {"KHR_materials_transmission", {{"transmissionFactor", 0.8}}},
           {"KHR_materials_volume", {{"thicknessFactor", 0.1}}}}}},
        json::object(),
    });
    json p0 = quad_primitive(g);
    p0["material"] = 0;
    json p1 = quad_primitive(g);
    p1["material"] = 1;
    json p2 = quad_primitive(g); // no material: the default one
    int m0 = g.mesh(json::array({p0, p1, p2}));
    int m1 = g.mesh(json::array({quad_primitive(g)})); // no material again: the same default
    g.scene({g.node({{"mesh", m0}}), g.node({{"mesh", m1}})});
    Loaded l = load(g.write(test::scratch_dir() / "materials.gltf"));
    EXPECT_TRUE(l.warnings.empty()) << l.warnings;
    ASSERT_EQ(l.scene.materials.size(), 3u);
    const Material& e = l.scene.materials[0];
    EXPECT_EQ(e.name, "everything");
    expect_near(e.base_color, {0.1f, 0.2f, 0.3f});
    EXPECT_FLOAT_EQ(e.alpha, 0.4f);
    EXPECT_FLOAT_EQ(e.metallic, 0.25f);
    EXPECT_FLOAT_EQ(e.roughness, 0.6f);
    expect_near(e.emission, {2.0f, 1.0f, 4.0f});
    EXPECT_FLOAT_EQ(e.specular, 0.7f);
    expect_near(e.specular_color, {0.9f, 0.8f, 0.7f});
    EXPECT_FLOAT_EQ(e.ior, 1.33f);
    EXPECT_FLOAT_EQ(e.transmission, 0.8f);
    EXPECT_TRUE(e.double_sided);
    // materials[1] is {} and the appended default: both carry every glTF default (3.9.6).
    for (std::size_t i : {1u, 2u}) {
        const Material& d = l.scene.materials[i];
        expect_near(d.base_color, {1, 1, 1});
        EXPECT_FLOAT_EQ(d.alpha, 1.0f);
        EXPECT_FLOAT_EQ(d.metallic, 1.0f);
        EXPECT_FLOAT_EQ(d.roughness, 1.0f);
        EXPECT_FLOAT_EQ(d.specular, 1.0f);
        EXPECT_FLOAT_EQ(d.ior, 1.5f);
        EXPECT_FLOAT_EQ(d.transmission, 0.0f);
        expect_near(d.emission, {0, 0, 0});
        EXPECT_FALSE(d.double_sided);
    }
    EXPECT_EQ(l.scene.meshes[0].triangle_materials, (std::vector<std::uint32_t>{0, 0, 1, 1, 2, 2}));
    EXPECT_EQ(l.scene.meshes[1].triangle_materials, (std::vector<std::uint32_t>{2, 2}));
}

TEST(GltfLoader, UnknownOptionalExtensionsWarnOnceEach)
{
    Gltf g = quad_file();
    g.j["extensionsUsed"] = {"KHR_materials_iridescence", "KHR_materials_sheen", "KHR_lights_punctual"};
    Loaded l = load(g.write(test::scratch_dir() / "extensions.gltf"));
    EXPECT_EQ(line_count(l.warnings), 2u) << l.warnings;
    EXPECT_TRUE(contains(l.warnings, "KHR_materials_iridescence")) << l.warnings;
    EXPECT_TRUE(contains(l.warnings, "KHR_materials_sheen")) << l.warnings;
    EXPECT_FALSE(contains(l.warnings, "KHR_lights_punctual")) << l.warnings;
}

// ====================================================================================== cameras, lights

TEST(GltfLoader, FirstPerspectiveCameraInTraversalOrder)
{
    const float s45 = std::sqrt(0.5f);
    Gltf g = quad_file();
    g.j["cameras"] = json::array({
        {{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 10}}}},
        {{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"aspectRatio", 1.5}, {"znear", 0.1}}}},
        {{"type", "perspective"}, {"perspective", {{"yfov", 0.9}, {"znear", 0.1}}}},
    });
    int ortho = g.node({{"camera", 0}});
    // 90 degrees about Y: the camera's -Z looks along world -X; the scale must not leak into the axes.
    int persp = g.node({{"camera", 1}, {"translation", {1, 2, 3}}, {"rotation", {0, s45, 0, s45}}, {"scale", {2, 2, 2}}});
    int parent = g.node({{"children", {persp}}, {"translation", {0, 0, 10}}});
    int later = g.node({{"camera", 2}});
    g.scene({0, ortho, parent, later});
    Loaded l = load(g.write(test::scratch_dir() / "cameras.gltf"));
    ASSERT_TRUE(l.scene.camera.has_value());
    const Camera& c = *l.scene.camera;
    EXPECT_FLOAT_EQ(c.yfov, 0.5f);
    ASSERT_TRUE(c.aspect.has_value());
    EXPECT_FLOAT_EQ(*c.aspect, 1.5f);
    expect_near(glm::vec3(c.camera_to_world[3]), {1, 2, 13});
    expect_near(-glm::vec3(c.camera_to_world[2]), {-1, 0, 0});
    expect_near(glm::vec3(c.camera_to_world[1]), {0, 1, 0});
    expect_near(glm::vec3(c.camera_to_world[0]), {0, 0, -1});
    EXPECT_TRUE(contains(l.warnings, "cameras[0]")) << l.warnings;
    EXPECT_TRUE(contains(l.warnings, "orthographic")) << l.warnings;
    EXPECT_EQ(line_count(l.warnings), 1u) << l.warnings;

    // Without aspectRatio the image decides.
    g.scene({0, later});
    l = load(g.write(test::scratch_dir() / "camera-no-aspect.gltf"));
    ASSERT_TRUE(l.scene.camera.has_value());
    EXPECT_FLOAT_EQ(l.scene.camera->yfov, 0.9f);
    EXPECT_FALSE(l.scene.camera->aspect.has_value());
}

TEST(GltfLoader, PunctualLights)
{
    const float s45 = std::sqrt(0.5f);
    Gltf g = quad_file();
    g.j["extensionsUsed"] = {"KHR_lights_punctual"};
    g.j["extensions"]["KHR_lights_punctual"]["lights"] = json::array({
        {{"type", "point"}, {"color", {1.0, 0.5, 0.25}}, {"intensity", 10.0}, {"range", 5.0}},
        {{"type", "spot"}, {"spot", json::object()}},
        {{"type", "directional"}, {"intensity", 3.0}, {"spot", {{"innerConeAngle", 0.1}}}},
        {{"type", "spot"}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.4}}}},
    });
    auto light = [](int i) { return json{{"KHR_lights_punctual", {{"light", i}}}}; };
    int point = g.node({{"translation", {1, 2, 3}}, {"extensions", light(0)}});
    int point_parent = g.node({{"translation", {10, 0, 0}}, {"children", {point}}});
    int spot = g.node({{"translation", {0, 4, 0}}, {"extensions", light(1)}});
    // -90 degrees about X turns local -Z into world -Y; the scale must not change the direction's length.
    int sun = g.node({{"rotation", {-s45, 0, 0, s45}}, {"scale", {3, 3, 3}}, {"extensions", light(2)}});
    int spot2 = g.node({{"extensions", light(3)}});
    g.scene({0, point_parent, spot, sun, spot2});
    Loaded l = load(g.write(test::scratch_dir() / "lights.gltf"));
    EXPECT_TRUE(l.warnings.empty()) << l.warnings;
    ASSERT_EQ(l.scene.lights.size(), 4u);
    const Light& p = l.scene.lights[0];
    EXPECT_EQ(p.kind, Light::Kind::point);
    expect_near(p.position, {11, 2, 3});
    expect_near(p.color, {1.0f, 0.5f, 0.25f});
    EXPECT_FLOAT_EQ(p.intensity, 10.0f);
    EXPECT_FLOAT_EQ(p.range, 5.0f);
    const Light& s = l.scene.lights[1];
    EXPECT_EQ(s.kind, Light::Kind::spot);
    expect_near(s.position, {0, 4, 0});
    expect_near(s.direction, {0, 0, -1});
    expect_near(s.color, {1, 1, 1});
    EXPECT_FLOAT_EQ(s.intensity, 1.0f);
    EXPECT_FLOAT_EQ(s.range, 0.0f);
    EXPECT_FLOAT_EQ(s.inner_cone, 0.0f);
    EXPECT_NEAR(s.outer_cone, glm::pi<float>() / 4.0f, 1e-6f);
    const Light& d = l.scene.lights[2];
    EXPECT_EQ(d.kind, Light::Kind::directional);
    expect_near(d.direction, {0, -1, 0});
    EXPECT_FLOAT_EQ(d.intensity, 3.0f);
    const Light& s2 = l.scene.lights[3];
    EXPECT_FLOAT_EQ(s2.inner_cone, 0.2f);
    EXPECT_FLOAT_EQ(s2.outer_cone, 0.4f);
}

// =============================================================================================== errors

TEST(GltfLoaderErrors, MissingFileAndDirectory)
{
    fs::path dir = test::scratch_dir();
    expect_error(dir / "nothing-here.gltf", {"no such file"});
    expect_error(dir, {"is a directory"});
}

TEST(GltfLoaderErrors, TruncatedGlb)
{
    fs::path dir = test::scratch_dir();
    fs::path whole = quad_file().write_glb(dir / "whole.glb");
    std::string bytes = read_bytes(whole);
    for (std::size_t keep : {bytes.size() - 8, bytes.size() / 2, std::size_t(30), std::size_t(10)}) {
        SCOPED_TRACE(keep);
        fs::path cut = dir / ("cut" + std::to_string(keep) + ".glb");
        write_bytes(cut, bytes.substr(0, keep));
        expect_error(cut, {"truncated binary glTF", "the file has " + std::to_string(keep)});
    }
}

TEST(GltfLoaderErrors, ParseErrorIsOneLine)
{
    fs::path path = test::scratch_dir() / "broken.gltf";
    write_bytes(path, "{ \"asset\": { \"version\": \"2.0\" }, \"nodes\": [ \n\n oops ] }");
    expect_error(path, {});
    write_bytes(path, "");
    expect_error(path, {"empty"});
}

TEST(GltfLoaderErrors, DataUriErrorsStayShort)
{
    Gltf g = quad_file();
    json d = g.document_with_uri("data:application/octet-stream;base64," + base64(g.bin));
    d["buffers"][0]["byteLength"] = g.bin.size() + 100; // more than the URI holds
    fs::path path = test::scratch_dir() / "short-uri.gltf";
    write_bytes(path, d.dump());
    expect_error(path, {"..."});
    EXPECT_LT(error_of(path).size(), 400u);
}

TEST(GltfLoaderErrors, SparseIndexOutOfRange)
{
    Gltf g = quad_file();
    std::vector<std::uint8_t> idx = {9};
    std::vector<glm::vec3> val = {{1, 1, 1}};
    int si = g.view(idx.data(), 1);
    int sv = g.view(val.data(), 12);
    g.j["accessors"][0]["sparse"] = {{"count", 1}, {"indices", {{"bufferView", si}, {"componentType", kUByte}}}, {"values", {{"bufferView", sv}}}};
    expect_error(g.write(test::scratch_dir() / "sparse-range.gltf"), {"accessors[0].sparse.indices", "index 9 out of range for 4 elements"});
}

TEST(GltfLoaderErrors, VertexIndexOutOfRange)
{
    Gltf g;
    json p = {{"attributes", {{"POSITION", g.vec3(quad_positions)}}}, {"indices", g.indices(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 812})}};
    g.scene({g.node({{"mesh", g.mesh(json::array({p}))}})});
    expect_error(g.write(test::scratch_dir() / "bad-index.gltf"),
                 {"meshes[0].primitives[0]", "accessors[1]", "index 812 out of range for 4 vertices"});
}

TEST(GltfLoaderErrors, AccessorIndexOutOfRange)
{
    fs::path dir = test::scratch_dir();
    Gltf g = quad_file();
    g.j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 42;
    expect_error(g.write(dir / "bad-accessor.gltf"), {"meshes[0].primitives[0].attributes.NORMAL", "index 42 out of range", "accessors"});

    Gltf h = quad_file();
    h.j["meshes"][0]["primitives"][0]["material"] = 3;
    expect_error(h.write(dir / "bad-material.gltf"), {"meshes[0].primitives[0].material", "index 3 out of range"});

    Gltf k = quad_file();
    k.j["nodes"][0]["children"] = {7};
    expect_error(k.write(dir / "bad-child.gltf"), {"nodes[0].children[0]", "index 7 out of range"});
}

TEST(GltfLoaderErrors, AccessorPastTheEndOfItsBufferView)
{
    Gltf g = quad_file();
    g.j["accessors"][0]["count"] = 5;
    expect_error(g.write(test::scratch_dir() / "past-view.gltf"), {"accessors[0]", "read past the end of bufferViews[0]"});
    Gltf h = quad_file();
    h.j["accessors"][0]["byteOffset"] = 4;
    expect_error(h.write(test::scratch_dir() / "offset-past-view.gltf"), {"accessors[0]", "read past the end of bufferViews[0]"});
}

TEST(GltfLoaderErrors, BufferViewPastTheEndOfItsBuffer)
{
    Gltf g = quad_file();
    g.j["bufferViews"][2]["byteLength"] = 400;
    expect_error(g.write(test::scratch_dir() / "past-buffer.gltf"), {"bufferViews[2]", "past the end of buffers[0]"});
}

TEST(GltfLoaderErrors, UnsupportedRequiredExtension)
{
    Gltf g = quad_file();
    g.j["extensionsUsed"] = {"KHR_draco_mesh_compression", "KHR_materials_ior"};
    g.j["extensionsRequired"] = {"KHR_materials_ior", "KHR_draco_mesh_compression"};
    expect_error(g.write(test::scratch_dir() / "draco.gltf"), {"extensionsRequired", "KHR_draco_mesh_compression", "not supported"});
}

TEST(GltfLoaderErrors, UnsupportedComponentTypes)
{
    fs::path dir = test::scratch_dir();
    Gltf g = quad_file();
    g.j["accessors"][0]["componentType"] = kUShort;
    expect_error(g.write(dir / "short-positions.gltf"), {"POSITION must be float VEC3", "unsigned short"});
    Gltf h = quad_file();
    h.j["accessors"][2]["componentType"] = kFloat;
    expect_error(h.write(dir / "float-indices.gltf"), {"meshes[0].primitives[0].indices", "float"});
    Gltf k = quad_file();
    k.j["accessors"][0]["type"] = "VEC2";
    expect_error(k.write(dir / "vec2-positions.gltf"), {"VEC2"});
}

TEST(GltfLoaderErrors, NoTriangles)
{
    Gltf g;
    json lines = {{"attributes", {{"POSITION", g.vec3(quad_positions)}}}, {"mode", 1}};
    g.scene({g.node({{"mesh", g.mesh(json::array({lines}))}})});
    expect_error(g.write(test::scratch_dir() / "lines-only.gltf"), {"no triangles"});
    Gltf empty;
    empty.scene({empty.node(json::object())});
    expect_error(empty.write(test::scratch_dir() / "empty.gltf"), {"no triangles"});
}

TEST(GltfLoaderErrors, NodeCycle)
{
    Gltf g = quad_file();
    int a = g.node({{"children", {2}}});
    g.node({{"children", {a}}});
    g.scene({0, a});
    expect_error(g.write(test::scratch_dir() / "cycle.gltf"), {"cycle"});
}

TEST(GltfLoaderErrors, MissingExternalBuffer)
{
    fs::path dir = test::scratch_dir();
    fs::path path = quad_file().write_external(dir / "lost.gltf");
    fs::remove(dir / "lost.bin");
    expect_error(path, {"lost.bin"});
}

// ====================================================================================== scene defaults

Scene box_scene(glm::vec3 lo, glm::vec3 hi)
{
    Scene s;
    Mesh m;
    for (int i = 0; i < 8; ++i) {
        m.positions.emplace_back(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
        m.normals.emplace_back(0, 0, 1);
    }
    m.triangles = {{0, 1, 3}, {4, 7, 5}};
    m.triangle_materials = {0, 0};
    s.meshes.push_back(m);
    s.instances.push_back({0, glm::mat4(1.0f)});
    s.materials.push_back(Material{});
    return s;
}

TEST(SceneDefaults, DefaultCameraFramesTheBounds)
{
    for (auto [lo, hi] : {std::pair{glm::vec3(-1, 0, -3), glm::vec3(4, 2, 1)}, std::pair{glm::vec3(0, 0, 0), glm::vec3(0.01f, 10, 0.01f)},
                          std::pair{glm::vec3(-100, -1, -1), glm::vec3(100, 1, 1)}}) {
        Scene s = box_scene(lo, hi);
        std::ostringstream notes;
        complete_scene(s, notes);
        ASSERT_TRUE(s.camera.has_value());
        EXPECT_NEAR(s.camera->yfov, glm::radians(45.0f), 1e-6f);
        glm::mat4 world_to_camera = glm::inverse(s.camera->camera_to_world);
        float t = std::tan(0.5f * s.camera->yfov);
        Bounds b = s.world_bounds();
        for (int i = 0; i < 8; ++i) {
            glm::vec3 corner(i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y, i & 4 ? b.max.z : b.min.z);
            glm::vec3 c = glm::vec3(world_to_camera * glm::vec4(corner, 1.0f));
            ASSERT_LT(c.z, 0.0f) << "corner behind the camera";
            EXPECT_LE(std::abs(c.x / -c.z), t) << "corner " << i << " outside horizontally (aspect 1)";
            EXPECT_LE(std::abs(c.y / -c.z), t) << "corner " << i << " outside vertically";
        }
        // Looking from +Z, slightly above, at the centre.
        glm::vec3 eye(s.camera->camera_to_world[3]);
        EXPECT_GT(eye.z, b.center().z);
        EXPECT_GT(eye.y, b.center().y);
        glm::vec3 forward = -glm::vec3(s.camera->camera_to_world[2]);
        EXPECT_NEAR(glm::dot(glm::normalize(b.center() - eye), forward), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(glm::vec3(s.camera->camera_to_world[0]), glm::vec3(1, 0, 0)), 1.0f, 1e-5f);
    }
}

TEST(SceneDefaults, HeadlightWithoutEmitters)
{
    Scene s = box_scene({-1, -1, -1}, {1, 1, 1});
    Camera c;
    c.camera_to_world[3] = glm::vec4(0, 0, 10, 1);
    s.camera = c;
    std::ostringstream notes;
    complete_scene(s, notes);
    ASSERT_EQ(s.lights.size(), 1u);
    const Light& l = s.lights[0];
    EXPECT_EQ(l.kind, Light::Kind::point);
    expect_near(l.position, {0, 0, 10});
    expect_near(l.color * l.intensity, glm::vec3(100.0f), 1e-3f);
    EXPECT_EQ(line_count(notes.str()), 1u) << notes.str();
    EXPECT_TRUE(contains(notes.str(), "no punctual light")) << notes.str();
    // Already complete: nothing more is added or said.
    std::ostringstream again;
    complete_scene(s, again);
    EXPECT_EQ(s.lights.size(), 1u);
    EXPECT_TRUE(again.str().empty());
}

TEST(SceneDefaults, PointLightStandsInForEmitters)
{
    Scene s = box_scene({-2, 0, -2}, {2, 2, 2});
    // A 1 x 1 emitter at y = 2 facing down (-Y), radiance (2, 3, 4), as a second mesh.
    Mesh e;
    e.positions = {{0, 2, 0}, {1, 2, 0}, {1, 2, 1}, {0, 2, 1}};
    e.normals.assign(4, {0, -1, 0});
    e.triangles = {{0, 1, 2}, {0, 2, 3}};
    e.triangle_materials = {1, 1};
    s.meshes.push_back(e);
    s.instances.push_back({1, glm::mat4(1.0f)});
    Material m;
    m.emission = {2, 3, 4};
    s.materials.push_back(m);
    Camera c;
    s.camera = c;
    std::ostringstream notes;
    complete_scene(s, notes);
    ASSERT_EQ(s.lights.size(), 1u);
    const Light& l = s.lights[0];
    float diagonal = glm::length(glm::vec3(4, 2, 4));
    expect_near(l.position, glm::vec3(0.5f, 2.0f - 0.01f * diagonal, 0.5f));
    expect_near(l.color * l.intensity, {2, 3, 4}, 1e-5f);
    EXPECT_EQ(line_count(notes.str()), 1u) << notes.str();
    EXPECT_TRUE(contains(notes.str(), "no punctual light")) << notes.str();
}

// ============================================================================================ materials

TEST(MaterialMapping, PhongTermsFromPbr)
{
    Material diffuse;
    diffuse.base_color = {0.8f, 0.5f, 0.2f};
    diffuse.metallic = 0.0f;
    diffuse.roughness = 1.0f;
    diffuse.specular = 0.0f;
    gpu::Material d = to_gpu_material(diffuse);
    expect_near(glm::vec3(d.diffuse), {0.8f, 0.5f, 0.2f});
    expect_near(glm::vec3(d.specular), {0, 0, 0});
    EXPECT_FLOAT_EQ(d.diffuse.w, 1.0f);
    expect_near(glm::vec3(d.ambient), ambient_fraction * glm::vec3(0.8f, 0.5f, 0.2f));
    expect_near(glm::vec3(d.emission), {0, 0, 0});
    EXPECT_EQ(d.flags.x & gpu::RS_MATERIAL_DOUBLE_SIDED, 0u);

    Material mirror;
    mirror.base_color = {1, 1, 1};
    mirror.metallic = 1.0f;
    mirror.roughness = 0.0f;
    gpu::Material m = to_gpu_material(mirror);
    expect_near(glm::vec3(m.diffuse), {0, 0, 0});
    expect_near(glm::vec3(m.specular), {1, 1, 1});
    EXPECT_FLOAT_EQ(m.diffuse.w, max_phong_exponent);

    Material plastic; // glTF's dielectric: F0 = 0.04 at ior 1.5
    plastic.base_color = {0.5f, 0.5f, 0.5f};
    plastic.metallic = 0.0f;
    plastic.roughness = 0.5f;
    gpu::Material p = to_gpu_material(plastic);
    expect_near(glm::vec3(p.specular), glm::vec3(0.04f));
    expect_near(glm::vec3(p.diffuse), glm::vec3(0.5f * 0.96f));
    EXPECT_NEAR(p.diffuse.w, 30.0f, 1e-3f); // alpha = 0.25: 2 / 0.0625 - 2

    Material glass;
    glass.metallic = 0.0f;
    glass.roughness = 0.0f;
    glass.transmission = 1.0f;
    glass.ior = 1.5f;
    gpu::Material g = to_gpu_material(glass);
    expect_near(glm::vec3(g.diffuse), {0, 0, 0});
    expect_near(glm::vec3(g.specular), glm::vec3(0.04f));

    Material colored; // KHR_materials_specular tints and scales only the dielectric layer
    colored.metallic = 0.0f;
    colored.specular = 0.5f;
    colored.specular_color = {1.0f, 0.5f, 0.0f};
    expect_near(glm::vec3(to_gpu_material(colored).specular), {0.02f, 0.01f, 0.0f});
    colored.metallic = 1.0f;
    colored.base_color = {0.9f, 0.6f, 0.3f};
    expect_near(glm::vec3(to_gpu_material(colored).specular), {0.9f, 0.6f, 0.3f});

    Material emitter;
    emitter.base_color = {0, 0, 0};
    emitter.emission = {18.387f, 13.9873f, 6.75357f};
    emitter.double_sided = true;
    gpu::Material e = to_gpu_material(emitter);
    expect_near(glm::vec3(e.emission), {18.387f, 13.9873f, 6.75357f});
    EXPECT_EQ(e.flags.x & gpu::RS_MATERIAL_DOUBLE_SIDED, gpu::RS_MATERIAL_DOUBLE_SIDED);

    EXPECT_FLOAT_EQ(phong_exponent(1.0f), min_phong_exponent);
    EXPECT_FLOAT_EQ(phong_exponent(0.0f), max_phong_exponent);
    EXPECT_NEAR(phong_exponent(0.3f), 2.0f / std::pow(0.3f, 4.0f) - 2.0f, 1e-2f);
    for (float r = 0.0f; r < 1.0f; r += 0.05f)
        EXPECT_GE(phong_exponent(r), phong_exponent(r + 0.05f)) << r;
}

// =========================================================================================== real files

TEST(GltfRealFiles, AssimpModelsMatchTheirJson)
{
    std::optional<fs::path> dir = test::assimp_gltf_dir();
    if (!dir)
        GTEST_SKIP() << "assimp-testmodels not installed";
    const char* files[] = {
        "BoxTextured-glTF/BoxTextured.gltf",
        "BoxTextured-glTF-Binary/BoxTextured.glb",
        "BoxTextured-glTF-Embedded/BoxTextured.gltf",
        "BoxTextured-glTF-pbrSpecularGlossiness/BoxTextured.gltf",
        "BoxTexcoords-glTF/boxTexcoords.gltf",
        "BoxBadNormals-glTF-Binary/BoxBadNormals.glb",
        "2CylinderEngine-glTF-Binary/2CylinderEngine.glb",
        "ClearCoat-glTF/ClearCoatTest.gltf",
        "glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf",
        "simple_skin/simple_skin.gltf",
        "textureTransform/TextureTransformTest.gltf",
        "cameras/Cameras.gltf",
    };
    std::size_t checked = 0;
    for (const char* name : files) {
        fs::path path = *dir / name;
        if (!fs::exists(path))
            continue;
        SCOPED_TRACE(name);
        Loaded l = load(path);
        Counts expected = reference_counts(path);
        EXPECT_EQ(l.scene.triangle_count(), expected.triangles);
        EXPECT_EQ(l.scene.instances.size(), expected.instances);
        for (const Mesh& m : l.scene.meshes) {
            EXPECT_EQ(m.normals.size(), m.positions.size());
            EXPECT_EQ(m.triangle_materials.size(), m.triangles.size());
            for (glm::uvec3 t : m.triangles)
                for (int k = 0; k < 3; ++k)
                    ASSERT_LT(t[k], m.positions.size());
            for (std::uint32_t mat : m.triangle_materials)
                ASSERT_LT(mat, l.scene.materials.size());
        }
        ++checked;
    }
    EXPECT_GT(checked, 0u);
}

TEST(GltfRealFiles, AssimpEngineSharesMeshesBetweenNodes)
{
    std::optional<fs::path> dir = test::assimp_gltf_dir();
    if (!dir || !fs::exists(*dir / "2CylinderEngine-glTF-Binary/2CylinderEngine.glb"))
        GTEST_SKIP() << "assimp-testmodels not installed";
    fs::path path = *dir / "2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
    Loaded l = load(path);
    json d = read_document(path);
    std::set<std::size_t> used;
    for (const json& n : d["nodes"])
        if (n.contains("mesh"))
            used.insert(n["mesh"].get<std::size_t>());
    EXPECT_EQ(l.scene.meshes.size(), used.size());
    EXPECT_GT(l.scene.instances.size(), l.scene.meshes.size());
    ASSERT_TRUE(l.scene.camera.has_value());
}

TEST(GltfRealFiles, AssimpCamerasFile)
{
    std::optional<fs::path> dir = test::assimp_gltf_dir();
    if (!dir || !fs::exists(*dir / "cameras/Cameras.gltf"))
        GTEST_SKIP() << "assimp-testmodels not installed";
    Loaded l = load(*dir / "cameras/Cameras.gltf");
    ASSERT_TRUE(l.scene.camera.has_value());
    EXPECT_FLOAT_EQ(l.scene.camera->yfov, 0.7f);
    expect_near(glm::vec3(l.scene.camera->camera_to_world[3]), {0.5f, 0.5f, 3.0f});
    EXPECT_TRUE(contains(l.warnings, "orthographic")) << l.warnings;
    // The square has no normals: flat ones, facing the camera at +Z once rotated by the node.
    TriangleSoup soup = flatten(l.scene);
    ASSERT_EQ(soup.size(), 2u);
    for (std::size_t t = 0; t < 2; ++t)
        EXPECT_GT(glm::dot(glm::normalize(face_normal(soup, t)), soup.normals[3 * t]), 0.999f);
}

TEST(GltfRealFiles, AssimpPrimitiveModes)
{
    std::optional<fs::path> dir = test::assimp_gltf_dir();
    if (!dir || !fs::exists(*dir / "glTF-Asset-Generator/Mesh_PrimitiveMode"))
        GTEST_SKIP() << "assimp-testmodels not installed";
    // Each file draws the same unit square facing +Z with another topology (see its README): 00-03 and
    // 07-10 points and lines, 04/11 strips, 05/12 fans, 06/13-15 triangle lists with u32, u8, u16 indices.
    for (int i = 0; i <= 15; ++i) {
        std::string name = "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_" + std::string(i < 10 ? "0" : "") +
                           std::to_string(i) + ".gltf";
        SCOPED_TRACE(name);
        fs::path path = *dir / name;
        bool lines = i <= 3 || (i >= 7 && i <= 10);
        if (lines) {
            expect_error(path, {"no triangles"});
            continue;
        }
        Loaded l = load(path);
        TriangleSoup soup = flatten(l.scene);
        ASSERT_EQ(soup.size(), 2u);
        float area = 0.0f;
        for (std::size_t t = 0; t < soup.size(); ++t) {
            glm::vec3 n = face_normal(soup, t);
            EXPECT_GT(n.z, 0.0f) << "triangle " << t << " faces away";
            area += 0.5f * glm::length(n);
        }
        EXPECT_NEAR(area, 1.0f, 1e-5f);
    }
}

TEST(GltfRealFiles, AssimpBrokenFilesGiveClearErrors)
{
    std::optional<fs::path> dir = test::assimp_gltf_dir();
    if (!dir || !fs::exists(*dir / "IndexOutOfRange"))
        GTEST_SKIP() << "assimp-testmodels not installed";
    expect_error(*dir / "IndexOutOfRange/IndexOutOfRange.gltf", {"out of range for 24 vertices"});
    expect_error(*dir / "IndexOutOfRange/AllIndicesOutOfRange.gltf", {"out of range for 24 vertices"});
    expect_error(*dir / "RecursiveNodes/RecursiveNodes.gltf", {"cycle"});
    expect_error(*dir / "draco/2CylinderEngine.gltf", {"KHR_draco_mesh_compression"});
    expect_error(*dir / "MissingBin/BoxTextured.gltf", {});
    expect_error(*dir / "TestNoRootNode/SceneWithoutNodes.gltf", {"no triangles"});
    expect_error(*dir / "TestNoRootNode/NoScene.gltf", {});
}

TEST(GltfRealFiles, AssimpBoxWithInfinites)
{
    std::optional<fs::path> dir = test::assimp_gltf_dir();
    fs::path path = dir ? *dir / "BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb" : fs::path();
    if (!dir || !fs::exists(path))
        GTEST_SKIP() << "assimp-testmodels not installed";
    std::string message = error_of(path);
    if (!message.empty()) {
        // Every triangle touches an infinite position: nothing is left.
        EXPECT_TRUE(contains(message, "no triangles")) << message;
        return;
    }
    Loaded l = load(path);
    EXPECT_TRUE(contains(l.warnings, "non-finite")) << l.warnings;
    Bounds b = l.scene.world_bounds();
    EXPECT_TRUE(std::isfinite(b.min.x + b.min.y + b.min.z + b.max.x + b.max.y + b.max.z));
}

// ======================================================================================= project scenes

TEST(GltfRealFiles, SharedCornellScene)
{
    std::optional<fs::path> shared = test::shared_dir();
    if (!shared)
        GTEST_SKIP() << "../shared is absent";
    fs::path path = *shared / "scenes/cornell/cornell.gltf";
    Loaded l = load(path);
    EXPECT_TRUE(l.warnings.empty()) << l.warnings;
    EXPECT_EQ(l.scene.triangle_count(), reference_counts(path).triangles);
    ASSERT_TRUE(l.scene.camera.has_value());
    EXPECT_NEAR(l.scene.camera->yfov, 0.6860488f, 1e-6f);
    ASSERT_TRUE(l.scene.camera->aspect.has_value());
    EXPECT_FLOAT_EQ(*l.scene.camera->aspect, 1.0f);
    expect_near(glm::vec3(l.scene.camera->camera_to_world[3]), {2.78f, 2.73f, -8.0f});
    expect_near(-glm::vec3(l.scene.camera->camera_to_world[2]), {0, 0, 1}); // looking into the box
    EXPECT_TRUE(l.scene.lights.empty());
    const Material* light = nullptr;
    for (const Material& m : l.scene.materials)
        if (m.name == "light")
            light = &m;
    ASSERT_NE(light, nullptr);
    EXPECT_NEAR(light->emission.r, 18.387f, 1e-3f);
    EXPECT_NEAR(light->emission.g, 13.9873f, 1e-3f);
    EXPECT_NEAR(light->emission.b, 6.75357f, 1e-3f);
    EXPECT_FLOAT_EQ(light->specular, 0.0f);
    EXPECT_FALSE(light->double_sided);

    std::ostringstream notes;
    complete_scene(l.scene, notes);
    ASSERT_EQ(l.scene.lights.size(), 1u);
    EXPECT_EQ(line_count(notes.str()), 1u) << notes.str();
    EXPECT_TRUE(contains(notes.str(), "no punctual light")) << notes.str();
    // Just below the 1.30 x 1.05 ceiling light, as bright on axis as the quad.
    const Light& p = l.scene.lights[0];
    Bounds b = l.scene.world_bounds();
    EXPECT_LT(p.position.y, b.max.y);
    EXPECT_GT(p.position.y, b.max.y - 0.1f);
    EXPECT_NEAR(p.intensity, 18.387f * 1.30f * 1.05f, 0.05f);
    std::ostringstream again;
    complete_scene(l.scene, again);
    EXPECT_EQ(l.scene.lights.size(), 1u);
    EXPECT_TRUE(again.str().empty()) << again.str();
}

TEST(GltfRealFiles, SharedScenesLoad)
{
    std::optional<fs::path> shared = test::shared_dir();
    if (!shared)
        GTEST_SKIP() << "../shared is absent";
    for (const char* name : {"cornell", "mirror-glass", "glossy", "furnace"}) {
        SCOPED_TRACE(name);
        fs::path path = *shared / "scenes" / name / (std::string(name) + ".gltf");
        if (!fs::exists(path))
            continue;
        Loaded l = load(path);
        EXPECT_TRUE(l.warnings.empty()) << l.warnings;
        Counts expected = reference_counts(path);
        EXPECT_EQ(l.scene.triangle_count(), expected.triangles);
        EXPECT_EQ(l.scene.instances.size(), expected.instances);
        EXPECT_TRUE(l.scene.camera.has_value());
        bool emits = false;
        for (const Material& m : l.scene.materials)
            emits |= glm::length(m.emission) > 0.0f;
        EXPECT_TRUE(emits);
        // Vertex normals are given and unit: nothing was unwelded.
        for (const Mesh& m : l.scene.meshes)
            for (glm::vec3 n : m.normals)
                ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
    }
}

TEST(GltfRealFiles, ProjectCornellBox)
{
    fs::path path = test::source_dir() / "scenes/cornell-box.gltf";
    if (!fs::exists(path))
        GTEST_SKIP() << "scenes/cornell-box.gltf not generated (tools/make_cornell_box.py)";
    Loaded l = load(path);
    EXPECT_TRUE(l.warnings.empty()) << l.warnings;
    EXPECT_EQ(l.scene.triangle_count(), 6u * 2u + 2u * 12u);
    EXPECT_EQ(l.scene.meshes.size(), 8u);
    ASSERT_TRUE(l.scene.camera.has_value());
    EXPECT_NEAR(l.scene.camera->yfov, 2.0f * std::atan(12.5f / 35.0f), 1e-5f);
    ASSERT_EQ(l.scene.lights.size(), 1u);
    const Light& p = l.scene.lights[0];
    EXPECT_EQ(p.kind, Light::Kind::point);
    expect_near(p.position, {0.0f, 0.5375f, -0.2795f});
    EXPECT_NEAR(p.intensity, 18.387f * 0.13f * 0.105f, 1e-4f);

    Bounds b = l.scene.world_bounds();
    expect_near(b.min, {-0.278f, 0.0f, -0.559f});
    expect_near(b.max, {0.278f, 0.548f, 0.0f});

    // Colours by side: red on the camera's left (-X), green on its right; the light emits downwards.
    TriangleSoup soup = flatten(l.scene);
    bool red = false, green = false, light = false;
    for (std::size_t t = 0; t < soup.size(); ++t) {
        const Material& m = l.scene.materials[soup.materials[t]];
        glm::vec3 n = glm::normalize(face_normal(soup, t));
        EXPECT_GT(glm::dot(n, soup.normals[3 * t]), 0.999f) << "winding and normals disagree";
        if (m.name == "red") {
            red = true;
            EXPECT_NEAR(soup.positions[3 * t].x, -0.278f, 1e-6f);
            expect_near(n, {1, 0, 0});
        }
        if (m.name == "green") {
            green = true;
            EXPECT_NEAR(soup.positions[3 * t].x, 0.278f, 1e-6f);
            expect_near(n, {-1, 0, 0});
        }
        if (glm::length(m.emission) > 0.0f) {
            light = true;
            expect_near(n, {0, -1, 0});
        }
    }
    EXPECT_TRUE(red && green && light);
    // The blocks stand on the floor, inside the box.
    for (std::size_t i = 0; i < l.scene.instances.size(); ++i) {
        const Mesh& m = l.scene.meshes[l.scene.instances[i].mesh];
        if (m.name != "short_block" && m.name != "tall_block")
            continue;
        float lowest = 1e9f;
        for (glm::vec3 q : m.positions) {
            glm::vec3 w = world_vertex(l.scene, i, q);
            lowest = std::min(lowest, w.y);
            EXPECT_GT(w.x, -0.278f);
            EXPECT_LT(w.x, 0.278f);
            EXPECT_GT(w.z, -0.559f);
            EXPECT_LT(w.z, 0.0f);
        }
        EXPECT_NEAR(lowest, 0.0f, 1e-5f);
    }
    std::ostringstream notes;
    complete_scene(l.scene, notes);
    EXPECT_EQ(l.scene.lights.size(), 1u);
    EXPECT_TRUE(notes.str().empty()) << notes.str();
}

} // namespace
} // namespace rs
