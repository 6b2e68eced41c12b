// Golden images of the default scene (texture-space on and off), rendered by skin-capture with
// validation on. On failure the actual and a diff image are written to build/test-output/golden/.
// Re-baseline: tools/rebaseline-goldens.sh
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "process.h"
#include "scene/image_io.h"

namespace fs = std::filesystem;

namespace {

constexpr int kMaxChannelDiff = 5;            // per channel, out of 255
constexpr double kMaxFailingFraction = 0.001;  // 0.1 % of pixels

std::vector<std::pair<std::string, std::string>> golden_cases() {
    std::vector<std::pair<std::string, std::string>> cases;
    std::ifstream in(std::string(SKIN_SOURCE_DIR) + "/tests/golden/cases.txt");
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream s(line);
        std::string name, args;
        s >> name;
        std::getline(s, args);
        cases.emplace_back(name, args);
    }
    return cases;
}

class Golden : public ::testing::TestWithParam<std::pair<std::string, std::string>> {};

struct Comparison {
    size_t failing = 0;
    int worst = 0;
    double fraction = 0;
    scene::ImageRgba8 diff;  // white where equal, grey where within tolerance, red where failing
};

Comparison compare(const scene::ImageRgba8& got, const scene::ImageRgba8& expected) {
    Comparison r;
    r.diff = {got.width, got.height, std::vector<uint8_t>(got.rgba.size(), 255)};
    for (size_t p = 0; p < size_t(got.width) * got.height; ++p) {
        int d = 0;
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(got.rgba[4 * p + c]) - int(expected.rgba[4 * p + c])));
        r.worst = std::max(r.worst, d);
        if (d > kMaxChannelDiff) {
            ++r.failing;
            r.diff.rgba[4 * p] = 255;
            r.diff.rgba[4 * p + 1] = r.diff.rgba[4 * p + 2] = 0;
        } else if (d > 0) {
            r.diff.rgba[4 * p] = r.diff.rgba[4 * p + 1] = r.diff.rgba[4 * p + 2] = uint8_t(255 - 40 * d);
        }
    }
    r.fraction = double(r.failing) / (double(got.width) * got.height);
    return r;
}

}  // namespace

TEST(GoldenCases, ListIsNotEmpty) { EXPECT_GE(golden_cases().size(), 2u); }

TEST_P(Golden, MatchesWithinTolerance) {
    const auto& [name, args] = GetParam();
    const fs::path out_dir = fs::path(SKIN_TEST_OUTPUT) / "golden";
    fs::create_directories(out_dir);
    const fs::path actual = out_dir / (name + "-actual.png");
    const auto r = skin_test::run_command(std::string(SKIN_CAPTURE) + " --validation " + args + " --out " + actual.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;

    const fs::path expected_path = fs::path(SKIN_SOURCE_DIR) / "tests/golden" / (name + ".png");
    ASSERT_TRUE(fs::exists(expected_path)) << expected_path << " missing: run tools/rebaseline-goldens.sh";
    const auto expected = scene::read_png(expected_path);
    const auto got = scene::read_png(actual);
    ASSERT_EQ(got.width, expected.width);
    ASSERT_EQ(got.height, expected.height);

    const Comparison c = compare(got, expected);
    if (c.fraction > kMaxFailingFraction) scene::write_png(out_dir / (name + "-diff.png"), c.diff);
    std::printf("%s: worst channel difference %d/255, %zu pixels over %d/255\n", name.c_str(), c.worst, c.failing,
                kMaxChannelDiff);
    EXPECT_LE(c.fraction, kMaxFailingFraction) << name << ": " << c.failing << " pixels differ by more than "
                                               << kMaxChannelDiff << "/255 (worst " << c.worst
                                               << "); actual and diff in " << out_dir;
}

// The tolerance must be able to tell subsurface scattering on from off: otherwise the goldens
// could not catch a broken blur chain.
TEST(GoldenCases, ToleranceSeparatesTextureSpaceFromOff) {
    const fs::path dir = fs::path(SKIN_SOURCE_DIR) / "tests/golden";
    const auto c = compare(scene::read_png(dir / "default-texture.png"), scene::read_png(dir / "default-off.png"));
    std::printf("texture vs off goldens: %.3f %% of pixels over %d/255\n", 100 * c.fraction, kMaxChannelDiff);
    EXPECT_GT(c.fraction, kMaxFailingFraction);  // swapping the two would fail the golden test
}

INSTANTIATE_TEST_SUITE_P(DefaultScene, Golden, ::testing::ValuesIn(golden_cases()),
                         [](const auto& info) {
                             std::string n = info.param.first;
                             for (char& c : n)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return n;
                         });
