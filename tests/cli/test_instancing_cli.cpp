// `raystack render --stats` on a glTF file whose mesh several nodes place (docs/instancing.md): the
// instancing line counts the placements and the one stored copy, and the device memory line lists every
// buffer with sizes that follow from those counts and the record sizes of shared/layout.h.
#include <fstream>
#include <map>
#include <regex>

#include <gtest/gtest.h>

#include "shared/layout.h"
#include "shared/texture_layout.h"
#include "support/gltf_geometry.h"
#include "support/test_support.h"

namespace rs {
namespace {

namespace fs = std::filesystem;

// One triangle facing +z as mesh 0, placed by three nodes, and the same triangle as mesh 1 (another glTF
// mesh, so another scene mesh) placed once, far behind: 1 instanced mesh, 3 placements and a world BLAS
// of one triangle.
std::string instanced_gltf()
{
    return R"({
  "asset": {"version": "2.0"},
  "scenes": [{"nodes": [0, 1, 2, 3]}],
  "nodes": [{"mesh": 0}, {"mesh": 0, "translation": [1.5, 0, 0]}, {"mesh": 0, "translation": [0, 1.5, 0], "scale": [-1, 1, 1]},
            {"mesh": 1, "translation": [0, 0, -2], "scale": [4, 4, 1]}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]},
             {"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
)" + test::gltf_geometry(test::unit_triangle, {0, 1, 2}) + "\n}";
}

std::uint64_t number(const std::smatch& m, int i) { return std::stoull(m[i].str()); }

TEST(InstancingCli, StatsReportInstancesAndDeviceMemoryConsistently)
{
    fs::path dir = test::scratch_dir();
    std::ofstream(dir / "instanced.gltf") << instanced_gltf();
    auto r = test::run_raystack({"render", (dir / "instanced.gltf").string(), "-o", (dir / "out.png").string(), "--width",
                                 "16", "--height", "16", "--integrator", "raycast", "--stats", "--validate"});
    ASSERT_EQ(r.exit_code, 0) << r.err;

    std::smatch inst;
    ASSERT_TRUE(std::regex_search(r.err, inst,
                                  std::regex(R"(instancing: (\d+) instances in the top level \((\d+) nodes, depth \d+\) of (\d+) )"
                                             R"(instanced mesh\(es\) and the world BLAS; (\d+) unique triangles stored \((\d+) in )"
                                             R"(the instanced meshes\) for (\d+) instanced triangles)")))
        << r.err;
    const std::uint64_t instances = number(inst, 1), tlas_nodes = number(inst, 2), unique = number(inst, 4);
    EXPECT_EQ(instances, 4u); // three placements and the world BLAS
    EXPECT_EQ(tlas_nodes, 7u); // one instance per leaf: 2 x 4 - 1
    EXPECT_EQ(number(inst, 3), 1u);
    EXPECT_EQ(unique, 2u); // the instanced triangle once, and the world one
    EXPECT_EQ(number(inst, 5), 1u);
    EXPECT_EQ(number(inst, 6), 3u);

    // How the traversal reads them: texel buffers on a CPU device, else storage buffers.
    EXPECT_TRUE(std::regex_search(r.err, std::regex(R"(nodes and triangles: (texel|storage) buffers)"))) << r.err;
    std::smatch mem;
    ASSERT_TRUE(std::regex_search(r.err, mem, std::regex(R"(device memory: (\d+) bytes \(([^)]*)\))"))) << r.err;
    std::map<std::string, std::uint64_t> parts;
    std::uint64_t sum = 0;
    const std::string list = mem[2].str();
    const std::regex part(R"(([a-z ]+) (\d+)(, |$))");
    for (auto it = std::sregex_iterator(list.begin(), list.end(), part); it != std::sregex_iterator(); ++it) {
        parts[(*it)[1].str()] = std::stoull((*it)[2].str());
        sum += std::stoull((*it)[2].str());
    }
    EXPECT_EQ(number(mem, 1), sum) << "the total is the sum of the buffers: " << list;
    EXPECT_EQ(parts["triangles"], unique * sizeof(gpu::Triangle)) << list;
    EXPECT_EQ(parts["shading"], unique * sizeof(gpu::TriangleShading)) << list;
    EXPECT_EQ(parts["texcoords"], unique * sizeof(gpu::TriangleTexcoords)) << list;
    EXPECT_EQ(parts["instances"], instances * sizeof(gpu::Instance)) << list;
    // The GPU's 4-wide nodes: the top level's four instances in one, and one each for the world BLAS and the
    // instanced mesh's BLAS (one leaf each).
    EXPECT_EQ(parts["nodes"], 3 * sizeof(gpu::WideBvhNode)) << list;
}

} // namespace
} // namespace rs
