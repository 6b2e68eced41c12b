// sss-bench --quick as a test: the reduced sweep on the slab edge, the sphere and the bust, on
// lavapipe with the validation layers on (any message exits 2). Checks that results.csv has every
// expected row and no other, that every error is finite, that results.json agrees, that the
// heat maps and the Pareto plot exist, and one physical ordering: texture-space diffusion with
// the whole profile is closer to the brute-force integral than local diffuse is. Bad input: a
// one-line error and exit 1.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../render/process.h"

namespace fs = std::filesystem;
using skin_test::run_command;

namespace {

using CsvRow = std::map<std::string, std::string>;

std::vector<std::string> split_csv_line(const std::string& line) {
    std::vector<std::string> out{""};
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') out.back() += '"', ++i;
        else if (c == '"') quoted = !quoted;
        else if (c == ',' && !quoted) out.emplace_back();
        else out.back() += c;
    }
    return out;
}

std::vector<CsvRow> read_csv(const fs::path& path) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    const auto header = split_csv_line(line);
    std::vector<CsvRow> rows;
    while (std::getline(in, line)) {
        const auto f = split_csv_line(line);
        EXPECT_EQ(f.size(), header.size()) << line;
        CsvRow r;
        for (size_t i = 0; i < header.size() && i < f.size(); ++i) r[header[i]] = f[i];
        rows.push_back(r);
    }
    return rows;
}

std::string key(const std::string& scene, const std::string& method, const std::string& setting, const std::string& against) {
    return scene + " | " + method + " | " + setting + " | " + against;
}

// The quick sweep, written out: GPU texture-space at K in {6, 1} x irradiance {plan, 256}, the
// 2 % level budget, stretch correction off, transmission off, local diffuse, screen space at K in
// {6, 1}, auto at error budgets 2 % and 6 % (each against brute,
// and against photon tracing where it ran); hierarchical at eps 0.05. The slab's
// marble and the bust's skin1 profiles name their medium, so both have the dipole profile against
// brute, and, where photon tracing ran (the slab), brute and dipole against photon; the sphere's
// published GPU Gems 3 Gaussians have none (skipped, with the reason).
std::set<std::string> expected_rows(const std::set<std::string>& photon_scenes) {
    std::set<std::string> s;
    for (const std::string scene : {"slab-edge", "sphere", "bust"}) {
        // GPU settings against brute, and against photon tracing where it ran.
        std::vector<std::string> against{"brute"};
        if (photon_scenes.count(scene)) against.push_back("photon");
        for (const auto& a : against) {
            for (const std::string k : {"6", "1"})
                for (const std::string irr : {"plan", "256"})
                    s.insert(key(scene, "texture", "K=" + k + " irr=" + irr + " budget=0.5% stretch=on transmission=auto", a));
            s.insert(key(scene, "texture", "K=6 irr=plan budget=2% stretch=on transmission=auto", a));
            s.insert(key(scene, "texture", "K=6 irr=plan budget=0.5% stretch=off transmission=auto", a));
            s.insert(key(scene, "texture", "K=6 irr=plan budget=0.5% stretch=on transmission=off", a));
            s.insert(key(scene, "off", "-", a));
            for (const char* k : {"6", "1"}) s.insert(key(scene, "screen", std::string("K=") + k, a));
            for (const char* e : {"2%", "6%"}) s.insert(key(scene, "auto", std::string("error-budget=") + e, a));
        }
        s.insert(key(scene, "hierarchical", "eps=0.05", "brute"));
        if (scene != "sphere") s.insert(key(scene, "brute", "profile=dipole", "brute"));
        if (photon_scenes.count(scene)) {
            s.insert(key(scene, "brute", "profile=gaussians", "photon"));
            s.insert(key(scene, "brute", "profile=dipole", "photon"));
        }
    }
    return s;
}

}  // namespace

TEST(BenchQuick, EveryRowPresentAndFinite) {
    const fs::path dir = fs::path(SKIN_TEST_OUTPUT) / "bench-quick";
    fs::remove_all(dir);
    const auto r = run_command(std::string(SSS_BENCH) + " --quick --validation --no-cache --out " + dir.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output.find("Validation"), std::string::npos) << r.output;

    const auto rows = read_csv(dir / "results.csv");
    std::set<std::string> got;
    std::map<std::string, CsvRow> by_key;
    for (const auto& row : rows) {
        const auto k = key(row.at("scene"), row.at("method"), row.at("setting"), row.at("against"));
        EXPECT_TRUE(got.insert(k).second) << "duplicate row " << k;
        by_key[k] = row;
        for (const char* col : {"ms", "rel_rms", "p95", "max", "rel_rms_r", "rel_rms_g", "rel_rms_b", "p95_r", "p95_g",
                                "p95_b", "max_r", "max_g", "max_b", "mean_ratio_r", "mean_ratio_g", "mean_ratio_b"}) {
            ASSERT_FALSE(row.at(col).empty()) << k << ": " << col << " is empty";
            const double v = std::stod(row.at(col));
            EXPECT_TRUE(std::isfinite(v) && v >= 0) << k << ": " << col << " = " << row.at(col);
        }
        // 160x90 frames: the slab fills the view, the sphere and the bust cover a few thousand pixels.
        EXPECT_GT(std::stoi(row.at("pixels")), 1000) << k;
        if (row.at("device") != "cpu") {
            EXPECT_FALSE(row.at("ms_final").empty()) << k;
            EXPECT_TRUE(fs::exists(dir / row.at("heatmap"))) << k << ": " << row.at("heatmap");
        }
        if (row.at("method") == "texture" && row.at("against") == "brute") {
            EXPECT_FALSE(row.at("exit_rel_rms").empty()) << k;
        }
    }
    std::ifstream jf(dir / "results.json");
    const auto j = nlohmann::json::parse(jf);
    // Photon tracing: the quick sweep runs it on the slab (marble names its medium, the block is
    // closed); the sphere (no medium) and the bust are skipped, each with its reason.
    std::set<std::string> photon_scenes{"slab-edge", "sphere", "bust"};
    for (const auto& sk : j["skipped"]) {
        EXPECT_FALSE(sk["reason"].get<std::string>().empty());
        if (sk["method"] == "photon") photon_scenes.erase(sk["scene"].get<std::string>());
    }
    EXPECT_EQ(photon_scenes, std::set<std::string>{"slab-edge"}) << j["skipped"].dump();
    const auto want = expected_rows(photon_scenes);
    for (const auto& k : want) EXPECT_TRUE(got.count(k)) << "missing row: " << k;
    for (const auto& k : got) EXPECT_TRUE(want.count(k)) << "unexpected row: " << k;

    // Diffusion with the whole profile is closer to the integral than no diffusion at all.
    for (const std::string scene : {"slab-edge", "sphere", "bust"}) {
        const auto tex = by_key.find(key(scene, "texture", "K=6 irr=plan budget=0.5% stretch=on transmission=auto", "brute"));
        const auto off = by_key.find(key(scene, "off", "-", "brute"));
        if (tex == by_key.end() || off == by_key.end()) continue;
        EXPECT_LT(std::stod(tex->second.at("rel_rms")), std::stod(off->second.at("rel_rms"))) << scene;
    }

    EXPECT_EQ(j["rows"].size(), rows.size());
    EXPECT_TRUE(j["quick"].get<bool>());
    EXPECT_EQ(j["width"].get<int>(), 160);
    EXPECT_EQ(j["cheapest"].size(), 9u);  // 3 scenes x 3 budgets
    EXPECT_TRUE(fs::exists(dir / "pareto.png"));
}

namespace {

void expect_error(const std::string& args, const std::string& needle) {
    const auto r = run_command(std::string(SSS_BENCH) + " --no-cache --no-plot --out " +
                               (fs::path(SKIN_TEST_OUTPUT) / "bench-bad").string() + " " + args);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    std::string text = r.output;
    while (!text.empty() && text.back() == '\n') text.pop_back();
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 0) << "expected one line, got:\n" << r.output;
    EXPECT_EQ(text.rfind("sss-bench: error: ", 0), 0u) << r.output;
    EXPECT_NE(text.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.output;
}

}  // namespace

TEST(BenchBadInput, MissingSceneFile) { expect_error("/nonexistent/nope.json", "nope.json"); }
TEST(BenchBadInput, MalformedSceneFile) {
    const fs::path f = fs::path(SKIN_TEST_OUTPUT) / "bench-bad-scene.json";
    fs::create_directories(f.parent_path());
    std::ofstream(f) << "{\"schema\": \"skin-scene/1\", \"objects\": [";
    expect_error(f.string(), "bench-bad-scene.json");
}
TEST(BenchBadInput, BadSize) { expect_error("--size 12xq", "--size"); }
TEST(BenchBadInput, ZeroFrames) { expect_error("--frames 0", "--frames"); }
TEST(BenchBadInput, UnknownMethod) { expect_error("--methods texture,screen-space", "screen-space"); }
TEST(BenchBadInput, UnknownScene) { expect_error("--scenes bust,teapot", "teapot"); }
TEST(BenchBadInput, BadEpsilon) { expect_error("--epsilons 0.05,-1", "--epsilons"); }
