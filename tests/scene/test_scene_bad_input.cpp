// Bad input: each a one-line SceneError naming file, field and problem.
#include <gtest/gtest.h>

#include "scene/image_io.h"
#include "scene/procedural_meshes.h"
#include "scene/scene_loader.h"
#include "test_scene_helpers.h"

using namespace scene;
namespace fs = std::filesystem;

namespace {

const std::string kProfile = fs::path(SKIN_SOURCE_ASSETS) / "profiles/skin-gpugems3.json";

std::string object_scene(const std::string& mesh, const std::string& material) {
    return R"({"schema": "skin-scene/1", "objects": [{"mesh": )" + mesh + R"(, "material": )" + material + "}]}";
}

// Writes `scene` to dir/scene.json and returns the message of the SceneError loading it throws.
std::string load_error(const fs::path& dir, const std::string& scene) {
    scene_test::write_text(dir / "scene.json", scene);
    try {
        load_scene_file(dir / "scene.json");
    } catch (const SceneError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected a SceneError for: " << scene;
    return "";
}

std::string profile_json(const std::string& variance, const std::string& weights) {
    return R"({"schema": "sss-profile/1", "units": "mm", "eta": 1.4, "gaussians": [{"variance_mm2": )" + variance +
           R"(, "weights": )" + weights + "}]}";
}

const std::string kSphere = R"({"procedural": "sphere", "segments": 8})";

}  // namespace

TEST(SceneBadInput, MissingGltf) {
    const auto dir = scene_test::temp_dir("missing-gltf");
    const std::string msg = load_error(dir, object_scene(R"("meshes/nope.glb")", "{}"));
    scene_test::expect_one_line_naming(msg, {"scene.json", "objects[0].mesh", "cannot open meshes/nope.glb"});
}

TEST(SceneBadInput, CorruptGltf) {
    const auto dir = scene_test::temp_dir("corrupt-gltf");
    scene_test::write_text(dir / "bad.glb", std::string("glTF\x02\0\0\0garbage garbage garbage", 31));
    const std::string msg = load_error(dir, object_scene(R"("bad.glb")", "{}"));
    scene_test::expect_one_line_naming(msg, {"scene.json: objects[0].mesh", "bad.glb", "not a valid glTF"});
    // Direct load: names the file too.
    try {
        load_gltf_mesh(dir / "bad.glb", false);
        FAIL();
    } catch (const SceneError& e) {
        scene_test::expect_one_line_naming(e.what(), {"bad.glb", "not a valid glTF"});
    }
}

TEST(SceneBadInput, MissingTexture) {
    const auto dir = scene_test::temp_dir("missing-texture");
    const std::string msg = load_error(dir, object_scene(kSphere, R"({"albedo_texture": "tex/skin.png"})"));
    scene_test::expect_one_line_naming(msg, {"scene.json: objects[0].material.albedo_texture", "cannot open tex/skin.png"});
}

TEST(SceneBadInput, CorruptTexture) {
    const auto dir = scene_test::temp_dir("corrupt-texture");
    scene_test::write_text(dir / "n.png", "not a png at all");
    const std::string msg = load_error(dir, object_scene(kSphere, R"({"normal_texture": "n.png"})"));
    scene_test::expect_one_line_naming(msg, {"scene.json: objects[0].material.normal_texture", "n.png"});
}

TEST(SceneBadInput, MalformedSceneJson) {
    const auto dir = scene_test::temp_dir("malformed-scene");
    const std::string msg = load_error(dir, R"({"schema": "skin-scene/1", "objects": [ )");
    scene_test::expect_one_line_naming(msg, {"scene.json", "malformed JSON"});
}

TEST(SceneBadInput, UnknownKeyWrongTypeAndRange) {
    const auto dir = scene_test::temp_dir("fields");
    scene_test::expect_one_line_naming(load_error(dir, object_scene(kSphere, R"({"rougness": 0.3})")),
                                       {"objects[0].material", "unknown key \"rougness\""});
    scene_test::expect_one_line_naming(load_error(dir, object_scene(kSphere, R"({"roughness": "0.3"})")),
                                       {"objects[0].material.roughness", "expected a number"});
    scene_test::expect_one_line_naming(load_error(dir, object_scene(kSphere, R"({"roughness": 0})")),
                                       {"objects[0].material.roughness", "(0, 1]"});
    scene_test::expect_one_line_naming(load_error(dir, object_scene(kSphere, R"({"pre_scatter_mix": 1.5})")),
                                       {"objects[0].material.pre_scatter_mix", "[0, 1]"});
    scene_test::expect_one_line_naming(load_error(dir, object_scene(kSphere, R"({"eta": -1})")),
                                       {"objects[0].material.eta", "> 0"});
    scene_test::expect_one_line_naming(
        load_error(dir, R"({"schema": "skin-scene/1", "lights": [{"type": "directional", "direction": [0, -1, 0],
                     "cast_shadows": true, "shadow_map_size": 1000}], "objects": [{"mesh": {"procedural": "sphere"}}]})"),
        {"lights[0].shadow_map_size", "power of two"});
    scene_test::expect_one_line_naming(
        load_error(dir, R"({"schema": "skin-scene/1", "lights": [{"type": "directional", "direction": [0, -1, 0],
                     "intensity": -2}], "objects": [{"mesh": {"procedural": "sphere"}}]})"),
        {"lights[0].intensity", ">= 0"});
    scene_test::expect_one_line_naming(
        load_error(dir, R"({"schema": "skin-scene/1", "objects": [{"mesh": {"procedural": "sphere"}, "world_units_per_mm": 0}]})"),
        {"objects[0].world_units_per_mm", "> 0"});
    // JSON has no NaN/Inf literals; 1e999 overflows to Inf when parsed.
    scene_test::expect_one_line_naming(
        load_error(dir, R"({"schema": "skin-scene/1", "objects": [{"mesh": {"procedural": "sphere"}, "world_units_per_mm": 1e999}]})"),
        {"scene.json", "1e999"});
    scene_test::expect_one_line_naming(load_error(dir, R"({"schema": "skin-scene/2", "objects": []})"),
                                       {"schema", "skin-scene/1"});
}

TEST(SceneBadInput, MissingProfile) {
    const auto dir = scene_test::temp_dir("missing-profile");
    const std::string msg = load_error(dir, object_scene(kSphere, R"({"profile": "../profiles/nope.json"})"));
    scene_test::expect_one_line_naming(msg, {"scene.json: objects[0].material.profile: cannot open ../profiles/nope.json"});
}

TEST(SceneBadInput, MalformedProfileJson) {
    const auto dir = scene_test::temp_dir("malformed-profile");
    scene_test::write_text(dir / "p.json", R"({"schema": "sss-profile/1", "units": "mm", )");
    const std::string msg = load_error(dir, object_scene(kSphere, R"({"profile": "p.json"})"));
    scene_test::expect_one_line_naming(msg, {"scene.json: objects[0].material.profile", "p.json", "malformed JSON"});
}

TEST(SceneBadInput, NegativeNanInfProfileNumbers) {
    const auto dir = scene_test::temp_dir("bad-profile-numbers");
    struct Case {
        std::string variance, weights, field;
    };
    for (const Case& c : {Case{"-0.5", "[0.2, 0.3, 0.4]", "variance_mm2"}, Case{"1e999", "[0.2, 0.3, 0.4]", "1e999"},
                          Case{"0.5", "[-0.2, 0.3, 0.4]", "weights"}, Case{"0.5", "[0.2, 1e999, 0.4]", "1e999"},
                          Case{"NaN", "[0.2, 0.3, 0.4]", "malformed JSON"}}) {
        SCOPED_TRACE(c.variance + " " + c.weights);
        scene_test::write_text(dir / "p.json", profile_json(c.variance, c.weights));
        const std::string msg = load_error(dir, object_scene(kSphere, R"({"profile": "p.json"})"));
        scene_test::expect_one_line_naming(msg, {"scene.json: objects[0].material.profile", "p.json", c.field});
    }
}

TEST(SceneBadInput, ZeroAreaUvTriangleInGltf) {
    const auto dir = scene_test::temp_dir("zero-uv");
    Mesh m = make_slab(10.0f, 10.0f, 0.0f, {1.0f, 1.0f}, 2);
    m.vertices[m.indices[5 * 3 + 2]].uv = m.vertices[m.indices[5 * 3]].uv;  // triangle 5 collapses in UV
    write_glb(m, dir / "flat.glb");
    const std::string profile = "\"" + kProfile + "\"";
    const std::string msg = load_error(dir, object_scene(R"("flat.glb")", "{\"profile\": " + profile + "}"));
    scene_test::expect_one_line_naming(msg, {"scene.json: objects[0].mesh", "triangle 5", "zero UV area"});
    // Without a profile the atlas is not needed, so the same mesh loads.
    scene_test::write_text(dir / "ok.json", object_scene(R"("flat.glb")", "{}"));
    EXPECT_NO_THROW(load_scene_file(dir / "ok.json"));
}

TEST(SceneBadInput, MissingSceneAndImageFiles) {
    try {
        load_scene_file("/nonexistent/scene.json");
        FAIL();
    } catch (const SceneError& e) {
        scene_test::expect_one_line_naming(e.what(), {"/nonexistent/scene.json", "cannot open"});
    }
    EXPECT_THROW(read_png("/nonexistent/a.png"), SceneError);
    EXPECT_THROW(read_exr("/nonexistent/a.exr"), SceneError);
    EXPECT_THROW(write_png("/nonexistent/dir/a.png", ImageRgba8{1, 1, {0, 0, 0, 255}}), SceneError);
}
