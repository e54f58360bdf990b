// Every glTF file of Debian's assimp-testmodels (Khronos sample and generator models, deliberately broken
// files among them) either renders a non-empty image or fails with one error line and a non-zero exit:
// never a crash (a signal), a hang (each run has a time limit), or a half-written file. The test writes a
// table of what each file did to gltf-corpus.md in the test's scratch folder and prints its path; the
// messages name files relative to the corpus folder, so that docs/gltf-corpus.md is a verbatim copy.
// CI runs it under the sanitize preset too (docs/sanitizers.md), where raystack is instrumented and any
// ASan, UBSan or LeakSanitizer report on its stderr fails the file.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>

#include <gtest/gtest.h>

#include "image/image_io.h"
#include "support/test_support.h"

namespace rs {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> corpus()
{
    std::vector<fs::path> files;
    if (auto dir = test::assimp_gltf_dir())
        for (const auto& entry : fs::recursive_directory_iterator(*dir)) {
            std::string ext = entry.path().extension().string();
            if (entry.is_regular_file() && (ext == ".gltf" || ext == ".glb"))
                files.push_back(entry.path());
        }
    std::sort(files.begin(), files.end());
    return files;
}

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

// `s` with every occurrence of `prefix` removed: the table names files relative to the corpus folder.
std::string without(std::string s, const std::string& prefix)
{
    for (std::size_t at = s.find(prefix); at != std::string::npos; at = s.find(prefix, at))
        s.erase(at, prefix.size());
    return s;
}

// Far above what any file of the corpus takes (under a minute on lavapipe, sanitized, on 2 loaded cores):
// a run still going after it is a hang.
constexpr std::chrono::seconds per_file_limit(240);

TEST(GltfCorpus, EveryFileRendersOrFailsClearly)
{
    std::vector<fs::path> files = corpus();
    if (files.empty())
        GTEST_SKIP() << "assimp-testmodels is not installed";
    fs::path dir = test::scratch_dir();
    std::ofstream table(dir / "gltf-corpus.md");
    table << "# Debian's assimp-testmodels glTF 2.0 files through `raystack render`\n\n"
          << "Written by the test GltfCorpus.EveryFileRendersOrFailsClearly (tests/corpus/test_gltf_corpus.cpp), "
          << "rendering each file at 32x32, 1 spp, integrator raycast.\n\n| file | result | message |\n|---|---|---|\n";
    int rendered = 0, refused = 0;
    for (std::size_t i = 0; i < files.size(); ++i) {
        const fs::path& file = files[i];
        fs::path out = dir / (std::to_string(i) + "-" + file.stem().string() + ".png");
        auto r = test::run_raystack({"render", file.string(), "-o", out.string(), "--width", "32", "--height", "32"},
                                    per_file_limit);
        std::string name = fs::relative(file, *test::assimp_gltf_dir()).string();
        SCOPED_TRACE(name);
        ASSERT_FALSE(r.timed_out) << "still running after " << per_file_limit.count() << " s: " << r.err;
        ASSERT_LT(r.exit_code, 128) << "killed by a signal: " << r.err;
        r.err = without(r.err, test::assimp_gltf_dir()->string() + "/");
        // ASan and UBSan exit with 1 by default, which would pass for a clean refusal.
        ASSERT_EQ(r.err.find("Sanitizer"), std::string::npos) << "a sanitizer report:\n" << r.err;
        std::string errors;
        std::istringstream lines(r.err);
        for (std::string line; std::getline(lines, line);)
            if (line.find("error") != std::string::npos)
                errors += line + "\n";
        if (r.exit_code == 0) {
            ASSERT_TRUE(fs::exists(out));
            Image image = read_image(out);
            bool lit = std::any_of(image.pixels.begin(), image.pixels.end(), [](glm::vec3 p) { return p != glm::vec3(0.0f); });
            EXPECT_TRUE(lit) << "rendered an empty (black) image";
            EXPECT_TRUE(errors.empty()) << errors;
            ++rendered;
            table << "| " << name << " | rendered | " << (r.err.empty() ? "" : first_line(r.err)) << " |\n";
        } else {
            EXPECT_EQ(r.exit_code, 1);
            EXPECT_FALSE(fs::exists(out)) << "a failed render left an output file";
            EXPECT_EQ(std::count(errors.begin(), errors.end(), '\n'), 1) << r.err;
            ++refused;
            table << "| " << name << " | refused | " << first_line(errors) << " |\n";
        }
    }
    table << "\n" << rendered << " rendered, " << refused << " refused with a message.\n";
    std::cout << "table: " << (dir / "gltf-corpus.md").string() << "\n";
}

} // namespace
} // namespace rs
