// Golden images of the default scene (texture-space on and off), rendered by skin-capture with
// validation on. On failure the actual and a diff image are written to build/test-output/golden/.
// Re-baseline: tools/rebaseline-goldens.sh
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "process.h"
#include "render/image_io.h"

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
    const auto expected = render::read_png(expected_path);
    const auto got = render::read_png(actual);
    ASSERT_EQ(got.width, expected.width);
    ASSERT_EQ(got.height, expected.height);

    render::ImageRgba8 diff{got.width, got.height, std::vector<uint8_t>(got.rgba.size(), 255)};
    size_t failing = 0, worst = 0;
    for (size_t p = 0; p < size_t(got.width) * got.height; ++p) {
        int d = 0;
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(got.rgba[4 * p + c]) - int(expected.rgba[4 * p + c])));
        worst = std::max(worst, size_t(d));
        if (d > kMaxChannelDiff) {
            ++failing;
            diff.rgba[4 * p] = 255;
            diff.rgba[4 * p + 1] = diff.rgba[4 * p + 2] = 0;  // red where the tolerance fails
        } else if (d > 0) {
            diff.rgba[4 * p] = diff.rgba[4 * p + 1] = diff.rgba[4 * p + 2] = uint8_t(255 - 40 * d);
        }
    }
    const double fraction = double(failing) / (double(got.width) * got.height);
    if (fraction > kMaxFailingFraction) render::write_png(out_dir / (name + "-diff.png"), diff);
    EXPECT_LE(fraction, kMaxFailingFraction) << name << ": " << failing << " pixels differ by more than "
                                             << kMaxChannelDiff << "/255 (worst " << worst << "); actual and diff in "
                                             << out_dir;
}

INSTANTIATE_TEST_SUITE_P(DefaultScene, Golden, ::testing::ValuesIn(golden_cases()),
                         [](const auto& info) {
                             std::string n = info.param.first;
                             for (char& c : n)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return n;
                         });
