// `raystack view` in a real window, on an Xvfb server the test starts, on lavapipe with the validation
// layers on: the accumulation after N frames of one sample equals the headless render at N spp, a mouse
// drag restarts it and changes the image, a resize and an unmap/map (X11's minimise) keep it running with
// the layers silent, and without a display the command fails in one line.
#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "image/image_io.h"
#include "render/integrators.h"
#include "support/test_support.h"
#include "view/x_session.h"

namespace rs {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::Child;
using test::frame_number;

std::string cornell_box() { return (test::source_dir() / "scenes" / "cornell-box.gltf").string(); }

class ViewerWindow : public ::testing::Test {
protected:
    void SetUp() override
    {
        if (!test::Xvfb::installed())
            GTEST_SKIP() << "Xvfb is not installed (Debian: xvfb; tools/run installs it)";
        ASSERT_TRUE(test::on_path("xdotool")) << "xdotool is not installed (Debian: xdotool; tools/run installs it)";
        xvfb_ = std::make_unique<test::Xvfb>();
        dir_ = test::scratch_dir();
    }

    std::unique_ptr<Child> start_viewer(std::vector<std::string> args)
    {
        std::vector<std::string> argv = {RAYSTACK_BINARY, "view", cornell_box(), "--validate", "--log-frames",
                                         "--screenshot-dir", dir_.string()};
        argv.insert(argv.end(), args.begin(), args.end());
        return std::make_unique<Child>(argv, std::map<std::string, std::optional<std::string>>{{"DISPLAY", xvfb_->display()}},
                                       dir_ / "viewer-stderr.txt");
    }

    test::Ran xdotool(std::vector<std::string> args)
    {
        args.insert(args.begin(), "xdotool");
        return test::run_on_display(args, xvfb_->display());
    }

    std::string window_id()
    {
        test::Ran r = xdotool({"search", "--sync", "--name", "raystack view"});
        EXPECT_EQ(r.exit_code, 0);
        return r.lines.empty() ? std::string() : r.lines.front();
    }

    // Presses a key in the viewer's window and returns the screenshot line that follows, for P.
    fs::path screenshot_exr(Child& viewer, const std::string& window)
    {
        EXPECT_EQ(xdotool({"key", "--window", window, "p"}).exit_code, 0);
        auto line = viewer.wait_for([](const std::string& l) { return l.rfind("screenshot: ", 0) == 0; }, 20s);
        if (!line)
            return {};
        return line->substr(line->rfind(' ') + 1);
    }

    std::unique_ptr<test::Xvfb> xvfb_;
    fs::path dir_;
};

auto spp_at_least(long n)
{
    return [n](const std::string& l) { return frame_number(l, "spp").value_or(-1) >= n; };
}

TEST_F(ViewerWindow, AfterNFramesOfOneSampleTheAccumulationEqualsTheHeadlessRender)
{
    const int n = 4;
    for (const IntegratorInfo& integrator : integrators()) {
        SCOPED_TRACE(integrator.name);
        // A budget no frame reaches on a busy machine: each frame adds its whole pass of one sample.
        auto viewer = start_viewer({"--integrator", integrator.name, "--width", "64", "--height", "48", "--seed", "7",
                                    "--quit-at-spp", std::to_string(n), "--no-overlay", "--vsync", "off",
                                    "--frame-budget-ms", "1000"});
        ASSERT_EQ(viewer->wait(60s), 0) << viewer->err();
        EXPECT_EQ(viewer->err().find("validation"), std::string::npos) << viewer->err();
        // One sample per frame: frame k shows k samples per pixel, and nothing restarted the accumulation.
        std::vector<std::string> frames;
        for (const std::string& l : viewer->lines())
            if (l.rfind("frame=", 0) == 0)
                frames.push_back(l);
        ASSERT_EQ(frames.size(), std::size_t(n)) << "one frame per sample";
        for (int k = 1; k <= n; ++k) {
            EXPECT_EQ(frame_number(frames[k - 1], "frame"), k);
            EXPECT_EQ(frame_number(frames[k - 1], "spp"), k) << frames[k - 1];
            EXPECT_EQ(frame_number(frames[k - 1], "restarts"), 0) << frames[k - 1];
        }
        std::string name = "cornell-box-" + integrator.name + "-" + std::to_string(n) + "spp";
        ASSERT_TRUE(fs::exists(dir_ / (name + ".exr")));
        ASSERT_TRUE(fs::exists(dir_ / (name + ".png")));

        fs::path headless = dir_ / (integrator.name + "-headless.exr");
        auto render = test::run_raystack({"render", cornell_box(), "--integrator", integrator.name, "--width", "64",
                                          "--height", "48", "--seed", "7", "--spp", std::to_string(n), "--validate", "-o",
                                          headless.string()});
        ASSERT_EQ(render.exit_code, 0) << render.err;
        Image a = read_image(dir_ / (name + ".exr"));
        Image b = read_image(headless);
        ASSERT_EQ(a.width, b.width);
        ASSERT_EQ(a.height, b.height);
        // Same scene completion, samples and order of additions onto the same sums: bit for bit.
        std::size_t different = 0;
        double sum = 0.0;
        for (std::size_t i = 0; i < a.pixels.size(); ++i) {
            different += a.pixels[i] != b.pixels[i];
            sum += a.pixels[i].x + a.pixels[i].y + a.pixels[i].z;
        }
        EXPECT_EQ(different, 0u);
        EXPECT_GT(sum, 0.0) << "the image is black";
    }
}

TEST_F(ViewerWindow, AMouseDragRestartsTheAccumulationAndChangesTheImage)
{
    auto viewer = start_viewer({"--width", "96", "--height", "72", "--max-spp", "6", "--no-overlay", "--vsync", "off"});
    ASSERT_TRUE(viewer->wait_for(spp_at_least(6), 30s)) << viewer->err();
    std::string window = window_id();
    ASSERT_FALSE(window.empty());
    fs::path before = screenshot_exr(*viewer, window);
    ASSERT_FALSE(before.empty()) << viewer->err();

    // Orbit: a 30-pixel drag to the right with the left button.
    ASSERT_EQ(xdotool({"mousemove", "--window", window, "40", "36", "mousedown", "1", "mousemove", "--window", window, "70",
                       "36", "mouseup", "1"})
                  .exit_code,
              0);
    auto restarted = viewer->wait_for([](const std::string& l) { return frame_number(l, "restarts").value_or(0) >= 1; }, 20s);
    ASSERT_TRUE(restarted) << viewer->err();
    EXPECT_LT(frame_number(*restarted, "spp").value_or(99), 6) << "the sample count drops: " << *restarted;
    // ... and climbs again, at full resolution once the camera stands still.
    auto refined = viewer->wait_for(
        [](const std::string& l) {
            return frame_number(l, "restarts").value_or(0) >= 1 && frame_number(l, "spp").value_or(0) >= 6 &&
                   frame_number(l, "scale") == 1;
        },
        30s);
    ASSERT_TRUE(refined) << viewer->err();
    fs::path after = screenshot_exr(*viewer, window);
    ASSERT_FALSE(after.empty());
    EXPECT_NE(after, before) << "a second screenshot at the same spp gets a new name";

    // C prints the camera as scene-format JSON: the orbit moved the eye about a fixed look_at.
    ASSERT_EQ(xdotool({"key", "--window", window, "c"}).exit_code, 0);
    auto json_line = viewer->wait_for([](const std::string& l) { return l.rfind("{\"camera\"", 0) == 0; }, 20s);
    ASSERT_TRUE(json_line);
    nlohmann::json camera = nlohmann::json::parse(*json_line).at("camera");
    EXPECT_EQ(camera.size(), 4u) << *json_line;
    for (const char* key : {"position", "look_at", "up"})
        EXPECT_EQ(camera.at(key).size(), 3u) << key;
    EXPECT_GT(camera.at("fov").get<double>(), 1.0);

    ASSERT_EQ(xdotool({"key", "--window", window, "Escape"}).exit_code, 0);
    EXPECT_EQ(viewer->wait(20s), 0) << viewer->err();
    EXPECT_EQ(viewer->err().find("validation"), std::string::npos) << viewer->err();

    Image a = read_image(before);
    Image b = read_image(after);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    std::size_t changed = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i)
        changed += glm::length(a.pixels[i] - b.pixels[i]) > 1e-3f;
    EXPECT_GT(double(changed) / double(a.pixels.size()), 0.1) << "an orbit of about 9 degrees changes much of the image";
}

TEST_F(ViewerWindow, ResizeAndUnmapKeepItRunningWithTheOverlayAndValidationSilent)
{
    // Overlay on, vsync on (FIFO): the paths a user gets by default.
    auto viewer = start_viewer({"--width", "120", "--height", "90", "--max-spp", "1000"});
    ASSERT_TRUE(viewer->wait_for(spp_at_least(2), 30s)) << viewer->err();
    std::string window = window_id();
    ASSERT_FALSE(window.empty());

    ASSERT_EQ(xdotool({"windowsize", window, "180", "120"}).exit_code, 0);
    auto resized = viewer->wait_for(
        [](const std::string& l) {
            return test::frame_field(l, "window") == "180x120" && test::frame_field(l, "render") == "180x120" &&
                   frame_number(l, "spp").value_or(0) >= 2;
        },
        30s);
    ASSERT_TRUE(resized) << "the accumulation restarts at the new size and refines: " << viewer->err();

    // X11 has no zero-size minimised state: a minimised window is unmapped, then mapped again.
    ASSERT_EQ(xdotool({"windowunmap", window}).exit_code, 0);
    ASSERT_EQ(xdotool({"windowmap", window}).exit_code, 0);
    long frame = frame_number(*resized, "frame").value_or(0);
    ASSERT_TRUE(viewer->wait_for([&](const std::string& l) { return frame_number(l, "frame").value_or(0) >= frame + 5; }, 30s))
        << viewer->err();

    ASSERT_EQ(xdotool({"key", "--window", window, "Escape"}).exit_code, 0);
    EXPECT_EQ(viewer->wait(20s), 0) << viewer->err();
    EXPECT_EQ(viewer->err().find("validation"), std::string::npos) << viewer->err();
}

TEST(ViewerCli, WithoutADisplayItSaysSoInOneLineAndPointsToRender)
{
    fs::path dir = test::scratch_dir();
    Child viewer({RAYSTACK_BINARY, "view", cornell_box()}, {{"DISPLAY", std::nullopt}, {"WAYLAND_DISPLAY", std::nullopt}},
                 dir / "stderr.txt");
    EXPECT_EQ(viewer.wait(30s), 1);
    std::string err = viewer.err();
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find("raystack: error: no display"), std::string::npos) << err;
    EXPECT_NE(err.find("raystack render"), std::string::npos) << err;
}

} // namespace
} // namespace rs
