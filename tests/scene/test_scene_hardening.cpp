// Hardening regression tests (issue 11): hostile or careless inputs to every loader end in one
// clear line within 5 s, never a crash, an endless read or a silent acceptance. Each glTF here is
// written by the test itself (one triangle, buffer as a base64 data: URI) and then broken in one
// way; the sanitizer build (tools/test.sh --sanitize) runs the same tests under ASan + UBSan.
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <OpenImageIO/imageio.h>

#include "scene/image_io.h"
#include "scene/limits.h"
#include "scene/scene_loader.h"
#include "sss/diffusion.h"
#include "sss/profile.h"
#include "test_scene_helpers.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string base64(const std::vector<uint8_t>& in) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < in.size(); i += 3) {
        const uint32_t n = uint32_t(in[i]) << 16 | (i + 1 < in.size() ? uint32_t(in[i + 1]) << 8 : 0) |
                           (i + 2 < in.size() ? uint32_t(in[i + 2]) : 0);
        out += k[n >> 18 & 63];
        out += k[n >> 12 & 63];
        out += i + 1 < in.size() ? k[n >> 6 & 63] : '=';
        out += i + 2 < in.size() ? k[n & 63] : '=';
    }
    return out;
}

// One triangle: positions (36 bytes) then UVs (24 bytes) then uint16 indices (6 bytes) in one buffer.
json triangle_gltf() {
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, uv[6] = {0, 0, 1, 0, 0, 1};
    const uint16_t idx[3] = {0, 1, 2};
    std::vector<uint8_t> bytes(68, 0);
    std::memcpy(bytes.data(), pos, 36);
    std::memcpy(bytes.data() + 36, uv, 24);
    std::memcpy(bytes.data() + 60, idx, 6);
    json g;
    g["asset"] = {{"version", "2.0"}};
    g["buffers"] = json::array({{{"byteLength", 68}, {"uri", "data:application/octet-stream;base64," + base64(bytes)}}});
    g["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
                                    {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 24}},
                                    {{"buffer", 0}, {"byteOffset", 60}, {"byteLength", 6}}});
    g["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                                   {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
                                  {{"bufferView", 1}, {"componentType", 5126}, {"count", 3}, {"type", "VEC2"}},
                                  {{"bufferView", 2}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}}});
    g["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}}},
                                                             {"indices", 2}, {"mode", 4}}})}}});
    g["nodes"] = json::array({{{"mesh", 0}}});
    g["scenes"] = json::array({{{"nodes", {0}}}});
    g["scene"] = 0;
    return g;
}

// Runs `load`, which must throw a one-line error naming every `parts`, within 5 s.
template <class Error = scene::SceneError>
void expect_refused(const std::function<void()>& load, std::initializer_list<std::string> parts) {
    const auto t0 = std::chrono::steady_clock::now();
    std::string message;
    try {
        load();
        ADD_FAILURE() << "accepted; expected an error naming " << *parts.begin();
        return;
    } catch (const Error& e) {
        message = e.what();
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(s, 5.0) << message;
    scene_test::expect_one_line_naming(message, parts);
}

class GltfHardening : public ::testing::Test {
protected:
    void SetUp() override { dir_ = scene_test::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
    fs::path write(const json& g, const std::string& name = "mesh.gltf") {
        scene_test::write_text(dir_ / name, g.dump());
        return dir_ / name;
    }
    void expect_gltf_refused(const json& g, std::initializer_list<std::string> parts) {
        const fs::path p = write(g);
        expect_refused([&] { scene::load_gltf_mesh(p, false); }, parts);
    }
    fs::path dir_;
};

}  // namespace

TEST_F(GltfHardening, TheUnbrokenTriangleLoads) {
    const scene::Mesh m = scene::load_gltf_mesh(write(triangle_gltf()), false);
    ASSERT_EQ(m.vertices.size(), 3u);
    ASSERT_EQ(m.indices.size(), 3u);
    EXPECT_EQ(m.vertices[1].position, glm::vec3(1, 0, 0));
    EXPECT_EQ(m.vertices[2].uv, glm::vec2(0, 1));
}

// count = 2^61 + 1: stride (12) * (count - 1) wraps to 0 in 64 bits, so an unchecked end test passes.
TEST_F(GltfHardening, AccessorCountOverflowIsRefused) {
    json g = triangle_gltf();
    g["accessors"][0]["count"] = (uint64_t(1) << 62) / 3 * 2 + 1;  // 12 * (count - 1) = 2^65 -> wraps
    expect_gltf_refused(g, {"mesh.gltf", "POSITION", "run past the end of buffer view 0"});
    g = triangle_gltf();
    g["accessors"][1]["count"] = uint64_t(1) << 61;  // 8 * (count - 1) + 8 = 2^64 -> wraps to 0
    expect_gltf_refused(g, {"TEXCOORD_0", "run past the end"});
}

TEST_F(GltfHardening, AccessorAndViewOffsetOverflowIsRefused) {
    json g = triangle_gltf();
    g["accessors"][0]["byteOffset"] = std::numeric_limits<uint64_t>::max() - 7;  // offset + 36 wraps
    expect_gltf_refused(g, {"mesh.gltf"});
    g = triangle_gltf();
    g["bufferViews"][0]["byteOffset"] = std::numeric_limits<uint64_t>::max() - 3;
    expect_gltf_refused(g, {"mesh.gltf"});
    g = triangle_gltf();
    g["accessors"][0]["byteOffset"] = 4;  // 4 + 36 > 36: one element past its view
    expect_gltf_refused(g, {"POSITION", "run past the end of buffer view 0"});
    g = triangle_gltf();
    g["bufferViews"][0]["byteLength"] = 1000;  // view longer than its 68-byte buffer
    expect_gltf_refused(g, {"mesh.gltf"});
}

TEST_F(GltfHardening, ComponentTypesNormalizationAndSparseAreChecked) {
    json g = triangle_gltf();
    g["accessors"][0]["componentType"] = 5121;  // POSITION as UNSIGNED_BYTE
    expect_gltf_refused(g, {"POSITION", "UNSIGNED_BYTE", "not allowed"});
    g = triangle_gltf();
    g["accessors"][1]["componentType"] = 5123;  // TEXCOORD_0 UNSIGNED_SHORT without normalized
    g["accessors"][1]["count"] = 3;
    expect_gltf_refused(g, {"TEXCOORD_0", "must be normalized"});
    g = triangle_gltf();
    g["accessors"][2]["componentType"] = 5126;  // float indices
    expect_gltf_refused(g, {"indices", "FLOAT", "not an index type"});
    g = triangle_gltf();
    g["accessors"][0]["sparse"] = {{"count", 1},
                                   {"indices", {{"bufferView", 2}, {"componentType", 5123}}},
                                   {"values", {{"bufferView", 0}}}};
    expect_gltf_refused(g, {"POSITION", "sparse accessors are not supported"});
    g = triangle_gltf();
    g["bufferViews"][0]["byteStride"] = 4;  // smaller than a VEC3 of floats
    expect_gltf_refused(g, {"POSITION"});
}

TEST_F(GltfHardening, IndicesAndReferencesAreRangeChecked) {
    json g = triangle_gltf();
    std::vector<uint8_t> bytes(68, 0);
    g["accessors"][2]["count"] = 3;
    g["meshes"][0]["primitives"][0]["indices"] = 7;  // no accessor 7
    expect_gltf_refused(g, {"mesh.gltf", "indices"});  // tinygltf's own check, or ours
    g = triangle_gltf();
    g["bufferViews"][2]["buffer"] = 3;  // no buffer 3
    expect_gltf_refused(g, {"mesh.gltf"});
    g = triangle_gltf();
    g["nodes"][0]["children"] = {5};
    expect_gltf_refused(g, {"node 5 does not exist"});
    // An index past the vertex count: rewrite the index buffer to (0, 1, 65535).
    g = triangle_gltf();
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, uv[6] = {0, 0, 1, 0, 0, 1};
    const uint16_t idx[3] = {0, 1, 65535};
    std::memcpy(bytes.data(), pos, 36);
    std::memcpy(bytes.data() + 36, uv, 24);
    std::memcpy(bytes.data() + 60, idx, 6);
    g["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(bytes);
    expect_gltf_refused(g, {"index 65535 out of range (3 vertices)"});
}

TEST_F(GltfHardening, UnsupportedFormatsGetTheirOwnMessage) {
    json g = triangle_gltf();
    g["meshes"][0]["primitives"][0]["mode"] = 5;
    expect_gltf_refused(g, {"triangle strips are not supported"});
    g["meshes"][0]["primitives"][0]["mode"] = 6;
    expect_gltf_refused(g, {"triangle fans are not supported"});
    g = triangle_gltf();
    g["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    g["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    g["meshes"][0]["primitives"][0]["extensions"] = {{"KHR_draco_mesh_compression", {{"bufferView", 0}, {"attributes", {{"POSITION", 0}}}}}};
    expect_gltf_refused(g, {"Draco", "not supported"});
    expect_gltf_refused(json{{"asset", {{"version", "1.0"}}}, {"meshes", json::object()}}, {"glTF 1.0 is not supported"});
    // GLB container of version 1.
    std::string glb1("glTF\x01\x00\x00\x00\x14\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00", 20);
    scene_test::write_text(dir_ / "old.glb", glb1);
    expect_refused([&] { scene::load_gltf_mesh(dir_ / "old.glb", false); }, {"old.glb", "glTF 1.0 is not supported"});
}

// 24 levels, each node listing the next one twice: 2^24 paths to the one mesh node.
TEST_F(GltfHardening, ExpandingNodeDagIsRefusedQuickly) {
    json g = triangle_gltf();
    g["nodes"] = json::array();
    for (int i = 0; i < 24; ++i) g["nodes"].push_back({{"children", {i + 1, i + 1}}});
    g["nodes"].push_back({{"mesh", 0}});
    expect_gltf_refused(g, {"mesh.gltf", "more than"});
    // A cycle is refused by depth.
    g = triangle_gltf();
    g["nodes"] = json::array({{{"children", {1}}}, {{"children", {0}}, {"mesh", 0}}});
    expect_gltf_refused(g, {"deeper than 64"});
}

TEST_F(GltfHardening, NonFiniteOrHugeNodeTransformsAreRefused) {
    json g = triangle_gltf();
    g["nodes"][0]["scale"] = {1e38, 1e38, 1e38};
    expect_gltf_refused(g, {"nodes[0].scale", "within +-1e9"});
}

// --- /dev/zero (and other non-regular files) as every kind of input -----------------------------

TEST(InputFiles, DevZeroIsRefusedAsEveryInputKind) {
    if (!fs::exists("/dev/zero")) GTEST_SKIP() << "no /dev/zero";
    const auto dir = scene_test::temp_dir("devzero");
    expect_refused([] { scene::load_scene_file("/dev/zero"); }, {"/dev/zero", "not a regular file", "scene file"});
    expect_refused([] { scene::load_gltf_mesh("/dev/zero", false); }, {"/dev/zero", "not a regular file", "glTF file"});
    expect_refused([] { scene::load_image8("/dev/zero", true); }, {"/dev/zero", "not a regular file", "image file"});
    expect_refused<sss::Error>([] { sss::load_profile("/dev/zero"); }, {"/dev/zero", "not a regular file", "profile file"});
    expect_refused<sss::Error>([] { sss::load_layer_file("/dev/zero"); }, {"/dev/zero", "not a regular file", "layer file"});
    // The same through a scene: mesh, texture and profile fields.
    const std::string head = R"({"schema": "skin-scene/1", "objects": [{"mesh": )";
    const std::pair<std::string, std::string> cases[] = {
        {head + R"("/dev/zero"}]})", "objects[0].mesh"},
        {head + R"({"procedural": "sphere"}, "material": {"albedo_texture": "/dev/zero"}}]})", "albedo_texture"},
        {head + R"({"procedural": "sphere"}, "material": {"normal_texture": "/dev/zero"}}]})", "normal_texture"},
        {head + R"({"procedural": "sphere"}, "material": {"profile": "/dev/zero"}}]})", "material.profile"},
    };
    for (const auto& [text, field] : cases) {
        scene_test::write_text(dir / "scene.json", text);
        expect_refused([&] { scene::load_scene_file(dir / "scene.json"); }, {"scene.json", field, "/dev/zero", "not a regular file"});
    }
}

TEST(InputFiles, OversizedFilesAreRefusedBeforeReading) {
    const auto dir = scene_test::temp_dir("oversized");
    const fs::path big = dir / "big.json";
    scene_test::write_text(big, "{}");
    fs::resize_file(big, scene::kMaxSceneFileBytes + 1);  // sparse: costs no disk
    expect_refused([&] { scene::load_scene_file(big); }, {"big.json", "more than the limit of 16 MiB"});
    expect_refused<sss::Error>([&] { sss::load_profile(big); }, {"big.json", "more than the limit of 16 MiB"});
    expect_refused<sss::Error>([&] { sss::load_layer_file(big.string()); }, {"big.json", "more than the limit of 16 MiB"});
    expect_refused([&] { scene::load_scene_file(dir); }, {"is a directory"});
    expect_refused([&] { scene::load_gltf_mesh(dir, false); }, {"is a directory", "glTF file"});
}

// --- images: the header's size is checked before anything is decoded ----------------------------

namespace {

uint32_t crc32(const uint8_t* p, size_t n) {  // PNG's CRC (ISO 3309), bitwise
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
        c ^= p[i];
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
}

void put_be32(std::string& s, uint32_t v) {
    for (int k = 3; k >= 0; --k) s += char(v >> (8 * k) & 0xFF);
}

// A PNG with a valid IHDR chunk claiming w x h RGBA8 and a truncated, empty IDAT.
std::string png_header(uint32_t w, uint32_t h) {
    std::string s("\x89PNG\r\n\x1a\n", 8);
    std::string ihdr = "IHDR";
    put_be32(ihdr, w);
    put_be32(ihdr, h);
    ihdr += std::string("\x08\x06\x00\x00\x00", 5);
    put_be32(s, 13);
    s += ihdr;
    put_be32(s, crc32(reinterpret_cast<const uint8_t*>(ihdr.data()), ihdr.size()));
    std::string idat = "IDAT";
    put_be32(s, 0);
    s += idat;
    put_be32(s, crc32(reinterpret_cast<const uint8_t*>(idat.data()), idat.size()));
    return s;
}

}  // namespace

TEST(InputFiles, OversizedImageHeaderIsRefusedBeforeDecoding) {
    const auto dir = scene_test::temp_dir("image-header");
    scene_test::write_text(dir / "huge.png", png_header(30000, 30000));
    expect_refused([&] { scene::load_image8(dir / "huge.png", true); }, {"huge.png", "30000x30000", "more than the limit"});
    scene_test::write_text(dir / "wide.png", png_header(20000, 2));
    expect_refused([&] { scene::load_image8(dir / "wide.png", true); }, {"wide.png", "20000x2", "16384 texels a side"});
}

// --- scene values the renderer cannot represent --------------------------------------------------

TEST(SceneHardening, HugeCoordinatesAndScalesAreRefused) {
    const auto parse = [](const std::string& text) { scene::parse_scene_json(text, ".", "scene.json"); };
    expect_refused([&] { parse(R"({"schema": "skin-scene/1", "camera": {"position": [0, 0, 1e300]}, "objects": [{"mesh": {"procedural": "sphere"}}]})"); },
                   {"camera.position[2]", "within +-1e9"});
    expect_refused([&] { parse(R"({"schema": "skin-scene/1", "objects": [{"mesh": {"procedural": "sphere"}, "transform": {"scale": 1e30}}]})"); },
                   {"transform.scale", "within +-1e9"});
    expect_refused([&] { parse(R"({"schema": "skin-scene/1", "objects": [{"mesh": {"procedural": "sphere"}, "transform": {"scale": 1e8}}]})"); },
                   {"transform.scale", "[1e-6, 1e6]"});
    expect_refused([&] { parse(R"({"schema": "skin-scene/1", "camera": {"projection": "orthographic", "ortho_height": 1e-30}, "objects": [{"mesh": {"procedural": "sphere"}}]})"); },
                   {"camera.ortho_height", ">= 1e-06"});
}

TEST(SceneHardening, DuplicateObjectNamesAreRefused) {
    expect_refused([] {
        scene::parse_scene_json(R"({"schema": "skin-scene/1", "objects": [{"name": "a", "mesh": {"procedural": "sphere"}},
                                   {"name": "a", "mesh": {"procedural": "slab"}}]})", ".", "scene.json");
    }, {"scene.json", "objects[1]", "\"a\" is already used by objects[0]"});
}

TEST(SceneHardening, ProceduralMeshesBeyondTheLimitsAreRefusedUpFront) {
    const auto parse = [](const std::string& mesh) {
        scene::parse_scene_json(R"({"schema": "skin-scene/1", "objects": [{"mesh": )" + mesh + "}]}", ".", "scene.json");
    };
    expect_refused([&] { parse(R"({"procedural": "bust", "resolution": 1024})"); }, {"resolution", "[16, 512]"});
    expect_refused([&] { parse(R"({"procedural": "sphere", "segments": 2048})"); }, {"segments", "[4, 1024]"});
}

// Found by fuzz_scene (build-fuzz/artifacts/scene/crash-4602...): a JSON key holding an escaped
// newline ("positio\n") went verbatim into the "unknown key" message, which then had two lines.
// Every SceneError and sss::Error now folds its text onto one line.
TEST(SceneHardening, NewlinesInFileTextStayOnOneLine) {
    expect_refused([] {
        scene::parse_scene_json(R"({"schema": "skin-scene/1", "lights": [{"type": "point", "positio\n\r\n": [0, 0, 0]}],
                                   "objects": [{"mesh": {"procedural": "sphere"}}]})", ".", "scene.json");
    }, {"scene.json", "lights[0]", "unknown key \"positio;"});
    expect_refused([] {
        scene::parse_scene_json(R"({"schema": "skin-scene/1", "objects": [{"name": "a\nb", "mesh": {"procedural": "sphere"}},
                                   {"name": "a\nb", "mesh": {"procedural": "sphere"}}]})", ".", "scene.json");
    }, {"\"a; b\" is already used"});
    EXPECT_EQ(std::string(sss::Error("x\ny\n").what()), "x; y");
}

// --- PNG decoding: libpng with the project's handlers ------------------------------------------------

namespace {

std::string read_bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// Writes a w x h image with `channels` channels of `type` through OpenImageIO (an independent PNG
// writer), a smooth pattern so the zlib stream is not trivial.
void write_oiio_png(const fs::path& p, int w, int h, int channels, OIIO::TypeDesc type) {
    std::vector<uint16_t> v(size_t(w) * h * channels);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c)
                v[(size_t(y) * w + x) * channels + c] = uint16_t((x * 4099 + y * 1031 + c * 20011) % 65536);
    auto out = OIIO::ImageOutput::create(p.string());
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(w, h, channels, type);
    spec.attribute("oiio:UnassociatedAlpha", 1);  // straight alpha, stored as given
    ASSERT_TRUE(out->open(p.string(), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT16, v.data()));
    out->close();
}

}  // namespace

TEST(InputFiles, CorruptPngIsOneLineAndLibpngPrintsNothing) {
    const auto dir = scene_test::temp_dir("corrupt-png");
    write_oiio_png(dir / "good.png", 64, 48, 4, OIIO::TypeDesc::UINT8);
    const std::string good = read_bytes(dir / "good.png");
    const size_t idat = good.find("IDAT");
    ASSERT_NE(idat, std::string::npos);
    std::string truncated = good.substr(0, good.size() / 2);
    std::string bad_crc = good;
    bad_crc[idat + 4 + 10] ^= 0x5A;  // inside IDAT's data: the chunk's CRC no longer matches
    std::string bad_ihdr = good;
    bad_ihdr[12] ^= 0x01;  // the first chunk is no longer IHDR
    const std::pair<const char*, const std::string*> cases[] = {
        {"truncated.png", &truncated}, {"bad-crc.png", &bad_crc}, {"bad-ihdr.png", &bad_ihdr}};
    for (const auto& c : cases) {
        const std::string name = c.first;  // not a structured binding: clang 14 cannot capture those
        SCOPED_TRACE(name);
        scene_test::write_text(dir / name, *c.second);
        testing::internal::CaptureStderr();
        expect_refused([&] { scene::load_image8(dir / name, true); }, {name, "cannot decode image", "PNG"});
        EXPECT_EQ(testing::internal::GetCapturedStderr(), "") << "libpng must not print its own line";
    }
}

TEST(InputFiles, PngDecodingMatchesOpenImageIO) {
    // Grey, grey + alpha, RGB, RGBA, and 16-bit RGB (scaled to 8 bits, no gamma change): the texture
    // loader's libpng path against OpenImageIO's decoding of the same file, expanded to RGBA.
    const auto dir = scene_test::temp_dir("png-formats");
    struct Case { const char* name; int channels; OIIO::TypeDesc type; int tolerance; };
    const Case cases[] = {{"grey.png", 1, OIIO::TypeDesc::UINT8, 0},  {"grey-alpha.png", 2, OIIO::TypeDesc::UINT8, 0},
                          {"rgb.png", 3, OIIO::TypeDesc::UINT8, 0},   {"rgba.png", 4, OIIO::TypeDesc::UINT8, 0},
                          {"rgb16.png", 3, OIIO::TypeDesc::UINT16, 1}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const fs::path p = dir / c.name;
        write_oiio_png(p, 37, 23, c.channels, c.type);
        const scene::Image8 ours = scene::load_image8(p, true);
        OIIO::ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);
        auto in = OIIO::ImageInput::open(p.string(), &config);
        ASSERT_TRUE(in);
        ASSERT_EQ(in->spec().nchannels, c.channels);
        std::vector<uint8_t> ref(size_t(37) * 23 * c.channels);
        ASSERT_TRUE(in->read_image(0, 0, 0, c.channels, OIIO::TypeDesc::UINT8, ref.data()));
        ASSERT_EQ(ours.width, 37);
        ASSERT_EQ(ours.height, 23);
        int worst = 0;
        for (size_t px = 0; px < size_t(37) * 23; ++px) {
            const uint8_t* s = &ref[px * c.channels];
            const uint8_t expect[4] = {s[0], c.channels >= 3 ? s[1] : s[0], c.channels >= 3 ? s[2] : s[0],
                                       uint8_t(c.channels == 4 ? s[3] : c.channels == 2 ? s[1] : 255)};
            for (int k = 0; k < 4; ++k) worst = std::max(worst, std::abs(int(ours.rgba[px * 4 + k]) - int(expect[k])));
        }
        EXPECT_LE(worst, c.tolerance);
    }
}
