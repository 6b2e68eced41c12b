// skin-view under Xvfb on lavapipe, validation on: the same image as skin-capture, a scripted
// resize mid-run, the UI and intermediate views drawn without validation messages, and one-line
// errors without a display or a presentation-capable device. Skipped (with the reason) when
// xvfb-run is not installed; tools/setup.sh installs it.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "process.h"
#include "scene/image_io.h"

namespace fs = std::filesystem;

namespace {

const std::string kView = SKIN_VIEW;
const std::string kCapture = SKIN_CAPTURE;
const std::string kXvfb = "xvfb-run -a -s \"-screen 0 1024x768x24\" ";

bool have_xvfb() { return skin_test::run_command("command -v xvfb-run").exit_code == 0; }

// Runs a command under xvfb-run. The wrapper's own complaint when its temporary directory is
// already gone at cleanup (seen under heavy parallel load) is not the program's output: drop it.
skin_test::ProcessResult run_xvfb(const std::string& command) {
    skin_test::ProcessResult r = skin_test::run_command(kXvfb + command);
    const std::string noise = "xvfb-run: error: problem while cleaning up temporary directory\n";
    for (size_t at; (at = r.output.find(noise)) != std::string::npos;) r.output.erase(at, noise.size());
    return r;
}

fs::path out_dir() {
    const fs::path d = fs::path(SKIN_TEST_OUTPUT) / "viewer";
    fs::create_directories(d);
    return d;
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

bool mentions_validation(const std::string& out) {
    return out.find("Validation") != std::string::npos || out.find("VUID") != std::string::npos ||
           out.find("validation message") != std::string::npos;
}

int line_count(const std::string& s) {
    std::istringstream in(s);
    std::string line;
    int n = 0;
    while (std::getline(in, line))
        if (!line.empty()) ++n;
    return n;
}

#define REQUIRE_XVFB() \
    if (!have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed (tools/setup.sh installs package xvfb)"

}  // namespace

// Acceptance: within 2/255 per channel on >= 99.9 % of pixels of skin-capture's image, with
// texture-space and with screen-space diffusion (issue 9: the viewer's method menu has it).
TEST(Viewer, ScreenshotMatchesCapture) {
    REQUIRE_XVFB();
    for (const std::string method : {"texture", "screen"}) {
        SCOPED_TRACE("method " + method);
        const fs::path a = out_dir() / ("view-320x240-" + method + ".png"), b = out_dir() / ("capture-320x240-" + method + ".png");
        fs::remove(a), fs::remove(b);
        const auto v = run_xvfb(kView + " --validation --size 320x240 --frames 5 --method " + method + " --screenshot " + quoted(a));
        ASSERT_EQ(v.exit_code, 0) << v.output;
        EXPECT_FALSE(mentions_validation(v.output)) << v.output;
        const auto c = skin_test::run_command(kCapture + " --validation --size 320x240 --method " + method + " --out " + quoted(b));
        ASSERT_EQ(c.exit_code, 0) << c.output;

        const auto got = scene::read_png(a), want = scene::read_png(b);
        ASSERT_EQ(got.width, 320);
        ASSERT_EQ(got.height, 240);
        ASSERT_EQ(want.width, got.width);
        ASSERT_EQ(want.height, got.height);
        size_t within = 0, worst = 0;
        const size_t n = size_t(got.width) * got.height;
        for (size_t p = 0; p < n; ++p) {
            int d = 0;
            for (int ch = 0; ch < 4; ++ch) d = std::max(d, std::abs(int(got.rgba[4 * p + ch]) - int(want.rgba[4 * p + ch])));
            worst = std::max(worst, size_t(d));
            if (d <= 2) ++within;
        }
        const double fraction = double(within) / double(n);
        std::printf("viewer vs capture (%s): max channel difference %zu/255, %.4f %% of pixels within 2/255\n", method.c_str(),
                    worst, 100.0 * fraction);
        RecordProperty("max_channel_diff_" + method, int(worst));
        RecordProperty("fraction_within_2_" + method, std::to_string(fraction));
        EXPECT_GE(fraction, 0.999) << "worst difference " << worst << "/255; images in " << out_dir();
    }
}

// Acceptance: a resize mid-run (larger, then smaller) keeps rendering with zero validation
// messages; the last frame has the last size.
TEST(Viewer, ScriptedResizeKeepsRendering) {
    REQUIRE_XVFB();
    const fs::path a = out_dir() / "view-resized.png";
    fs::remove(a);
    const auto v = run_xvfb(kView +
                                          " --validation --size 320x240 --frames 8 --resize-at 3:400x300"
                                          " --resize-at 6:256x192 --screenshot " + quoted(a));
    ASSERT_EQ(v.exit_code, 0) << v.output;
    EXPECT_FALSE(mentions_validation(v.output)) << v.output;
    EXPECT_NE(v.output.find("swapchain recreated at 400x300"), std::string::npos) << v.output;
    EXPECT_NE(v.output.find("swapchain recreated at 256x192"), std::string::npos) << v.output;
    const auto img = scene::read_png(a);
    EXPECT_EQ(img.width, 256);
    EXPECT_EQ(img.height, 192);
}

// The panel is drawn over the frame (validation on); the window capture differs from the
// renderer's frame where the panel is, and matches it where it is not.
TEST(Viewer, UiIsDrawnOverTheFrame) {
    REQUIRE_XVFB();
    const fs::path frame = out_dir() / "ui-frame.png", window = out_dir() / "ui-window.png";
    fs::remove(frame), fs::remove(window);
    const auto v = run_xvfb(kView + " --validation --size 640x360 --frames 3 --screenshot " +
                                          quoted(frame) + " --ui-screenshot " + quoted(window));
    ASSERT_EQ(v.exit_code, 0) << v.output;
    EXPECT_FALSE(mentions_validation(v.output)) << v.output;
    const auto f = scene::read_png(frame), w = scene::read_png(window);
    ASSERT_EQ(w.width, 640);
    ASSERT_EQ(w.height, 360);
    ASSERT_EQ(f.width, w.width);
    auto differs = [&](int x0, int x1) {
        size_t diff = 0, total = 0;
        for (int y = 0; y < w.height; ++y)
            for (int x = x0; x < x1; ++x, ++total) {
                const size_t p = 4 * (size_t(y) * w.width + x);
                for (int c = 0; c < 3; ++c)
                    if (std::abs(int(f.rgba[p + c]) - int(w.rgba[p + c])) > 2) {
                        ++diff;
                        break;
                    }
            }
        return double(diff) / double(total);
    };
    EXPECT_GT(differs(16, 300), 0.3) << "no panel in the left part of the window";
    EXPECT_LT(differs(400, 640), 0.001) << "the right part of the window should be the renderer's frame";
}

// An intermediate pass shown through the view selector (read back, normalised, letterboxed): texture
// space's irradiance, and screen space's depth/id image (masked outside the object's rectangle).
TEST(Viewer, IntermediateViewDraws) {
    REQUIRE_XVFB();
    for (const char* args : {" --view 'irradiance[bust]'", " --method screen --view screen-depth"}) {
        const fs::path window = out_dir() / "view-intermediate.png";
        fs::remove(window);
        const auto v = run_xvfb(kView + " --validation --size 320x240 --frames 3 --no-vsync" + args + " --ui-screenshot " +
                                quoted(window));
        ASSERT_EQ(v.exit_code, 0) << args << ": " << v.output;
        EXPECT_FALSE(mentions_validation(v.output)) << v.output;
        EXPECT_TRUE(fs::exists(window)) << args;
    }
}

// Acceptance: no display (no DISPLAY, no Xvfb): a one-line error and a non-zero exit.
TEST(Viewer, NoDisplayIsAOneLineError) {
    const auto v = skin_test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + kView + " --frames 1");
    EXPECT_NE(v.exit_code, 0);
    EXPECT_EQ(line_count(v.output), 1) << v.output;
    EXPECT_EQ(v.output.rfind("skin-view: error: ", 0), 0u) << v.output;
    EXPECT_NE(v.output.find("display"), std::string::npos) << v.output;
}

// A display but no Vulkan driver that can present: a one-line error and a non-zero exit.
TEST(Viewer, NoPresentationDeviceIsAOneLineError) {
    REQUIRE_XVFB();
    const auto v = run_xvfb("env VK_ICD_FILENAMES=/nonexistent/icd.json VK_DRIVER_FILES=/nonexistent/icd.json " +
                                          kView + " --frames 1");
    EXPECT_NE(v.exit_code, 0);
    EXPECT_EQ(line_count(v.output), 1) << v.output;
    EXPECT_EQ(v.output.rfind("skin-view: error: ", 0), 0u) << v.output;
}

// The panel's profile and Gaussian-count edits (here from the command line, through the same
// rebuild): the plan has exactly the reduced number of Gaussians, or none without a profile.
TEST(Viewer, ProfileAndGaussianCountEdits) {
    REQUIRE_XVFB();
    const auto three = run_xvfb(kView + " --validation --size 320x240 --frames 2 --no-ui --explain"
                                                              " --profile skin-gpugems3.json --gaussians 3");
    ASSERT_EQ(three.exit_code, 0) << three.output;
    EXPECT_FALSE(mentions_validation(three.output)) << three.output;
    EXPECT_NE(three.output.find("gaussian 2 "), std::string::npos) << three.output;
    EXPECT_EQ(three.output.find("gaussian 3 "), std::string::npos) << three.output;
    const auto none = run_xvfb(kView + " --validation --size 320x240 --frames 2 --no-ui --explain --profile none");
    ASSERT_EQ(none.exit_code, 0) << none.output;
    EXPECT_EQ(none.output.find("run  irradiance"), std::string::npos) << none.output;
    const auto bad = run_xvfb(kView + " --size 320x240 --frames 1 --profile no-such.json");
    EXPECT_NE(bad.exit_code, 0);
    EXPECT_EQ(line_count(bad.output), 1) << bad.output;
}

// Argument errors (src/cli/cli.h) come before any window: one line, exit 1, no display needed.
TEST(Viewer, ArgumentErrorsAreOneLineExitOne) {
    for (const std::string args : {"--bogus", "--method foo", "--scene", "--frames -1", "--irradiance-size 4294967296", "--irradiance-size -1",
                                   "--exposure abc", "--exposure nan", "--exposure inf", "--exposure -1",
                                   "--size 99999999999999999999999x1", "--resize-at 99999999999999999999:64x64",
                                   "--gaussians 0"}) {
        const auto v = skin_test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + kView + " " + args);
        EXPECT_EQ(v.exit_code, 1) << args << ": " << v.output;
        EXPECT_EQ(line_count(v.output), 1) << args << ": " << v.output;
        EXPECT_EQ(v.output.rfind("skin-view: error: ", 0), 0u) << args << ": " << v.output;
        const std::string flag = args.substr(0, args.find(' '));
        EXPECT_NE(v.output.find(flag), std::string::npos) << args << ": " << v.output;
    }
}
