// skin-capture on bad input: a one-line error naming the problem and a non-zero exit, never a
// crash or a silent black frame. One test per kind of bad input.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"
#include "scene/procedural_meshes.h"

namespace fs = std::filesystem;
using skin_test::run_command;

namespace {

class CaptureBadInput : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::path(SKIN_TEST_OUTPUT) / "bad-input" / ::testing::UnitTest::GetInstance()->current_test_info()->name();
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        std::ifstream in(std::string(SKIN_SOURCE_DIR) + "/assets/scenes/slab.json");
        scene_ = nlohmann::json::parse(in);
        scene_["objects"][0]["material"]["profile"] = std::string(SKIN_SOURCE_DIR) + "/assets/profiles/skin-gpugems3.json";
    }
    fs::path write(const std::string& name, const std::string& text) {
        std::ofstream(dir_ / name, std::ios::binary) << text;
        return dir_ / name;
    }
    fs::path write_scene() { return write("scene.json", scene_.dump(2)); }
    fs::path write_profile(const std::string& gaussians) {
        return write("profile.json", R"({"schema": "sss-profile/1", "units": "mm", "eta": 1.4, "gaussians": )" + gaussians + "}");
    }
    // Runs skin-capture and checks: exit 1, one line of output, starting with the program's
    // error prefix and containing `needle`.
    // Validation is on, so a bad input cannot hide a Vulkan usage error either.
    void expect_error(const std::string& args, const std::string& needle, const std::string& env = "",
                      bool validation = true) {
        const std::string size = args.find("--size") == std::string::npos ? " --size 64x48" : "";
        const auto r = run_command(env + " " + SKIN_CAPTURE + (validation ? " --validation" : "") + size + " --out " + (dir_ / "out.png").string() + " " + args);
        EXPECT_EQ(r.exit_code, 1) << r.output;
        std::string text = r.output;
        while (!text.empty() && text.back() == '\n') text.pop_back();
        EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 0) << "expected one line, got:\n" << r.output;
        EXPECT_EQ(text.rfind("skin-capture: error: ", 0), 0u) << r.output;
        EXPECT_NE(text.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.output;
        EXPECT_FALSE(fs::exists(dir_ / "out.png")) << "no image may be written on error";
    }
    fs::path dir_;
    nlohmann::json scene_;
};

}  // namespace

TEST_F(CaptureBadInput, MissingSceneFile) { expect_error("--scene " + (dir_ / "nope.json").string(), "nope.json"); }

TEST_F(CaptureBadInput, MalformedSceneJson) {
    expect_error("--scene " + write("scene.json", "{\"camera\": [1, 2,").string(), "scene.json");
}

TEST_F(CaptureBadInput, MissingGltf) {
    scene_["objects"][0]["mesh"] = (dir_ / "missing.glb").string();
    expect_error("--scene " + write_scene().string(), "missing.glb");
}

TEST_F(CaptureBadInput, CorruptGltf) {
    scene_["objects"][0]["mesh"] = write("corrupt.glb", "glTF\x02\x00\x00\x00 this is not a binary glTF at all").string();
    expect_error("--scene " + write_scene().string(), "corrupt.glb");
}

TEST_F(CaptureBadInput, MissingTexture) {
    scene_["objects"][0]["material"]["albedo_texture"] = (dir_ / "missing.png").string();
    expect_error("--scene " + write_scene().string(), "missing.png");
}

TEST_F(CaptureBadInput, MalformedProfileJson) {
    scene_["objects"][0]["material"]["profile"] = write("profile.json", "{\"schema\": \"sss-profile/1\", ").string();
    expect_error("--scene " + write_scene().string(), "profile.json");
}

TEST_F(CaptureBadInput, NegativeVariance) {
    scene_["objects"][0]["material"]["profile"] = write_profile(R"([{"variance_mm2": -0.5, "weights": [1, 1, 1]}])").string();
    expect_error("--scene " + write_scene().string(), "variance_mm2");
}

TEST_F(CaptureBadInput, NegativeWeight) {
    scene_["objects"][0]["material"]["profile"] = write_profile(R"([{"variance_mm2": 0.5, "weights": [1, -1, 1]}])").string();
    expect_error("--scene " + write_scene().string(), "weights");
}

TEST_F(CaptureBadInput, InfiniteVariance) {
    // 1e999 overflows a double: JSON has no Inf literal, this is how one arrives.
    scene_["objects"][0]["material"]["profile"] = write_profile(R"([{"variance_mm2": 1e999, "weights": [1, 1, 1]}])").string();
    expect_error("--scene " + write_scene().string(), "number overflow");
}

TEST_F(CaptureBadInput, NaNCoefficient) {
    // JSON cannot spell NaN; a writer that emits it produces this, which must be named.
    scene_["objects"][0]["material"]["profile"] = write_profile(R"([{"variance_mm2": 0.5, "weights": [NaN, 1, 1]}])").string();
    expect_error("--scene " + write_scene().string(), "profile.json");
}

TEST_F(CaptureBadInput, NegativeLightIntensityInScene) {
    scene_["lights"][0]["intensity"] = -1.0;
    expect_error("--scene " + write_scene().string(), "intensity");
}

TEST_F(CaptureBadInput, ZeroAreaUvTriangle) {
    scene::Mesh mesh = scene::make_slab(100, 100, 0, {1, 1}, 2);
    // Collapse the UVs of the first triangle onto one point.
    const auto i0 = mesh.indices[0], i1 = mesh.indices[1], i2 = mesh.indices[2];
    mesh.vertices[i1].uv = mesh.vertices[i0].uv;
    mesh.vertices[i2].uv = mesh.vertices[i0].uv;
    scene::write_glb(mesh, dir_ / "degenerate.glb");
    scene_["objects"][0]["mesh"] = (dir_ / "degenerate.glb").string();
    expect_error("--scene " + write_scene().string(), "UV");
}

TEST_F(CaptureBadInput, NoVulkanDevice) {
    // Without validation: the loader itself reports the missing driver through the debug messenger.
    expect_error("", "Vulkan", "VK_DRIVER_FILES=/nonexistent/icd.json VK_ICD_FILENAMES=/nonexistent/icd.json", false);
}

TEST_F(CaptureBadInput, BadFrameSize) { expect_error("--size 0x10", "--size"); }

TEST(Capture, DefaultSceneRendersWithoutValidationMessagesAndPrintsTimings) {
    const fs::path out = fs::path(SKIN_TEST_OUTPUT) / "capture-default.png";
    const fs::path exr = fs::path(SKIN_TEST_OUTPUT) / "capture-default.exr";
    fs::create_directories(out.parent_path());
    const auto r = run_command(std::string(SKIN_CAPTURE) + " --validation --size 160x120 --irradiance-size 512 --bench 2 --json --out " +
                               out.string() + " --exr " + exr.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
    EXPECT_EQ(j["frames_timed"], 1);
    EXPECT_GE(j["passes"].size(), 6u);  // shadow, irradiance, >= 2 blur passes, final, tonemap
    EXPECT_TRUE(fs::exists(out));
    EXPECT_TRUE(fs::exists(exr));
}

// Argument errors (src/cli/cli.h): unknown flag, bad enum value, missing value, bad numbers.
TEST_F(CaptureBadInput, ArgumentErrorsAreOneLineExitOne) {
    expect_error("--bogus", "--bogus");
    expect_error("--method foo", "--method");
    expect_error("--method auto --error-budget 0", "--error-budget");
    expect_error("--method auto --error-budget nan", "--error-budget");
    expect_error("--method auto --error-budget 2", "fraction");  // 2 % is 0.02
    expect_error("--scene", "--scene");  // missing value
    expect_error("--bench -1", "--bench");
    expect_error("--bench abc", "--bench");
    expect_error("--irradiance-size 4294967296", "--irradiance-size");
    expect_error("--irradiance-size -1", "--irradiance-size");
    for (const char* e : {"abc", "nan", "inf", "-1", "0"}) expect_error(std::string("--exposure ") + e, "--exposure");
    expect_error("--size 99999999999999999999999x1", "--size: expected WxH with 1..16384");
    expect_error("--size 0x10", "--size");
    expect_error("--size 64x", "--size");
    expect_error("--device 99999999999999999999999", "--device '99999999999999999999999'");
}

// A frame whose images would need more GPU memory than the budget is refused before allocating.
TEST_F(CaptureBadInput, FrameBeyondTheMemoryBudgetIsRefused) {
    expect_error("--size 16384x16384 --method off", "GPU memory");
}

// Shadow maps beyond kMaxShadowMapBytes (four 8192^2 depth maps = 1 GiB) are refused up front.
TEST_F(CaptureBadInput, ShadowMapsBeyondTheLimitAreRefused) {
    nlohmann::json light = {{"type", "directional"}, {"direction", {0, -1, -1}}, {"cast_shadows", true}, {"shadow_map_size", 8192}};
    scene_["lights"] = {light, light, light, light};
    expect_error("--scene " + write_scene().string(), "shadow maps need 1024 MiB, more than the limit of 512 MiB");
}

// Two objects with one name would share their atlases in the plan: refused.
TEST_F(CaptureBadInput, DuplicateObjectNamesAreRefused) {
    scene_["objects"][0]["name"] = "slab";
    scene_["objects"].push_back(scene_["objects"][0]);
    expect_error("--scene " + write_scene().string(), "is already used by objects[0]");
}

// /dev/zero as the scene itself (mesh, texture and profile fields: tests/scene).
TEST_F(CaptureBadInput, DevZeroAsSceneIsRefused) { expect_error("--scene /dev/zero", "not a regular file"); }

// Shutdown order: with best-practices validation on, no object may still reference freed memory
// (gpu::Buffer and gpu::Image used to free their memory before the buffer or image: 18 "[ CHASSIS ]
// VkBuffer ... freed memory" warnings on the default scene). Other best-practice hints (small
// allocations) are performance advice and are not counted here.
TEST(CaptureShutdown, NoObjectOutlivesItsMemoryUnderBestPractices) {
    const fs::path out = fs::path(SKIN_TEST_OUTPUT) / "best-practices.png";
    for (const char* scene : {"default.json", "slab.json", "sphere.json"}) {
        const auto r = run_command("VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_BEST_PRACTICES_EXT " + std::string(SKIN_CAPTURE) +
                                   " --validation --size 64x48 --scene " + SKIN_SOURCE_DIR + "/assets/scenes/" + scene +
                                   " --out " + out.string());
        EXPECT_NE(r.output.find("frame (GPU)"), std::string::npos) << scene << ": did not render\n" << r.output;
        EXPECT_EQ(r.output.find("CHASSIS"), std::string::npos) << scene << "\n" << r.output;
        EXPECT_EQ(r.output.find("freed"), std::string::npos) << scene << "\n" << r.output;
    }
}
