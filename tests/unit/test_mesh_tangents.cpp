// Vertex tangents: the MikkTSpace-style generation (host/scene/mesh_tangents.h) against tangents known in
// closed form (a UV-aligned plane, a cylinder, mirrored UVs), the loader's use of TANGENT and its fallback to
// generation, their transformation to world space (flatten), and the compact encoding the GPU reads
// (shaders/shared/tangent_encoding.h).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>
#include <stb_image_write.h>

#include "scene/gltf_loader.h"
#include "scene/mesh_tangents.h"
#include "shared/tangent_encoding.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace rs {
namespace {

void expect_near(glm::vec4 a, glm::vec4 b, float tolerance, const std::string& what = "")
{
    for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(a[c], b[c], tolerance) << what << " component " << c << ": (" << a.x << ", " << a.y << ", " << a.z << ", " << a.w
                                           << ") vs (" << b.x << ", " << b.y << ", " << b.z << ", " << b.w << ")";
}

// The glTF bitangent, B = w * cross(N, T) (3.7.2.1).
glm::vec3 bitangent(glm::vec3 n, glm::vec4 t) { return t.w * glm::cross(n, glm::vec3(t)); }

// A quad mesh over [x0, x0 + 1] x [0, 1] in z = 0 facing +Z, with texture coordinates uv(x, y).
template <class Uv>
void add_quad(Mesh& m, float x0, Uv uv)
{
    auto first = std::uint32_t(m.positions.size());
    for (glm::vec2 p : {glm::vec2(x0, 0), glm::vec2(x0 + 1, 0), glm::vec2(x0 + 1, 1), glm::vec2(x0, 1)}) {
        m.positions.emplace_back(p, 0.0f);
        m.normals.emplace_back(0, 0, 1);
        m.texcoords0.push_back(uv(p.x, p.y));
    }
    m.triangles.emplace_back(first, first + 1, first + 2);
    m.triangles.emplace_back(first, first + 2, first + 3);
    m.triangle_materials.insert(m.triangle_materials.end(), 2, 0u);
}

// ============================================================================================ encoding

TEST(TangentEncoding, RoundTripsWithinTheQuantisationError)
{
    EXPECT_EQ(gpu::decode_tangent(0.0f), glm::vec4(0.0f)) << "untangented triangles store 0.0";
    const int n = 2000;
    float worst = 0.0f;
    for (int i = 0; i < n + 6; ++i) {
        glm::vec3 d;
        if (i < n) { // a Fibonacci sphere
            float z = 1.0f - 2.0f * (float(i) + 0.5f) / float(n);
            float phi = 2.399963f * float(i);
            d = glm::vec3(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
        } else { // the axes, where the octahedron folds
            d = glm::vec3(0.0f);
            d[(i - n) / 2] = (i - n) % 2 ? -1.0f : 1.0f;
        }
        for (float w : {1.0f, -1.0f}) {
            float packed = gpu::encode_tangent(glm::vec4(d, w));
            EXPECT_TRUE(std::isnormal(packed)) << "the packed word must be a normal float";
            glm::vec4 t = gpu::decode_tangent(packed);
            EXPECT_EQ(t.w, w);
            EXPECT_NEAR(glm::length(glm::vec3(t)), 1.0f, 1e-6f);
            // The chord length, not acos of the dot product, which float cannot resolve below ~3e-4.
            worst = std::max(worst, glm::length(glm::vec3(t) - d));
        }
    }
    // 14 bits per octahedral axis is a grid step of 2/16383 = 1.2e-4; the octahedron's stretch near its folds
    // roughly quadruples the chord error there. 5e-4 rad (0.03 degrees) is far below what a normal map shows.
    EXPECT_LT(worst, 5e-4f) << "radians";
    EXPECT_GT(worst, 1e-6f) << "no quantisation at all? The test would prove little";
}

// ========================================================================================== generation

TEST(MeshTangents, UvAlignedPlaneGetsTheObviousTangent)
{
    // glTF's t grows downwards: s = x, t = 1 - y is the unmirrored mapping, T = +X, B = +Y, w = +1.
    Mesh m;
    add_quad(m, 0.0f, [](float x, float y) { return glm::vec2(x, 1 - y); });
    generate_tangents(m, 0, 0, 0);
    ASSERT_EQ(m.tangents.size(), 4u);
    for (glm::vec4 t : m.tangents)
        expect_near(t, glm::vec4(1, 0, 0, 1), 1e-6f);
    // Scaling and shifting the texture coordinates changes nothing.
    Mesh scaled;
    add_quad(scaled, 0.0f, [](float x, float y) { return glm::vec2(3 * x + 0.5f, 0.25f - 2 * y); });
    generate_tangents(scaled, 0, 0, 0);
    for (glm::vec4 t : scaled.tangents)
        expect_near(t, glm::vec4(1, 0, 0, 1), 1e-6f);
}

TEST(MeshTangents, MirroredUvsGetNegativeHandedness)
{
    for (bool mirror_s : {true, false}) {
        SCOPED_TRACE(mirror_s ? "s mirrored" : "t mirrored");
        Mesh m;
        add_quad(m, 0.0f, [&](float x, float y) { return mirror_s ? glm::vec2(1 - x, 1 - y) : glm::vec2(x, y); });
        generate_tangents(m, 0, 0, 0);
        for (glm::vec4 t : m.tangents) {
            EXPECT_EQ(t.w, -1.0f);
            expect_near(t, glm::vec4(mirror_s ? -1 : 1, 0, 0, -1), 1e-6f);
            // Either way the bitangent points towards decreasing t, up the image.
            glm::vec3 up_the_image = mirror_s ? glm::vec3(0, 1, 0) : glm::vec3(0, -1, 0);
            EXPECT_GT(glm::dot(bitangent({0, 0, 1}, t), up_the_image), 0.99f);
        }
    }
}

TEST(MeshTangents, MirroredSeamSplitsItsVertices)
{
    // Two quads sharing the edge x = 1; the right one's s runs backwards (a mirrored half, as symmetric
    // models are unwrapped), so the seam's two vertices are used with both handednesses.
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {2, 1, 0}};
    m.normals.assign(6, glm::vec3(0, 0, 1));
    for (glm::vec3 p : m.positions)
        m.texcoords0.emplace_back(p.x <= 1 ? p.x : 2 - p.x, 1 - p.y);
    m.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}};
    m.triangle_materials.assign(4, 0u);
    generate_tangents(m, 0, 0, 0);
    ASSERT_EQ(m.positions.size(), 8u) << "each seam vertex gets a copy";
    ASSERT_EQ(m.tangents.size(), 8u);
    ASSERT_EQ(m.normals.size(), 8u);
    ASSERT_EQ(m.texcoords0.size(), 8u);
    for (std::size_t f = 0; f < 4; ++f)
        for (int k = 0; k < 3; ++k) {
            std::uint32_t v = m.triangles[f][k];
            glm::vec4 want = f < 2 ? glm::vec4(1, 0, 0, 1) : glm::vec4(-1, 0, 0, -1);
            expect_near(m.tangents[v], want, 1e-6f, "triangle " + std::to_string(f));
        }
    EXPECT_EQ(m.positions[6], m.positions[1]);
    EXPECT_EQ(m.positions[7], m.positions[2]);
}

// A cylinder of radius 1 about +Y, `segments` around, s = j / segments around it (from +Z towards +X), t = 1 - y;
// its exact tangent is the circumferential direction (cos phi, 0, -sin phi), w = +1. Indexed (welded) or as a
// soup of separate vertices with the same values.
Mesh cylinder(int segments, bool indexed, bool with_tangents)
{
    Mesh m;
    auto vertex = [&](int j, int row) {
        float phi = 2.0f * glm::pi<float>() * float(j) / float(segments);
        m.positions.emplace_back(std::sin(phi), float(row), std::cos(phi));
        m.normals.emplace_back(std::sin(phi), 0.0f, std::cos(phi));
        m.texcoords0.emplace_back(float(j) / float(segments), 1.0f - float(row));
        if (with_tangents)
            m.tangents.emplace_back(std::cos(phi), 0.0f, -std::sin(phi), 1.0f);
        return std::uint32_t(m.positions.size() - 1);
    };
    if (indexed) {
        for (int j = 0; j <= segments; ++j) {
            vertex(j, 0);
            vertex(j, 1);
        }
        for (std::uint32_t j = 0; j < std::uint32_t(segments); ++j) {
            std::uint32_t b0 = 2 * j, t0 = 2 * j + 1, b1 = 2 * j + 2, t1 = 2 * j + 3;
            m.triangles.emplace_back(b0, b1, t1);
            m.triangles.emplace_back(b0, t1, t0);
        }
    } else {
        for (int j = 0; j < segments; ++j) {
            std::uint32_t b0 = vertex(j, 0), b1 = vertex(j + 1, 0), t1 = vertex(j + 1, 1);
            m.triangles.emplace_back(b0, b1, t1);
            std::uint32_t b0b = vertex(j, 0), t1b = vertex(j + 1, 1), t0 = vertex(j, 1);
            m.triangles.emplace_back(b0b, t1b, t0);
        }
    }
    m.triangle_materials.assign(m.triangles.size(), 0u);
    return m;
}

TEST(MeshTangents, CylinderMatchesItsAnalyticTangents)
{
    for (bool indexed : {true, false}) {
        SCOPED_TRACE(indexed ? "indexed" : "a soup of equal vertices (MikkTSpace welds them)");
        Mesh given = cylinder(24, indexed, true);
        Mesh generated = cylinder(24, indexed, false);
        generate_tangents(generated, 0, 0, 0);
        ASSERT_EQ(generated.positions.size(), given.positions.size()) << "nothing to split";
        for (std::size_t v = 0; v < given.positions.size(); ++v)
            expect_near(generated.tangents[v], given.tangents[v], 1e-5f, "vertex " + std::to_string(v));
    }
}

TEST(MeshTangents, TrianglesWithoutTextureAreaBorrowOrInvent)
{
    // Triangle 0 is a proper one; triangle 1 shares vertex 2 with it and has every texture coordinate equal.
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 1, 0}, {-1, 0, 0}};
    m.normals.assign(5, glm::vec3(0, 0, 1));
    m.texcoords0 = {{0, 1}, {1, 1}, {0, 0}, {0.5f, 0.5f}, {0.5f, 0.5f}};
    m.triangles = {{0, 1, 2}, {2, 3, 4}};
    m.triangle_materials = {0, 0};
    generate_tangents(m, 0, 0, 0);
    ASSERT_EQ(m.positions.size(), 5u);
    expect_near(m.tangents[2], glm::vec4(1, 0, 0, 1), 1e-6f, "shared vertex");
    for (std::uint32_t v : {3u, 4u}) {
        glm::vec4 t = m.tangents[v];
        EXPECT_NEAR(glm::length(glm::vec3(t)), 1.0f, 1e-6f);
        EXPECT_NEAR(glm::dot(glm::vec3(t), m.normals[v]), 0.0f, 1e-6f);
        EXPECT_EQ(std::abs(t.w), 1.0f);
    }
}

TEST(MeshTangents, OnlyTheNewPrimitiveIsTouched)
{
    Mesh m;
    add_quad(m, 0.0f, [](float x, float y) { return glm::vec2(x, 1 - y); });
    add_quad(m, 1.0f, [](float x, float y) { return glm::vec2(x, 1 - y); });
    generate_tangents(m, 4, 2, 0);
    ASSERT_EQ(m.tangents.size(), 8u);
    for (std::size_t v = 0; v < 4; ++v)
        EXPECT_EQ(m.tangents[v], glm::vec4(0.0f)) << "vertices of earlier primitives have no tangent";
    for (std::size_t v = 4; v < 8; ++v)
        expect_near(m.tangents[v], glm::vec4(1, 0, 0, 1), 1e-6f);
}

// ============================================================================================ world space

TEST(MeshTangents, FlattenTransformsTangentsAndFlipsHandednessWhenMirrored)
{
    Scene s;
    Mesh m;
    add_quad(m, 0.0f, [](float x, float y) { return glm::vec2(x, 1 - y); });
    m.tangents.assign(4, glm::vec4(1, 0, 0, 1));
    s.meshes.push_back(m);
    s.instances.push_back({0, glm::rotate(glm::mat4(1.0f), glm::half_pi<float>(), glm::vec3(0, 0, 1))});
    s.instances.push_back({0, glm::scale(glm::mat4(1.0f), glm::vec3(-2, 1, 1))});
    TriangleSoup soup = flatten(s);
    ASSERT_EQ(soup.tangents.size(), 12u);
    for (std::size_t c = 0; c < 6; ++c)
        expect_near(soup.tangents[c], glm::vec4(0, 1, 0, 1), 1e-6f, "rotated");
    for (std::size_t c = 6; c < 12; ++c) {
        expect_near(soup.tangents[c], glm::vec4(-1, 0, 0, -1), 1e-6f, "mirrored");
        // The world bitangent stays the transformed one, +Y.
        EXPECT_GT(glm::dot(bitangent(soup.normals[c], soup.tangents[c]), glm::vec3(0, 1, 0)), 0.99f);
    }
}

// ================================================================================== through the loader

constexpr int kUShort = 5123, kFloat = 5126;

std::string png_1x1(unsigned char r, unsigned char g, unsigned char b)
{
    std::string out;
    unsigned char rgba[4] = {r, g, b, 255};
    stbi_write_png_to_func([](void* context, void* data, int size) { static_cast<std::string*>(context)->append(static_cast<char*>(data), std::size_t(size)); },
                           &out, 1, 1, 4, rgba, 4);
    return out;
}

// A glTF file of one mesh with a normal-mapped material; `attributes` maps a semantic to float data.
fs::path write_mesh(const fs::path& path, const Mesh& m, bool with_normals, bool with_tangents)
{
    std::vector<unsigned char> bin;
    json views = json::array(), accessors = json::array(), attributes = json::object();
    auto add = [&](const void* data, std::size_t bytes, std::size_t count, const char* type, int component) {
        while (bin.size() % 4)
            bin.push_back(0);
        views.push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}});
        const auto* p = static_cast<const unsigned char*>(data);
        bin.insert(bin.end(), p, p + bytes);
        json a = {{"bufferView", views.size() - 1}, {"componentType", component}, {"count", count}, {"type", type}};
        accessors.push_back(a);
        return accessors.size() - 1;
    };
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (glm::vec3 p : m.positions)
        lo = glm::min(lo, p), hi = glm::max(hi, p);
    attributes["POSITION"] = add(m.positions.data(), 12 * m.positions.size(), m.positions.size(), "VEC3", kFloat);
    accessors.back()["min"] = {lo.x, lo.y, lo.z};
    accessors.back()["max"] = {hi.x, hi.y, hi.z};
    if (with_normals)
        attributes["NORMAL"] = add(m.normals.data(), 12 * m.normals.size(), m.normals.size(), "VEC3", kFloat);
    attributes["TEXCOORD_0"] = add(m.texcoords0.data(), 8 * m.texcoords0.size(), m.texcoords0.size(), "VEC2", kFloat);
    if (with_tangents)
        attributes["TANGENT"] = add(m.tangents.data(), 16 * m.tangents.size(), m.tangents.size(), "VEC4", kFloat);
    std::vector<std::uint16_t> indices;
    for (glm::uvec3 t : m.triangles)
        indices.insert(indices.end(), {std::uint16_t(t.x), std::uint16_t(t.y), std::uint16_t(t.z)});
    std::size_t idx = add(indices.data(), 2 * indices.size(), indices.size(), "SCALAR", kUShort);
    json j = {{"asset", {{"version", "2.0"}}},
              {"buffers", json::array({{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + test::base64(bin)}}})},
              {"bufferViews", views},
              {"accessors", accessors},
              {"images", json::array({{{"uri", "data:image/png;base64," + test::base64([] {
                                                   std::string p = png_1x1(128, 128, 255);
                                                   return std::vector<unsigned char>(p.begin(), p.end());
                                               }())}}})},
              {"textures", json::array({{{"source", 0}}})},
              {"materials", json::array({{{"normalTexture", {{"index", 0}}}}})},
              {"meshes", json::array({{{"primitives", json::array({{{"attributes", attributes}, {"indices", idx}, {"material", 0}}})}}})},
              {"nodes", json::array({{{"mesh", 0}}})},
              {"scenes", json::array({{{"nodes", {0}}}})},
              {"scene", 0}};
    std::ofstream(path) << j.dump();
    return path;
}

Mesh load_only_mesh(const fs::path& path)
{
    std::ostringstream w;
    Scene s = load_gltf(path, w);
    EXPECT_TRUE(w.str().empty()) << w.str();
    EXPECT_EQ(s.meshes.size(), 1u);
    return s.meshes.empty() ? Mesh{} : s.meshes[0];
}

TEST(GltfTangents, GivenAndGeneratedAgreeWhereMikkTSpaceGivesTheGivenOne)
{
    fs::path dir = test::scratch_dir();
    for (bool plane : {true, false}) {
        SCOPED_TRACE(plane ? "plane" : "cylinder");
        Mesh m = plane ? Mesh{} : cylinder(16, true, true);
        if (plane) {
            add_quad(m, 0.0f, [](float x, float y) { return glm::vec2(x, 1 - y); });
            m.tangents.assign(4, glm::vec4(1, 0, 0, 1));
        }
        Mesh given = load_only_mesh(write_mesh(dir / "given.gltf", m, true, true));
        Mesh generated = load_only_mesh(write_mesh(dir / "generated.gltf", m, true, false));
        ASSERT_EQ(given.tangents.size(), m.positions.size());
        ASSERT_EQ(generated.tangents.size(), m.positions.size());
        for (std::size_t v = 0; v < m.positions.size(); ++v) {
            expect_near(given.tangents[v], m.tangents[v], 1e-6f, "given, vertex " + std::to_string(v));
            expect_near(generated.tangents[v], m.tangents[v], 1e-5f, "generated, vertex " + std::to_string(v));
        }
    }
}

TEST(GltfTangents, GivenTangentsAreUsedAsGiven)
{
    // Tangents that MikkTSpace would not produce (rotated a quarter turn, left-handed) survive loading.
    Mesh m;
    add_quad(m, 0.0f, [](float x, float y) { return glm::vec2(x, 1 - y); });
    m.tangents.assign(4, glm::vec4(0, 2, 0, -0.5f)); // renormalised; w keeps its sign
    Mesh loaded = load_only_mesh(write_mesh(test::scratch_dir() / "rotated.gltf", m, true, true));
    ASSERT_EQ(loaded.tangents.size(), 4u);
    for (glm::vec4 t : loaded.tangents)
        expect_near(t, glm::vec4(0, 1, 0, -1), 1e-6f);
}

TEST(GltfTangents, WithoutNormalsTangentsAreIgnoredAndGenerated)
{
    // 3.7.2.1: without NORMAL the flat normals are computed and the given tangents MUST be ignored.
    Mesh m;
    add_quad(m, 0.0f, [](float x, float y) { return glm::vec2(1 - x, 1 - y); });
    m.tangents.assign(4, glm::vec4(0, 1, 0, 1));
    Mesh loaded = load_only_mesh(write_mesh(test::scratch_dir() / "flat.gltf", m, false, true));
    ASSERT_EQ(loaded.positions.size(), 6u);
    ASSERT_EQ(loaded.tangents.size(), 6u);
    for (glm::vec4 t : loaded.tangents)
        expect_near(t, glm::vec4(-1, 0, 0, -1), 1e-6f);
}

} // namespace
} // namespace rs
