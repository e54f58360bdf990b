// `raystack bench --only path` as a user runs it, in the suite's smallest configuration (--smoke): the
// path tracer's samples/s records, and its error against the shared Cornell reference, which must be what
// Monte Carlo noise explains and fall as 1/spp. No timing is asserted: only that the rates are positive.
//
// The bound is the shared README's rule: relMSE at n spp at most 2 x Mitsuba's own at n spp, whose table
// gives 0.004696 at 64 spp for cornell (256 x 256), falling as 1/n. The bench's smoke run renders 64 x 64
// against the reference averaged down over 4 x 4 blocks; a pixel's samples then spread over 16 reference
// pixels, which raises its variance a little (docs/path-tracing.md measured relMSE 0.0212 at 16 spp, where
// the rule allows 0.0376). A systematic error (mirrored image, wrong field of view, a missing cosine, pixel-
// centre sampling) does not shrink with spp: it fails the bound or the 1/n fall between 4 and 16 spp.
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace rs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json read_json(const fs::path& p)
{
    std::ifstream in(p);
    return json::parse(in);
}

TEST(PathBenchCli, SmokeRunRecordsSamplesPerSecondAndAnErrorThatFallsAsOneOverSpp)
{
    const fs::path dir = test::scratch_dir();
    auto r = test::run_raystack({"bench", "--smoke", "--only", "path", "--json", (dir / "bench.json").string(), "--validate"});
    ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
    for (const char* text : {"path tracer samples/s", "cornell-box", "shared-cornell"})
        EXPECT_NE(r.out.find(text), std::string::npos) << text << " missing from\n" << r.out;
    EXPECT_EQ(r.out.find("sphere-2k"), std::string::npos) << "--only path ran the traversal part:\n" << r.out;
    EXPECT_NE(r.out.find("Mitsuba"), std::string::npos) << "nothing said about the peer:\n" << r.out;

    const json doc = read_json(dir / "bench.json");
    int rates = 0;
    std::map<int, json> errors; // raystack's error_vs_spp records by spp
    bool shared_skipped = false;
    for (const json& rec : doc["records"]) {
        if (rec["kind"] != "path_tracer")
            continue;
        if (rec.value("what", "") == "samples_per_second" && rec.value("tracer", "") == "raystack-gpu") {
            ++rates;
            EXPECT_EQ(rec["status"], "ok") << rec.dump();
            EXPECT_GT(rec["median"].get<double>(), 0.0) << rec.dump();
            EXPECT_LE(rec["min"].get<double>(), rec["median"].get<double>()) << rec.dump();
            EXPECT_LE(rec["median"].get<double>(), rec["max"].get<double>()) << rec.dump();
            EXPECT_EQ(rec["unit"], "samples/s");
        }
        if (rec.value("what", "") == "error_vs_spp" && rec["tracer"] == "raystack-gpu")
            errors[rec["spp"].get<int>()] = rec;
        if (rec.value("scene", "") == "shared-cornell" && rec["status"] == "skipped")
            shared_skipped = true;
    }
    // cornell-box (GPU timestamps and wall clock) and shared-cornell (both again).
    EXPECT_GE(rates, test::shared_dir() ? 4 : 2);

    if (!test::shared_dir()) {
        EXPECT_TRUE(shared_skipped) << "no skipped record for the absent ../shared";
        GTEST_SKIP() << "../shared is absent: the error against the reference is not checked";
    }
    ASSERT_TRUE(errors.count(4) && errors.count(16)) << "expected error_vs_spp records at 4 and 16 spp";
    const double mitsuba_at_64 = 0.004696; // ../shared/scenes/README.md, cornell, 64 spp
    for (int spp : {4, 16}) {
        const json& e = errors[spp];
        EXPECT_EQ(e["width"], 64);
        EXPECT_EQ(e["nonfinite"], 0) << e.dump();
        EXPECT_LE(e["relmse"].get<double>(), 2.0 * mitsuba_at_64 * 64.0 / spp) << e.dump();
        EXPECT_GT(e["relmse"].get<double>(), 0.0) << e.dump();
    }
    // Unbiased: the error falls as 1/spp, by 4 from 4 to 16 spp (the reference's own noise adds a negligible
    // floor at these counts); a bias would keep it from falling so far.
    EXPECT_LE(errors[16]["relmse"].get<double>(), 0.4 * errors[4]["relmse"].get<double>());
    EXPECT_NEAR(errors[16]["lum_ratio"].get<double>(), 1.0, 0.05) << errors[16].dump();
}

} // namespace
} // namespace rs
