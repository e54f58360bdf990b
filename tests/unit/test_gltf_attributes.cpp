// glTF vertex attributes in every accessor format glTF 2.0 and KHR_mesh_quantization allow
// (host/scene/gltf_attributes.h), byteStride, sparse accessors, malformed accessors, and scene selection
// (`--scene N`). Each test writes the small glTF file it needs, with the component values as raw bytes, and
// checks what the loader made of them against the decoding rules of the specification (3.11), computed
// here from the bytes written.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "scene/gltf_loader.h"
#include "scene/scene_loader.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace rs {
namespace {

constexpr int kByte = 5120, kUByte = 5121, kShort = 5122, kUShort = 5123, kFloat = 5126;

// A glTF document with one binary buffer (a data URI), built up piece by piece.
struct Doc {
    json j = {{"asset", {{"version", "2.0"}}}};
    std::vector<unsigned char> bin;

    int view(const std::vector<unsigned char>& bytes, std::size_t stride = 0)
    {
        while (bin.size() % 4)
            bin.push_back(0);
        json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}};
        if (stride)
            v["byteStride"] = stride;
        bin.insert(bin.end(), bytes.begin(), bytes.end());
        j["bufferViews"].push_back(v);
        return int(j["bufferViews"].size()) - 1;
    }
    int accessor(json a)
    {
        j["accessors"].push_back(std::move(a));
        return int(j["accessors"].size()) - 1;
    }
    fs::path write(const fs::path& path) const
    {
        json d = j;
        d["buffers"] = json::array({{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + test::base64(bin)}}});
        std::ofstream(path, std::ios::binary) << d.dump(1);
        return path;
    }
};

template <class T>
std::vector<unsigned char> bytes_of(const std::vector<T>& v)
{
    std::vector<unsigned char> b(v.size() * sizeof(T));
    std::memcpy(b.data(), v.data(), b.size());
    return b;
}

// Raw little-endian components of one componentType from integer (or float) values.
std::vector<unsigned char> components(int type, const std::vector<double>& values)
{
    std::vector<unsigned char> out;
    for (double v : values) {
        unsigned char b[4];
        std::size_t n = 0;
        switch (type) {
        case kByte: { auto x = std::int8_t(v); std::memcpy(b, &x, n = 1); break; }
        case kUByte: { auto x = std::uint8_t(v); std::memcpy(b, &x, n = 1); break; }
        case kShort: { auto x = std::int16_t(v); std::memcpy(b, &x, n = 2); break; }
        case kUShort: { auto x = std::uint16_t(v); std::memcpy(b, &x, n = 2); break; }
        default: { auto x = float(v); std::memcpy(b, &x, n = 4); break; }
        }
        out.insert(out.end(), b, b + n);
    }
    return out;
}

// What 3.11 says a stored component means.
float meaning(int type, bool normalized, double v)
{
    if (!normalized || type == kFloat)
        return float(type == kFloat ? float(v) : v);
    switch (type) {
    case kByte: return std::max(float(v) / 127.0f, -1.0f);
    case kUByte: return float(v) / 255.0f;
    case kShort: return std::max(float(v) / 32767.0f, -1.0f);
    default: return float(v) / 65535.0f;
    }
}

const std::vector<float> quad_xyz = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
const std::vector<float> up_normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};

// A quad (4 vertices, triangles 0 1 2 and 0 2 3) with float POSITION and NORMAL on one node; `extra` adds
// attributes to its primitive.
Doc quad(const std::function<void(Doc&, json& attributes)>& extra = {})
{
    Doc d;
    json attributes = {{"POSITION", d.accessor({{"bufferView", d.view(bytes_of(quad_xyz))},
                                                {"componentType", kFloat},
                                                {"count", 4},
                                                {"type", "VEC3"},
                                                {"min", {0, 0, 0}},
                                                {"max", {1, 1, 0}}})},
                       {"NORMAL", d.accessor({{"bufferView", d.view(bytes_of(up_normals))}, {"componentType", kFloat}, {"count", 4}, {"type", "VEC3"}})}};
    if (extra)
        extra(d, attributes);
    int indices = d.accessor({{"bufferView", d.view(bytes_of(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 3}))},
                              {"componentType", kUShort},
                              {"count", 6},
                              {"type", "SCALAR"}});
    d.j["meshes"] = json::array({{{"primitives", json::array({{{"attributes", attributes}, {"indices", indices}}})}}});
    d.j["nodes"] = json::array({{{"mesh", 0}}});
    d.j["scenes"] = json::array({{{"nodes", {0}}}});
    return d;
}

void use_quantization(Doc& d)
{
    d.j["extensionsUsed"] = {"KHR_mesh_quantization"};
    d.j["extensionsRequired"] = {"KHR_mesh_quantization"};
}

struct Loaded {
    Scene scene;
    std::string warnings;
};

Loaded load(const fs::path& path, std::optional<std::uint32_t> scene = std::nullopt)
{
    std::ostringstream w;
    Scene s = load_gltf(path, w, scene);
    return {std::move(s), w.str()};
}

std::string error_of(const fs::path& path, std::optional<std::uint32_t> scene = std::nullopt)
{
    try {
        std::ostringstream w;
        load_gltf(path, w, scene);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

void expect_error(const fs::path& path, const std::vector<std::string>& parts, std::optional<std::uint32_t> scene = std::nullopt)
{
    std::string message = error_of(path, scene);
    ASSERT_FALSE(message.empty()) << path << " loaded, but should not have";
    EXPECT_TRUE(contains(message, path.string())) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& part : parts)
        EXPECT_TRUE(contains(message, part)) << "'" << part << "' missing from: " << message;
}

const char* type_name(int components) { return components == 2 ? "VEC2" : components == 3 ? "VEC3" : "VEC4"; }

// Per-vertex stored values for a format: distinct in every vertex and component, extremes included.
std::vector<double> sample_values(int type, int n)
{
    std::vector<double> pool;
    switch (type) {
    case kByte: pool = {-128, 127, -1, 5, 64, -77, 100, -127, 33, 1, -50, 90, 17, -3, 120, -100}; break;
    case kUByte: pool = {0, 255, 1, 128, 77, 200, 13, 254, 99, 42, 160, 7, 222, 31, 180, 66}; break;
    case kShort: pool = {-32768, 32767, -1, 500, 16000, -7777, 20000, -32767, 333, 1, -5000, 9000, 1700, -300, 12000, -10000}; break;
    case kUShort: pool = {0, 65535, 1, 32768, 7777, 50000, 1300, 65534, 9999, 4242, 60000, 700, 22222, 3100, 18000, 6600}; break;
    default: pool = {0.25, -0.5, 0.75, 0.125, 1.5, -2.0, 0.3, 0.6, -0.9, 0.05, 0.45, -0.35, 0.8, -0.15, 0.55, 0.95}; break;
    }
    pool.resize(std::size_t(4 * n));
    return pool;
}

// ====================================================================== every format of every attribute

struct Format {
    int component_type;
    bool normalized;
};

const std::vector<Format> integer_formats = {{kByte, false}, {kByte, true}, {kUByte, false}, {kUByte, true},
                                             {kShort, false}, {kShort, true}, {kUShort, false}, {kUShort, true}};

std::string format_name(Format f, int n)
{
    return std::to_string(f.component_type) + (f.normalized ? " normalized " : " ") + type_name(n);
}

// An accessor over the sample values of a format, tightly packed.
int sample_accessor(Doc& d, Format f, int n)
{
    json a = {{"bufferView", d.view(components(f.component_type, sample_values(f.component_type, n)))},
              {"componentType", f.component_type},
              {"count", 4},
              {"type", type_name(n)}};
    if (f.normalized)
        a["normalized"] = true;
    return d.accessor(a);
}

glm::vec4 expected_value(Format f, int n, std::size_t vertex)
{
    std::vector<double> v = sample_values(f.component_type, n);
    glm::vec4 r(0.0f);
    for (int c = 0; c < n; ++c)
        r[c] = meaning(f.component_type, f.normalized, v[vertex * std::size_t(n) + std::size_t(c)]);
    return r;
}

void expect_vec(glm::vec4 got, glm::vec4 want, int n, float tolerance)
{
    for (int c = 0; c < n; ++c)
        EXPECT_NEAR(got[c], want[c], tolerance) << "component " << c;
}

TEST(GltfAttributes, PositionInEveryQuantizedFormat)
{
    fs::path dir = test::scratch_dir();
    std::vector<Format> formats = integer_formats;
    formats.push_back({kFloat, false});
    for (Format f : formats) {
        SCOPED_TRACE(format_name(f, 3));
        Doc d = quad([&](Doc& doc, json& attributes) { attributes["POSITION"] = sample_accessor(doc, f, 3); });
        if (f.component_type != kFloat)
            use_quantization(d);
        Loaded l = load(d.write(dir / "position.gltf"));
        ASSERT_EQ(l.scene.meshes.size(), 1u);
        const Mesh& m = l.scene.meshes[0];
        ASSERT_EQ(m.positions.size(), 4u);
        for (std::size_t i = 0; i < 4; ++i)
            expect_vec(glm::vec4(m.positions[i], 0.0f), expected_value(f, 3, i), 3, 1e-6f);
    }
}

TEST(GltfAttributes, NormalAndTangentInEveryAllowedFormat)
{
    fs::path dir = test::scratch_dir();
    for (Format f : std::vector<Format>{{kFloat, false}, {kByte, true}, {kShort, true}}) {
        SCOPED_TRACE(format_name(f, 3));
        Doc d = quad([&](Doc& doc, json& attributes) {
            attributes["NORMAL"] = sample_accessor(doc, f, 3);
            attributes["TANGENT"] = sample_accessor(doc, f, 4);
        });
        if (f.component_type != kFloat)
            use_quantization(d);
        Loaded l = load(d.write(dir / "normal.gltf"));
        EXPECT_TRUE(l.warnings.empty()) << l.warnings;
        const Mesh& m = l.scene.meshes[0];
        ASSERT_EQ(m.normals.size(), 4u);
        ASSERT_EQ(m.tangents.size(), 4u);
        for (std::size_t i = 0; i < 4; ++i) {
            // Both renormalised; w keeps only its sign.
            glm::vec4 n = expected_value(f, 3, i), t = expected_value(f, 4, i);
            expect_vec(glm::vec4(m.normals[i], 0.0f), glm::vec4(glm::normalize(glm::vec3(n)), 0.0f), 3, 1e-6f);
            expect_vec(m.tangents[i], glm::vec4(glm::normalize(glm::vec3(t)), t.w < 0.0f ? -1.0f : 1.0f), 4, 1e-6f);
        }
    }
}

TEST(GltfAttributes, TexcoordInEveryAllowedFormat)
{
    fs::path dir = test::scratch_dir();
    std::vector<Format> formats = integer_formats;
    formats.push_back({kFloat, false});
    for (Format f : formats) {
        for (int set = 0; set < 2; ++set) {
            SCOPED_TRACE(format_name(f, 2) + " TEXCOORD_" + std::to_string(set));
            Doc d = quad([&](Doc& doc, json& attributes) { attributes["TEXCOORD_" + std::to_string(set)] = sample_accessor(doc, f, 2); });
            // The core specification allows float and normalized unsigned bytes and shorts; the rest are
            // KHR_mesh_quantization's.
            bool core = f.component_type == kFloat || (f.normalized && (f.component_type == kUByte || f.component_type == kUShort));
            if (!core)
                use_quantization(d);
            Loaded l = load(d.write(dir / "texcoord.gltf"));
            EXPECT_TRUE(l.warnings.empty()) << l.warnings;
            const std::vector<glm::vec2>& uv = set == 0 ? l.scene.meshes[0].texcoords0 : l.scene.meshes[0].texcoords1;
            ASSERT_EQ(uv.size(), 4u);
            for (std::size_t i = 0; i < 4; ++i)
                expect_vec(glm::vec4(uv[i], 0.0f, 0.0f), expected_value(f, 2, i), 2, 1e-6f);
        }
    }
}

TEST(GltfAttributes, ColorInEveryAllowedFormat)
{
    fs::path dir = test::scratch_dir();
    for (int n : {3, 4}) {
        for (Format f : std::vector<Format>{{kFloat, false}, {kUByte, true}, {kUShort, true}}) {
            SCOPED_TRACE(format_name(f, n));
            Doc d = quad([&](Doc& doc, json& attributes) { attributes["COLOR_0"] = sample_accessor(doc, f, n); });
            Loaded l = load(d.write(dir / "color.gltf"));
            EXPECT_TRUE(l.warnings.empty()) << l.warnings;
            const Mesh& m = l.scene.meshes[0];
            ASSERT_EQ(m.colors.size(), 4u);
            for (std::size_t i = 0; i < 4; ++i) {
                glm::vec4 want = expected_value(f, n, i);
                if (n == 3)
                    want.w = 1.0f; // RGB colours are opaque
                expect_vec(m.colors[i], want, 4, 1e-6f);
            }
        }
    }
}

TEST(GltfAttributes, QuantizedFormatsWithoutTheExtension)
{
    fs::path dir = test::scratch_dir();
    // POSITION: an error naming the extension.
    Doc p = quad([&](Doc& doc, json& attributes) { attributes["POSITION"] = sample_accessor(doc, {kShort, false}, 3); });
    expect_error(p.write(dir / "short-position.gltf"),
                 {"meshes[0].primitives[0].attributes.POSITION", "POSITION must be float VEC3", "short VEC3", "KHR_mesh_quantization"});
    // NORMAL: a warning, and flat normals.
    Doc n = quad([&](Doc& doc, json& attributes) { attributes["NORMAL"] = sample_accessor(doc, {kByte, true}, 3); });
    Loaded l = load(n.write(dir / "byte-normal.gltf"));
    EXPECT_TRUE(contains(l.warnings, "NORMAL must be float VEC3")) << l.warnings;
    EXPECT_TRUE(contains(l.warnings, "KHR_mesh_quantization")) << l.warnings;
    EXPECT_TRUE(contains(l.warnings, "computing flat normals")) << l.warnings;
    EXPECT_EQ(l.scene.meshes[0].positions.size(), 6u) << "flat normals unweld the vertices";
    // Formats no extension allows: a non-normalized unsigned byte NORMAL, a float SCALAR texture coordinate.
    Doc q = quad([&](Doc& doc, json& attributes) {
        attributes["NORMAL"] = sample_accessor(doc, {kUByte, false}, 3);
        attributes["TEXCOORD_0"] = doc.accessor({{"bufferView", doc.view(components(kFloat, {0, 1, 2, 3}))}, {"componentType", kFloat}, {"count", 4}, {"type", "SCALAR"}});
    });
    use_quantization(q);
    l = load(q.write(dir / "never.gltf"));
    EXPECT_TRUE(contains(l.warnings, "NORMAL must be float, normalized byte or normalized short VEC3, is unsigned byte VEC3")) << l.warnings;
    EXPECT_TRUE(contains(l.warnings, "TEXCOORD_0 must be")) << l.warnings;
    EXPECT_TRUE(l.scene.meshes[0].texcoords0.empty());
}

// ============================================================================ byteStride and sparse

TEST(GltfAttributes, InterleavedSmallComponentsHonourByteStride)
{
    // Per vertex, 12 bytes: TEXCOORD_0 as normalized unsigned bytes (2), 2 padding, a normalized short
    // TANGENT (8).
    std::vector<unsigned char> interleaved;
    const std::vector<double> uv = {0, 255, 51, 102, 255, 0, 204, 153};
    const std::vector<double> tangent = {32767, 0, 0, 32767, 0, 32767, 0, -32767, -32767, 0, 0, 32767, 0, -32767, 0, -32767};
    for (std::size_t i = 0; i < 4; ++i) {
        std::vector<unsigned char> a = components(kUByte, {uv[2 * i], uv[2 * i + 1]});
        std::vector<unsigned char> b = components(kShort, {tangent[4 * i], tangent[4 * i + 1], tangent[4 * i + 2], tangent[4 * i + 3]});
        interleaved.insert(interleaved.end(), a.begin(), a.end());
        interleaved.push_back(0xAB);
        interleaved.push_back(0xCD);
        interleaved.insert(interleaved.end(), b.begin(), b.end());
    }
    Doc d = quad([&](Doc& doc, json& attributes) {
        int bv = doc.view(interleaved, 12);
        attributes["TEXCOORD_0"] = doc.accessor({{"bufferView", bv}, {"componentType", kUByte}, {"normalized", true}, {"count", 4}, {"type", "VEC2"}});
        attributes["TANGENT"] =
            doc.accessor({{"bufferView", bv}, {"byteOffset", 4}, {"componentType", kShort}, {"normalized", true}, {"count", 4}, {"type", "VEC4"}});
    });
    use_quantization(d);
    Loaded l = load(d.write(test::scratch_dir() / "interleaved.gltf"));
    const Mesh& m = l.scene.meshes[0];
    ASSERT_EQ(m.texcoords0.size(), 4u);
    ASSERT_EQ(m.tangents.size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_NEAR(m.texcoords0[i].x, float(uv[2 * i]) / 255.0f, 1e-6f);
        EXPECT_NEAR(m.texcoords0[i].y, float(uv[2 * i + 1]) / 255.0f, 1e-6f);
        glm::vec4 t(float(tangent[4 * i]), float(tangent[4 * i + 1]), float(tangent[4 * i + 2]), float(tangent[4 * i + 3]));
        expect_vec(m.tangents[i], glm::vec4(glm::normalize(glm::vec3(t)), t.w < 0 ? -1.0f : 1.0f), 4, 1e-6f);
    }
}

TEST(GltfAttributes, SparseAccessorsOfSmallComponentsWithAndWithoutABufferView)
{
    fs::path dir = test::scratch_dir();
    const std::vector<double> base = {0, 0, 255, 0, 255, 255, 0, 255};
    const std::vector<double> replacement = {10, 20, 30, 40};
    for (int index_type : {kUByte, kUShort, 5125}) {
        for (bool dense : {true, false}) {
            SCOPED_TRACE(std::to_string(index_type) + (dense ? " over a bufferView" : " over zeros"));
            Doc d = quad([&](Doc& doc, json& attributes) {
                std::vector<unsigned char> idx = index_type == kUByte    ? bytes_of(std::vector<std::uint8_t>{3, 1})
                                                 : index_type == kUShort ? bytes_of(std::vector<std::uint16_t>{3, 1})
                                                                         : bytes_of(std::vector<std::uint32_t>{3, 1});
                json a = {{"componentType", kUByte},
                          {"normalized", true},
                          {"count", 4},
                          {"type", "VEC2"},
                          {"sparse",
                           {{"count", 2},
                            {"indices", {{"bufferView", doc.view(idx)}, {"componentType", index_type}}},
                            {"values", {{"bufferView", doc.view(components(kUByte, replacement))}}}}}};
                if (dense)
                    a["bufferView"] = doc.view(components(kUByte, base));
                attributes["TEXCOORD_0"] = doc.accessor(a);
            });
            Loaded l = load(d.write(dir / "sparse.gltf"));
            const std::vector<glm::vec2>& uv = l.scene.meshes[0].texcoords0;
            ASSERT_EQ(uv.size(), 4u);
            // Vertex 3 gets (10, 20), vertex 1 (30, 40); the others keep the base or zero.
            std::vector<double> want = dense ? base : std::vector<double>(8, 0.0);
            want[6] = 10, want[7] = 20, want[2] = 30, want[3] = 40;
            for (std::size_t i = 0; i < 4; ++i) {
                EXPECT_NEAR(uv[i].x, float(want[2 * i]) / 255.0f, 1e-6f) << "vertex " << i;
                EXPECT_NEAR(uv[i].y, float(want[2 * i + 1]) / 255.0f, 1e-6f) << "vertex " << i;
            }
        }
    }
}

TEST(GltfAttributes, SparseQuantizedPositions)
{
    Doc d = quad([&](Doc& doc, json& attributes) {
        attributes["POSITION"] = doc.accessor({{"bufferView", doc.view(components(kShort, {0, 0, 0, 100, 0, 0, 100, 100, 0, 0, 100, 0}))},
                                               {"componentType", kShort},
                                               {"count", 4},
                                               {"type", "VEC3"},
                                               {"sparse",
                                                {{"count", 1},
                                                 {"indices", {{"bufferView", doc.view(bytes_of(std::vector<std::uint16_t>{2}))}, {"componentType", kUShort}}},
                                                 {"values", {{"bufferView", doc.view(components(kShort, {-300, 200, 7}))}}}}}});
    });
    use_quantization(d);
    Loaded l = load(d.write(test::scratch_dir() / "sparse-positions.gltf"));
    const Mesh& m = l.scene.meshes[0];
    ASSERT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.positions[1], glm::vec3(100, 0, 0));
    EXPECT_EQ(m.positions[2], glm::vec3(-300, 200, 7));
}

// ==================================================================================== malformed accessors

TEST(GltfAttributesErrors, MalformedAccessorsGiveOneLine)
{
    fs::path dir = test::scratch_dir();
    auto with = [&](const std::string& name, const std::function<void(Doc&, json&)>& edit) {
        Doc d = quad(edit);
        use_quantization(d);
        return d.write(dir / name);
    };
    // Element counts that disagree with POSITION.
    expect_error(with("tangent-count.gltf",
                      [](Doc& doc, json& a) {
                          a["TANGENT"] = doc.accessor({{"bufferView", doc.view(components(kFloat, std::vector<double>(12, 1.0)))},
                                                       {"componentType", kFloat},
                                                       {"count", 3},
                                                       {"type", "VEC4"}});
                      }),
                 {"meshes[0].primitives[0]", "TANGENT has 3 elements but POSITION has 4"});
    expect_error(with("color-count.gltf",
                      [](Doc& doc, json& a) {
                          a["COLOR_0"] = doc.accessor({{"bufferView", doc.view(components(kUByte, std::vector<double>(8, 1.0)))},
                                                       {"componentType", kUByte},
                                                       {"normalized", true},
                                                       {"count", 2},
                                                       {"type", "VEC4"}});
                      }),
                 {"COLOR_0 has 2 elements but POSITION has 4"});
    // A stride that runs past the end of the bufferView.
    expect_error(with("stride.gltf",
                      [](Doc& doc, json& a) {
                          a["TEXCOORD_0"] = doc.accessor({{"bufferView", doc.view(components(kUByte, std::vector<double>(16, 0.0)), 8)},
                                                          {"componentType", kUByte},
                                                          {"normalized", true},
                                                          {"count", 4},
                                                          {"type", "VEC2"}});
                      }),
                 {"accessors[2]", "read past the end of bufferViews[2]", "stride 8"});
    // A stride smaller than an element.
    expect_error(with("small-stride.gltf",
                      [](Doc& doc, json& a) {
                          a["TANGENT"] = doc.accessor({{"bufferView", doc.view(components(kShort, std::vector<double>(16, 1.0)), 4)},
                                                       {"componentType", kShort},
                                                       {"normalized", true},
                                                       {"count", 4},
                                                       {"type", "VEC4"}});
                      }),
                 {"accessors[2]", "byteStride 4", "smaller than the element size 8"});
    // Sparse values that do not fit their bufferView, indices of a non-index type, a count above the
    // accessor's.
    auto sparse = [&](const std::string& name, int values_bytes, int index_type, int count) {
        return with(name, [=](Doc& doc, json& a) {
            a["TEXCOORD_0"] = doc.accessor(
                {{"componentType", kFloat},
                 {"count", 4},
                 {"type", "VEC2"},
                 {"sparse",
                  {{"count", count},
                   {"indices", {{"bufferView", doc.view(std::vector<unsigned char>(16, 0))}, {"componentType", index_type}}},
                   {"values", {{"bufferView", doc.view(std::vector<unsigned char>(std::size_t(values_bytes), 0))}}}}}});
        });
    };
    expect_error(sparse("sparse-values.gltf", 12, kUByte, 2), {"accessors[2].sparse.values", "2 values read past the end of bufferViews"});
    expect_error(sparse("sparse-index-type.gltf", 16, kFloat, 2), {"accessors[2].sparse.indices", "componentType float"});
    expect_error(sparse("sparse-count.gltf", 80, kUByte, 9), {"accessors[2].sparse", "count 9 exceeds the accessor's 4 elements"});
    // An attribute naming an accessor that does not exist, or a bufferView that does not exist.
    expect_error(with("no-accessor.gltf", [](Doc&, json& a) { a["TANGENT"] = 99; }),
                 {"meshes[0].primitives[0].attributes.TANGENT", "index 99 out of range"});
    expect_error(with("no-view.gltf",
                      [](Doc& doc, json& a) {
                          a["COLOR_0"] = doc.accessor({{"bufferView", 42}, {"componentType", kFloat}, {"count", 4}, {"type", "VEC4"}});
                      }),
                 {"accessors[2].bufferView", "index 42 out of range"});
}

// ====================================================================================== scene selection

// Three scenes: scenes[0] one quad at the origin, scenes[1] two quads at x = 5 and 7, scenes[2] nothing;
// the default scene is 1.
Doc three_scenes()
{
    Doc d = quad();
    d.j["nodes"] = json::array({{{"mesh", 0}}, {{"mesh", 0}, {"translation", {5, 0, 0}}}, {{"mesh", 0}, {"translation", {7, 0, 0}}}, json::object()});
    d.j["scenes"] = json::array({{{"nodes", {0}}}, {{"nodes", {1, 2}}}, {{"nodes", {3}}}});
    d.j["scene"] = 1;
    return d;
}

TEST(GltfScenes, DefaultSceneAndSceneIndex)
{
    fs::path file = three_scenes().write(test::scratch_dir() / "scenes.gltf");
    Loaded l = load(file);
    ASSERT_EQ(l.scene.instances.size(), 2u);
    EXPECT_EQ(glm::vec3(l.scene.instances[0].object_to_world[3]), glm::vec3(5, 0, 0));
    l = load(file, 0u);
    ASSERT_EQ(l.scene.instances.size(), 1u);
    EXPECT_EQ(glm::vec3(l.scene.instances[0].object_to_world[3]), glm::vec3(0, 0, 0));
    l = load(file, 1u);
    EXPECT_EQ(l.scene.instances.size(), 2u);
    expect_error(file, {"--scene 3", "out of range: the file has 3 scenes (0 to 2)"}, 3u);
    expect_error(file, {"no triangles in scenes[2]"}, 2u);
    // Without `scene`, scenes[0].
    Doc d = three_scenes();
    d.j.erase("scene");
    EXPECT_EQ(load(d.write(test::scratch_dir() / "first.gltf")).scene.instances.size(), 1u);
    // A file without scenes has none to choose.
    d.j.erase("scenes");
    expect_error(d.write(test::scratch_dir() / "none.gltf"), {"--scene 0", "the file has 0 scenes"}, 0u);
}

TEST(GltfScenes, NativeSceneFilesHaveNoSceneIndex)
{
    fs::path file = test::scratch_dir() / "native.json";
    std::ofstream(file) << R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}})";
    std::ostringstream w;
    try {
        load_scene(file, w, 1u);
        ADD_FAILURE() << "loaded";
    } catch (const SceneError& e) {
        EXPECT_TRUE(contains(e.what(), "--scene 1")) << e.what();
        EXPECT_TRUE(contains(e.what(), file.string())) << e.what();
    }
}

} // namespace
} // namespace rs
