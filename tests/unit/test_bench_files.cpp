// The external batch formats (MSH1, RAY1, HIT1) of host/bench/batch_files.h: round trips, the bytes of the
// format as documented (written here by hand, not by the code under test), and one clear error per kind
// of malformed file. Also the benchmark's statistics and its agreement classification.
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "bench/agreement.h"
#include "bench/batch_files.h"
#include "bench/measurement.h"
#include "support/test_support.h"

namespace rs::bench {
namespace {

namespace fs = std::filesystem;
constexpr float kInf = std::numeric_limits<float>::infinity();

void write_bytes(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

template <class T>
void put(std::string& s, T v)
{
    s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

// A mesh file of one triangle, byte by byte as docs/benchmarks.md specifies.
std::string one_triangle_mesh(std::uint32_t index2 = 2)
{
    std::string s = "MSH1";
    put<std::uint32_t>(s, 3);
    put<std::uint32_t>(s, 1);
    for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f})
        put(s, f);
    for (std::uint32_t i : {0u, 1u, index2})
        put(s, i);
    return s;
}

std::string one_ray(float ox, float oy, float oz, float dx, float dy, float dz, float tnear, float tfar)
{
    std::string s = "RAY1";
    put<std::uint32_t>(s, 1);
    for (float f : {ox, oy, oz, dx, dy, dz, tnear, tfar})
        put(s, f);
    return s;
}

// The error names the file and contains `problem`.
template <class Read>
void expect_error(Read read, const fs::path& path, const std::string& problem)
{
    try {
        read(path);
        ADD_FAILURE() << "no error for " << path << " (expected: " << problem << ")";
    } catch (const BatchFileError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find(path.string()), std::string::npos) << message;
        EXPECT_NE(message.find(problem), std::string::npos) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
}

TEST(BenchFiles, HandWrittenBytesReadAsDocumented)
{
    const fs::path dir = test::scratch_dir();
    write_bytes(dir / "m.msh", one_triangle_mesh());
    write_bytes(dir / "r.ray", one_ray(0.25f, 0.25f, 1.0f, 0.0f, 0.0f, -1.0f, 0.5f, kInf));
    const MeshFile mesh = read_mesh_file(dir / "m.msh");
    ASSERT_EQ(mesh.vertices.size(), 3u);
    ASSERT_EQ(mesh.triangles.size(), 1u);
    EXPECT_EQ(mesh.vertices[1], glm::vec3(1, 0, 0));
    EXPECT_EQ(mesh.triangles[0], glm::uvec3(0, 1, 2));
    const std::vector<gpu::TraceRay> rays = read_ray_file(dir / "r.ray");
    ASSERT_EQ(rays.size(), 1u);
    EXPECT_EQ(rays[0].origin, glm::vec3(0.25f, 0.25f, 1.0f));
    EXPECT_EQ(rays[0].direction, glm::vec3(0, 0, -1));
    EXPECT_EQ(rays[0].t_min, 0.5f);
    EXPECT_EQ(rays[0].t_max, kInf);
}

TEST(BenchFiles, RoundTrip)
{
    const fs::path dir = test::scratch_dir();
    MeshFile mesh;
    mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1}};
    mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
    write_mesh_file(dir / "m.msh", mesh);
    const MeshFile back = read_mesh_file(dir / "m.msh");
    EXPECT_EQ(back.vertices, mesh.vertices);
    EXPECT_EQ(back.triangles, mesh.triangles);
    EXPECT_EQ(fs::file_size(dir / "m.msh"), 12u + 4 * 12 + 2 * 12);

    const std::vector<gpu::TraceRay> rays = {{{1, 2, 3}, 0.0f, {0, 0, 1}, kInf}, {{-1, 0.5f, 2}, 0.25f, {1, 1, 0}, 7.0f}};
    write_ray_file(dir / "r.ray", rays);
    const std::vector<gpu::TraceRay> rays_back = read_ray_file(dir / "r.ray");
    ASSERT_EQ(rays_back.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
        EXPECT_EQ(rays_back[i].origin, rays[i].origin);
        EXPECT_EQ(rays_back[i].direction, rays[i].direction);
        EXPECT_EQ(rays_back[i].t_min, rays[i].t_min);
        EXPECT_EQ(rays_back[i].t_max, rays[i].t_max);
    }
    EXPECT_EQ(fs::file_size(dir / "r.ray"), 8u + 2 * 32);

    const std::vector<gpu::TraceHit> hits = {{1.5f, 7u}, {kInf, gpu::RS_TRACE_MISS}};
    write_hit_file(dir / "h.hit", hits);
    const std::vector<gpu::TraceHit> hits_back = read_hit_file(dir / "h.hit");
    ASSERT_EQ(hits_back.size(), 2u);
    EXPECT_EQ(hits_back[0].t, 1.5f);
    EXPECT_EQ(hits_back[0].primitive, 7u);
    EXPECT_EQ(hits_back[1].primitive, gpu::RS_TRACE_MISS);
    for (const auto& entry : fs::directory_iterator(dir))
        EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << "temporary file left: " << entry.path();
}

TEST(BenchFiles, MalformedMeshFilesFailClearly)
{
    const fs::path dir = test::scratch_dir();
    expect_error(read_mesh_file, dir / "absent.msh", "no such file");
    write_bytes(dir / "magic.msh", "MESH" + one_triangle_mesh().substr(4));
    expect_error(read_mesh_file, dir / "magic.msh", "not a MSH1 mesh file");
    write_bytes(dir / "short.msh", "MSH1\x03");
    expect_error(read_mesh_file, dir / "short.msh", "truncated");
    const std::string good = one_triangle_mesh();
    write_bytes(dir / "cut.msh", good.substr(0, good.size() - 4));
    expect_error(read_mesh_file, dir / "cut.msh", "truncated");
    write_bytes(dir / "long.msh", good + "xy");
    expect_error(read_mesh_file, dir / "long.msh", "2 bytes after the last record");
    write_bytes(dir / "index.msh", one_triangle_mesh(3));
    expect_error(read_mesh_file, dir / "index.msh", "triangle 0: index 3 out of range for 3 vertices");
    std::string nan = good;
    const float q = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(nan.data() + 12 + 12 + 4, &q, 4); // vertex 1, y
    write_bytes(dir / "nan.msh", nan);
    expect_error(read_mesh_file, dir / "nan.msh", "vertex 1 has a non-finite coordinate");
    // A count far beyond the file's size is caught before anything is allocated for it.
    std::string huge = "MSH1";
    put<std::uint32_t>(huge, 0xffffffffu);
    put<std::uint32_t>(huge, 0xffffffffu);
    write_bytes(dir / "huge.msh", huge);
    expect_error(read_mesh_file, dir / "huge.msh", "truncated");
}

TEST(BenchFiles, MalformedRayFilesFailClearly)
{
    const fs::path dir = test::scratch_dir();
    write_bytes(dir / "magic.ray", "RAY2" + one_ray(0, 0, 0, 0, 0, 1, 0, 1).substr(4));
    expect_error(read_ray_file, dir / "magic.ray", "not a RAY1 ray file");
    const std::string good = one_ray(0, 0, 0, 0, 0, 1, 0, 1);
    write_bytes(dir / "cut.ray", good.substr(0, 20));
    expect_error(read_ray_file, dir / "cut.ray", "truncated: 1 rays need 40 bytes, the file has 20");
    write_bytes(dir / "zero.ray", one_ray(0, 0, 0, 0, 0, 0, 0, 1));
    expect_error(read_ray_file, dir / "zero.ray", "ray 0: zero or non-finite direction");
    write_bytes(dir / "origin.ray", one_ray(kInf, 0, 0, 0, 0, 1, 0, 1));
    expect_error(read_ray_file, dir / "origin.ray", "ray 0: non-finite origin");
    write_bytes(dir / "tnear.ray", one_ray(0, 0, 0, 0, 0, 1, -1, 1));
    expect_error(read_ray_file, dir / "tnear.ray", "ray 0: tnear must be finite and >= 0");
    write_bytes(dir / "tfar.ray", one_ray(0, 0, 0, 0, 0, 1, 2, 1));
    expect_error(read_ray_file, dir / "tfar.ray", "ray 0: tfar must be a number >= tnear");
    write_bytes(dir / "empty.ray", "");
    expect_error(read_ray_file, dir / "empty.ray", "not a RAY1 ray file");
    expect_error(read_ray_file, dir, "not a regular file");
}

TEST(BenchMeasurement, MedianAndRange)
{
    const Measurement odd = summarise({3.0, 1.0, 2.0});
    EXPECT_EQ(odd.median, 2.0);
    EXPECT_EQ(odd.min, 1.0);
    EXPECT_EQ(odd.max, 3.0);
    EXPECT_EQ(odd.repeats, 3);
    EXPECT_TRUE(odd.spread_too_wide()); // (3 - 1) / 2 = 100%
    const Measurement even = summarise({10.0, 10.4, 10.2, 10.1});
    EXPECT_DOUBLE_EQ(even.median, 10.15);
    EXPECT_FALSE(even.spread_too_wide());
    EXPECT_EQ(summarise({}).repeats, 0);
}

TEST(BenchMeasurement, PairedMeasurementsEndAfterAnOddNumberOfPairs)
{
    auto pairs_run = [](int repeats, double seconds_per_pair, double budget) {
        int done = 0;
        while (another_pair(done, repeats, done * seconds_per_pair, budget))
            ++done;
        return done;
    };
    EXPECT_EQ(pairs_run(3, 0.001, 1.0), 9);  // fast: up to three times the repeats
    EXPECT_EQ(pairs_run(2, 0.001, 1.0), 7);  // ... rounded up to an odd number
    EXPECT_EQ(pairs_run(3, 10.0, 1.0), 3);   // slow: the repeats alone
    EXPECT_EQ(pairs_run(2, 10.0, 1.0), 3);   // ... and one more to make them odd
    EXPECT_EQ(pairs_run(3, 0.3, 1.0), 5);    // four pairs reach the budget; the fifth makes them odd
    EXPECT_EQ(pairs_run(1, 0.001, 0.0), 1);
}

TEST(BenchAgreement, ClassifiesTiesEdgesAndRealDisagreements)
{
    // Triangle 0: the unit right triangle at z = 0; triangle 1: the same one (coincident); triangle 2: at z = -1.
    const std::vector<glm::vec3> positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {1, 0, 0},
                                              {0, 1, 0}, {0, 0, -1}, {1, 0, -1}, {0, 1, -1}};
    const glm::vec3 down(0, 0, -1);
    const std::vector<gpu::TraceRay> rays = {
        {{0.2f, 0.2f, 1}, 0, down, kInf},       // agree
        {{0.2f, 0.2f, 1}, 0, down, kInf},       // tie: coincident triangle at the same distance
        {{0.5f, 0.49999f, 1}, 0, down, kInf},   // edge: one hits close to the hypotenuse, the other misses
        {{0.2f, 0.2f, 1}, 0, down, kInf},       // other: a different distance, far from any edge
        {{5, 5, 1}, 0, down, kInf},             // both miss: agree
    };
    const std::vector<gpu::TraceHit> ours = {{1, 0}, {1, 0}, {1, 0}, {1, 0}, {kInf, gpu::RS_TRACE_MISS}};
    const std::vector<gpu::TraceHit> reference = {{1, 0}, {1, 1}, {kInf, gpu::RS_TRACE_MISS}, {2, 2}, {kInf, gpu::RS_TRACE_MISS}};
    const Agreement a = compare_hits(rays, ours, reference, positions, false);
    EXPECT_EQ(a.rays, 5u);
    EXPECT_EQ(a.agree, 2u);
    EXPECT_EQ(a.ties, 1u);
    EXPECT_EQ(a.edges, 1u);
    EXPECT_EQ(a.ends, 0u);
    EXPECT_EQ(a.other, 1u);
    EXPECT_FALSE(a.acceptable());
    // Any-hit results carry no primitive: the blocker named by the caller decides edge or other.
    const std::vector<gpu::TraceHit> blocked = {{kInf, gpu::RS_TRACE_MISS}};
    const std::vector<gpu::TraceHit> free = {{1, 0}};
    auto triangle0 = [](std::size_t) { return std::vector<gpu::TraceHit>{{1.0f, 0u}}; };
    EXPECT_EQ(compare_hits({&rays[2], 1}, blocked, free, positions, true, triangle0).edges, 1u);
    EXPECT_EQ(compare_hits({&rays[0], 1}, blocked, free, positions, true, triangle0).other, 1u);
    // A blocker at the very end of the ray's interval: open there for one tracer, closed for the other.
    const gpu::TraceRay ending{{0.2f, 0.2f, 1}, 0, down, 1.0f};
    EXPECT_EQ(compare_hits({&ending, 1}, blocked, free, positions, true, triangle0).ends, 1u);
    EXPECT_TRUE(compare_hits({&rays[0], 1}, free, free, positions, true).acceptable());
}

} // namespace
} // namespace rs::bench
