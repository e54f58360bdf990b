// `raystack bench` as a user runs it: the suite in its smallest configuration (--smoke, hidden), and the
// external batch mode on files written here byte by byte, with analytic answers.
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bvh/bvh.h"
#include "support/test_support.h"

namespace rs {
namespace {

namespace fs = std::filesystem;
using test::run_raystack;

template <class T>
void put(std::string& s, T v)
{
    s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

std::string read_file(const fs::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

int line_count(const std::string& s)
{
    int n = 0;
    for (char c : s)
        n += c == '\n';
    return n;
}

// The square [-1, 1]^2 at z = -2 (two triangles over four shared vertices) and a 10 x 10 grid of rays
// straight down from z = 1 over [-1.5, 1.5]^2, off the diagonal: 36 of them hit at t = 3.
void write_quad_batch(const fs::path& mesh, const fs::path& rays, float tfar)
{
    std::string m = "MSH1";
    put<std::uint32_t>(m, 4);
    put<std::uint32_t>(m, 2);
    for (float f : {-1.f, -1.f, -2.f, 1.f, -1.f, -2.f, 1.f, 1.f, -2.f, -1.f, 1.f, -2.f})
        put(m, f);
    for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u})
        put(m, i);
    std::ofstream(mesh, std::ios::binary) << m;
    std::string r = "RAY1";
    put<std::uint32_t>(r, 100);
    for (int i = 0; i < 100; ++i) {
        const float x = -1.5f + 3.0f * (float(i % 10) + 0.37f) / 10.0f;
        const float y = -1.5f + 3.0f * (float(i / 10) + 0.61f) / 10.0f;
        for (float f : {x, y, 1.0f, 0.0f, 0.0f, -1.0f, 0.0f, tfar})
            put(r, f);
    }
    std::ofstream(rays, std::ios::binary) << r;
}

TEST(BenchCli, ExternalBatchPrintsHitsAndDistancesAndWritesThem)
{
    const fs::path dir = test::scratch_dir();
    write_quad_batch(dir / "quad.msh", dir / "down.ray", std::numeric_limits<float>::infinity());
    auto r = run_raystack({"bench", "--mesh", (dir / "quad.msh").string(), "--rays", (dir / "down.ray").string(), "--out",
                           (dir / "hits.hit").string(), "--repeats", "2", "--validate"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("Mrays/s"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("hits: 36\n"), std::string::npos) << r.out;
    const std::size_t sum = r.out.find("sum of hit distances: ");
    ASSERT_NE(sum, std::string::npos) << r.out;
    EXPECT_NEAR(std::stod(r.out.substr(sum + 22)), 36 * 3.0, 1e-4) << r.out;
    const std::string hits = read_file(dir / "hits.hit");
    ASSERT_EQ(hits.size(), 8u + 100 * 8);
    EXPECT_EQ(hits.substr(0, 4), "HIT1");
    int hit_rays = 0;
    for (int i = 0; i < 100; ++i) {
        float t;
        std::uint32_t primitive;
        std::memcpy(&t, hits.data() + 8 + 8 * i, 4);
        std::memcpy(&primitive, hits.data() + 12 + 8 * i, 4);
        const float x = -1.5f + 3.0f * (float(i % 10) + 0.37f) / 10.0f;
        const float y = -1.5f + 3.0f * (float(i / 10) + 0.61f) / 10.0f;
        if (std::abs(x) < 1.0f && std::abs(y) < 1.0f) {
            ++hit_rays;
            EXPECT_NEAR(t, 3.0f, 1e-6f) << "ray " << i;
            EXPECT_EQ(primitive, y < x ? 0u : 1u) << "ray " << i;
        } else {
            EXPECT_EQ(primitive, 0xffffffffu) << "ray " << i;
        }
    }
    EXPECT_EQ(hit_rays, 36);

    // Any-hit with tfar short of the quad: nothing blocks.
    write_quad_batch(dir / "quad.msh", dir / "short.ray", 2.5f);
    auto any = run_raystack({"bench", "--mesh", (dir / "quad.msh").string(), "--rays", (dir / "short.ray").string(),
                             "--any-hit", "--repeats", "1"});
    ASSERT_EQ(any.exit_code, 0) << any.err;
    EXPECT_NE(any.out.find("hits: 0\n"), std::string::npos) << any.out;
}

// --reorder traces the same batch sorted by origin on the device: every ray's record in the hit file is the
// one it gets as given, byte for byte, at its own place.
TEST(BenchCli, ExternalBatchReorderedWritesTheSameHits)
{
    const fs::path dir = test::scratch_dir();
    write_quad_batch(dir / "quad.msh", dir / "down.ray", std::numeric_limits<float>::infinity());
    std::string hits[2];
    for (bool reorder : {false, true}) {
        std::vector<std::string> args = {"bench", "--mesh", (dir / "quad.msh").string(), "--rays", (dir / "down.ray").string(),
                                         "--out", (dir / "hits.hit").string(), "--repeats", "1", "--validate"};
        if (reorder)
            args.push_back("--reorder");
        auto r = run_raystack(args);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_NE(r.out.find(reorder ? "reordered by origin" : "as given"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find("hits: 36\n"), std::string::npos) << r.out;
        hits[reorder] = read_file(dir / "hits.hit");
    }
    ASSERT_EQ(hits[0].size(), 8u + 100 * 8);
    EXPECT_EQ(hits[0], hits[1]);
}

// An empty ray file is a valid batch: its hit file has a count of 0, and nothing is timed.
TEST(BenchCli, EmptyBatchWritesAnEmptyHitFile)
{
    const fs::path dir = test::scratch_dir();
    write_quad_batch(dir / "quad.msh", dir / "down.ray", 1.0f);
    { std::ofstream(dir / "none.ray", std::ios::binary) << std::string("RAY1\0\0\0\0", 8); }
    auto r = run_raystack({"bench", "--mesh", (dir / "quad.msh").string(), "--rays", (dir / "none.ray").string(), "--out",
                           (dir / "none.hit").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("0 rays (closest hit, as given) against 2 triangles"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("no rays, nothing to time"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("hits: 0\n"), std::string::npos) << r.out;
    EXPECT_EQ(read_file(dir / "none.hit"), std::string("HIT1\0\0\0\0", 8));
}

TEST(BenchCli, BadBatchFilesGiveOneErrorLine)
{
    const fs::path dir = test::scratch_dir();
    write_quad_batch(dir / "quad.msh", dir / "down.ray", 1.0f);
    { std::ofstream(dir / "bad.ray", std::ios::binary) << "RAY1\x05"; }
    auto r = run_raystack({"bench", "--mesh", (dir / "quad.msh").string(), "--rays", (dir / "bad.ray").string()});
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("raystack: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("bad.ray: truncated"), std::string::npos) << r.err;

    auto missing = run_raystack({"bench", "--mesh", (dir / "nope.msh").string(), "--rays", (dir / "down.ray").string(),
                                 "--out", (dir / "h.hit").string()});
    EXPECT_EQ(missing.exit_code, 1);
    EXPECT_EQ(line_count(missing.err), 1) << missing.err;
    EXPECT_NE(missing.err.find("nope.msh: no such file"), std::string::npos) << missing.err;
    EXPECT_FALSE(fs::exists(dir / "h.hit"));

    auto usage = run_raystack({"bench", "--mesh", (dir / "quad.msh").string()});
    EXPECT_EQ(usage.exit_code, 2) << usage.err;
    EXPECT_EQ(line_count(usage.err), 1) << usage.err;
}

TEST(BenchCli, SmokeSuiteWritesOneRecordPerMeasurement)
{
    const fs::path dir = test::scratch_dir();
    auto r = run_raystack({"bench", "--smoke", "--json", (dir / "bench.json").string(), "--validate"});
    ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
    EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
    for (const char* text : {"sphere-2k", "city-2k", "cornell-box", "primary", "incoherent", "diffuse", "shadow", "summary",
                             "slab test", "path tracer samples/s"})
        EXPECT_NE(r.out.find(text), std::string::npos) << text << " missing from\n" << r.out;
    const nlohmann::json doc = nlohmann::json::parse(read_file(dir / "bench.json"));
    EXPECT_FALSE(doc["context"]["device"].get<std::string>().empty());
    int builds = 0, traces = 0, agreements = 0, build_ratios = 0, gpu_figures = 0, gpu_traces = 0, order_ratios = 0;
    std::map<std::string, double> build_rate; // "tracer scene threads" -> median Mtriangles/s
    std::map<std::string, int> build_repeats;
    auto build_key = [](const std::string& tracer, const nlohmann::json& rec) {
        std::string key = tracer;
        key += ' ';
        key += rec["scene"].get<std::string>();
        key += ' ';
        key += std::to_string(rec["threads"].get<int>());
        return key;
    };
    for (const nlohmann::json& rec : doc["records"])
        if (rec["kind"] == "build") {
            build_rate[build_key(rec["tracer"], rec)] = rec["median"].get<double>();
            build_repeats[build_key(rec["tracer"], rec)] = rec["repeats"].get<int>();
        }
    for (const nlohmann::json& rec : doc["records"]) {
        const std::string kind = rec["kind"];
        if (kind == "ratio" && rec["what"] == "build time raystack/embree") {
            // Raystack's builds alternate with Embree's: as many pairs as builds, an odd number, and the median
            // of the pairs' time ratios brackets the ratio of the two median times (some pair is at most, and
            // some at least, both medians' ratio).
            ++build_ratios;
            const std::string raystack = build_key("raystack", rec), embree = build_key("embree", rec);
            const int pairs = rec["repeats"].get<int>();
            EXPECT_EQ(pairs % 2, 1) << rec.dump();
            EXPECT_EQ(pairs, build_repeats[raystack]) << rec.dump();
            EXPECT_EQ(pairs, build_repeats[embree]) << rec.dump();
            const double of_medians = build_rate[embree] / build_rate[raystack];
            EXPECT_LE(rec["min"].get<double>(), of_medians * (1.0 + 1e-9)) << rec.dump();
            EXPECT_GE(rec["max"].get<double>(), of_medians * (1.0 - 1e-9)) << rec.dump();
            EXPECT_DOUBLE_EQ(rec["value"].get<double>(), rec["median"].get<double>()) << rec.dump();
        }
        if (kind == "build" || (kind == "trace" && rec["status"] == "ok")) {
            EXPECT_LE(rec["min"].get<double>(), rec["median"].get<double>()) << rec.dump();
            EXPECT_LE(rec["median"].get<double>(), rec["max"].get<double>()) << rec.dump();
            EXPECT_GT(rec["median"].get<double>(), 0.0) << rec.dump();
        }
        builds += kind == "build";
        traces += kind == "trace";
        // The GPU traces each batch in both orders; the table's figure is the batch's own (bench/ray_order.h).
        if (kind == "trace" && rec["tracer"] == "raystack-gpu" && rec.value("batch_ordering", false)) {
            ++gpu_figures;
            // The smoke scenes are far under bench::reorder_from_scene_bytes.
            EXPECT_EQ(rec["ordering"], "as given") << rec.dump();
        }
        if (kind == "trace" && rec["tracer"] == "raystack-gpu" && rec.contains("ordering"))
            ++gpu_traces;
        order_ratios += kind == "ratio" && rec["what"] == "Mrays/s raystack-gpu by origin/as given";
        if (kind == "agreement") {
            ++agreements;
            // The bench exits non-zero when a check fails; here the figures themselves are checked.
            EXPECT_GE(rec["agree_fraction"].get<double>() + double(rec["ties"].get<int>()) / rec["ray_count"].get<double>(),
                      0.9999)
                << rec.dump();
        }
    }
    // Three scenes; per scene 2 raystack builds (+2 Embree), 4 ray sets x (gpu, cpu [, 4 Embree]).
    EXPECT_GE(builds, 6);
    if (build_repeats.count("embree sphere-2k 1")) {
        EXPECT_GE(build_ratios, 2 * 3) << "one build time ratio per scene and thread count";
    }
    EXPECT_GE(traces, 3 * 4 * 2);
    EXPECT_GE(agreements, 3 * 4);
    EXPECT_EQ(gpu_figures, 3 * 4);
    EXPECT_EQ(gpu_traces, 2 * gpu_figures);
    EXPECT_EQ(order_ratios, gpu_figures);
}

// --export writes the suite's own scenes and batches: traced from those files by the external batch mode,
// every batch gets the hit count and distance sum that the suite's GPU kernel recorded for it in the same
// selection: a ray or triangle left out, added or moved would change the count or the sum.
TEST(BenchCli, ExportWritesTheBatchesTheSuiteTraces)
{
    const fs::path dir = test::scratch_dir();
    const std::vector<std::string> selection = {"--smoke", "--scene", "city", "--scene", "cornell-box"};
    std::vector<std::string> measure = {"bench", "--only", "trace", "--json", (dir / "suite.json").string()};
    measure.insert(measure.end(), selection.begin(), selection.end());
    auto suite = run_raystack(measure);
    ASSERT_EQ(suite.exit_code, 0) << suite.err << suite.out;
    std::vector<std::string> exporting = {"bench", "--export", (dir / "batches").string()};
    exporting.insert(exporting.end(), selection.begin(), selection.end());
    auto exported = run_raystack(exporting);
    ASSERT_EQ(exported.exit_code, 0) << exported.err;
    EXPECT_EQ(line_count(exported.out), 8) << exported.out; // two scenes, four batches each

    const nlohmann::json doc = nlohmann::json::parse(read_file(dir / "suite.json"));
    std::set<std::string> checked;
    for (const nlohmann::json& rec : doc["records"]) {
        if (rec["kind"] != "hits")
            continue;
        const std::string scene = rec["scene"], batch = rec["rays"];
        const fs::path mesh = dir / "batches" / (scene + ".msh"), rays = dir / "batches" / (scene + "-" + batch + ".ray");
        std::vector<std::string> args = {"bench", "--mesh", mesh.string(), "--rays", rays.string(), "--repeats", "1"};
        if (batch == "shadow")
            args.push_back("--any-hit");
        std::string command = "raystack bench --mesh " + mesh.string() + " --rays " + rays.string();
        EXPECT_NE(exported.out.find(command + (batch == "shadow" ? " --any-hit\n" : "\n")), std::string::npos)
            << command << "\n" << exported.out;
        auto r = run_raystack(args);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const std::size_t at_hits = r.out.find("hits: "), at_sum = r.out.find("sum of hit distances: ");
        ASSERT_TRUE(at_hits != std::string::npos && at_sum != std::string::npos) << r.out;
        EXPECT_EQ(std::stoull(r.out.substr(at_hits + 6)), rec["hits"].get<std::uint64_t>()) << scene << " " << batch;
        const double sum = std::stod(r.out.substr(at_sum + 22)), recorded = rec["distance_sum"].get<double>();
        EXPECT_NEAR(sum, recorded, 1e-8 * std::max(1.0, recorded)) << scene << " " << batch; // printed to 9 digits
        checked.insert(scene + " " + batch);
    }
    EXPECT_EQ(checked.size(), 8u) << suite.out;
}

TEST(BenchCli, ExportRefusesMeasuringOptionsAndUnwritablePlaces)
{
    const fs::path dir = test::scratch_dir();
    auto json = run_raystack({"bench", "--smoke", "--export", (dir / "b").string(), "--json", (dir / "b.json").string()});
    EXPECT_EQ(json.exit_code, 2) << json.err;
    EXPECT_NE(json.err.find("--export"), std::string::npos) << json.err;
    EXPECT_EQ(line_count(json.err), 1) << json.err;
    std::ofstream(dir / "file") << "not a directory";
    auto place = run_raystack({"bench", "--smoke", "--scene", "cornell-box", "--export", (dir / "file" / "b").string()});
    EXPECT_EQ(place.exit_code, 1) << place.err;
    EXPECT_NE(place.err.find((dir / "file" / "b").string()), std::string::npos) << place.err;
    EXPECT_EQ(line_count(place.err), 1) << place.err;
    EXPECT_FALSE(fs::exists(dir / "b")) << "nothing written";
}

// Growth from the smallest generated size to the largest: the two scenes' incoherent batches alternate, and
// the recorded fall is the median of the pairs' rate ratios, which brackets the ratio of the two median
// rates (some pair is at most, and some at least, both medians' ratio, for an odd number of pairs).
TEST(BenchCli, GrowthAlternatesTheSmallestAndLargestScenes)
{
    const fs::path dir = test::scratch_dir();
    auto r = run_raystack({"bench", "--smoke", "--only", "trace", "--scene", "sphere", "--sizes", "8k,2k", "--json",
                           (dir / "growth.json").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
    EXPECT_NE(r.out.find("sphere-2k -> sphere-8k: raystack-gpu"), std::string::npos) << r.out;
    const nlohmann::json doc = nlohmann::json::parse(read_file(dir / "growth.json"));
    int growth = 0;
    std::set<std::string> orderings;
    for (const nlohmann::json& rec : doc["records"]) {
        if (rec["kind"] != "growth")
            continue;
        ++growth;
        if (rec["tracer"] == "raystack-gpu")
            orderings.insert(rec["from_ordering"].get<std::string>() + " -> " + rec["ordering"].get<std::string>() +
                             (rec["batch_ordering"].get<bool>() ? " (the batches')" : ""));
        EXPECT_EQ(rec["from_scene"], "sphere-2k") << rec.dump();
        EXPECT_EQ(rec["scene"], "sphere-8k") << rec.dump();
        EXPECT_EQ(rec["repeats"].get<int>() % 2, 1) << rec.dump();
        const double of_medians = rec["from_median"].get<double>() / rec["to_median"].get<double>();
        EXPECT_GT(of_medians, 0.0) << rec.dump();
        EXPECT_LE(rec["min"].get<double>(), of_medians * (1.0 + 1e-9)) << rec.dump();
        EXPECT_GE(rec["max"].get<double>(), of_medians * (1.0 - 1e-9)) << rec.dump();
    }
    EXPECT_GE(growth, 1) << r.out;
    // Scenes this small are cached whatever the order: the incoherent batches are traced as given
    // (bench::incoherent_ordering_for), so there is no other fall to measure beside it.
    EXPECT_EQ(orderings, (std::set<std::string>{"as given -> as given (the batches')"})) << r.out;
}

// The smoke suite's bvh record for the sphere with `option value` (null after a failure).
nlohmann::json sphere_bvh_record(const fs::path& dir, const std::string& option, const std::string& value)
{
    const fs::path json = dir / (option.substr(2) + "-" + value + ".json");
    auto r = run_raystack({"bench", "--smoke", "--only", "trace", "--scene", "sphere", option, value, "--json", json.string()});
    EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
    const nlohmann::json doc = nlohmann::json::parse(read_file(json));
    for (const nlohmann::json& rec : doc["records"])
        if (rec["kind"] == "bvh")
            return rec;
    ADD_FAILURE() << "no bvh record with " << option << " " << value;
    return nlohmann::json{};
}

// The external batch has no suite build: `option value` is refused in one line naming it.
void expect_external_batch_refuses(const fs::path& dir, const std::string& option, const std::string& value)
{
    auto batch = run_raystack({"bench", "--mesh", (dir / "m.msh").string(), "--rays", (dir / "r.ray").string(), option, value});
    EXPECT_EQ(batch.exit_code, 2) << batch.err;
    EXPECT_NE(batch.err.find(option), std::string::npos) << batch.err;
    EXPECT_EQ(line_count(batch.err), 1) << batch.err;
}

// --traversal-cost reaches the suite's builds: a dearer node visit makes fewer, larger leaves (the SAH's leaf
// versus split test, MacDonald and Booth 1990), and the external batch, which has no such build, refuses it.
TEST(BenchCli, TraversalCostChangesTheSuitesTrees)
{
    const fs::path dir = test::scratch_dir();
    const nlohmann::json cheap = sphere_bvh_record(dir, "--traversal-cost", "0.5");
    const nlohmann::json dear = sphere_bvh_record(dir, "--traversal-cost", "8");
    ASSERT_FALSE(cheap.is_null() || dear.is_null());
    EXPECT_LT(dear["nodes"].get<double>(), cheap["nodes"].get<double>());
    EXPECT_GT(dear["mean_leaf_size"].get<double>(), cheap["mean_leaf_size"].get<double>());
    EXPECT_LT(dear["device_bytes_per_triangle"].get<double>(), cheap["device_bytes_per_triangle"].get<double>());
    expect_external_batch_refuses(dir, "--traversal-cost", "2");
}

// --wide-node-cost reaches the collapse of the suite's trees into the GPU's 4-wide nodes: a dearer wide node
// merges more subtrees into leaves (host/bvh/wide_bvh.cpp), so fewer wide nodes and fewer device bytes over
// the same binary tree.
TEST(BenchCli, WideNodeCostChangesTheGpusNodes)
{
    const fs::path dir = test::scratch_dir();
    const nlohmann::json cheap = sphere_bvh_record(dir, "--wide-node-cost", "0.5");
    const nlohmann::json dear = sphere_bvh_record(dir, "--wide-node-cost", "16");
    ASSERT_FALSE(cheap.is_null() || dear.is_null());
    EXPECT_EQ(dear["nodes"], cheap["nodes"]); // the same binary tree
    EXPECT_EQ(cheap["wide_node_cost"].get<double>(), 0.5);
    EXPECT_LT(dear["wide_nodes"].get<double>(), cheap["wide_nodes"].get<double>());
    EXPECT_LT(dear["device_bytes_per_triangle"].get<double>(), cheap["device_bytes_per_triangle"].get<double>());
    expect_external_batch_refuses(dir, "--wide-node-cost", "2");
}

// The path tracer's scenes are packed with the renderer's costs for their size (bvh_options_for: the
// 36-triangle Cornell box is a small scene), or with the command line's, and its records say which.
TEST(BenchCli, PathTracerRecordsTheCostsItsSceneWasBuiltWith)
{
    const fs::path dir = test::scratch_dir();
    auto costs = [&](std::vector<std::string> extra) {
        const fs::path json = dir / "path.json";
        std::vector<std::string> args{"bench", "--smoke", "--only", "path", "--scene", "cornell-box", "--json", json.string()};
        args.insert(args.end(), extra.begin(), extra.end());
        auto r = run_raystack(args);
        EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
        const nlohmann::json doc = nlohmann::json::parse(read_file(json));
        for (const nlohmann::json& rec : doc["records"])
            if (rec["kind"] == "path_tracer" && rec.contains("traversal_cost"))
                return std::pair{rec["traversal_cost"].get<double>(), rec["wide_node_cost"].get<double>()};
        ADD_FAILURE() << "no path_tracer record with costs";
        return std::pair{0.0, 0.0};
    };
    const BvhBuildOptions policy = bvh_options_for(36);
    EXPECT_LT(policy.traversal_cost, BvhBuildOptions{}.traversal_cost);
    EXPECT_EQ(costs({}), (std::pair{double(policy.traversal_cost), double(policy.wide_node_cost)}));
    EXPECT_EQ(costs({"--traversal-cost", "3", "--wide-node-cost", "6"}), (std::pair{3.0, 6.0}));
}

} // namespace
} // namespace rs
