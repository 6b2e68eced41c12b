// The sss-fit command line: outputs and bad input (one-line error naming the parameter, exit 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "sss/profile.h"

namespace {
struct CliRun {
    int rc;
    std::string out;  // stdout + stderr
};
CliRun run(const std::string& args) {
    const std::string cmd = std::string("'") + SSS_FIT_EXE + "' " + args + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    std::array<char, 4096> buf{};
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
    const int st = pclose(p);
    return {WEXITSTATUS(st), out};
}
void expect_one_line_error(const std::string& args, const std::string& names) {
    const CliRun r = run(args);
    EXPECT_EQ(r.rc, 1) << args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind("sss-fit: error: ", 0), 0u) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_NE(r.out.find(names), std::string::npos) << r.out;
}
std::filesystem::path tmp(const std::string& name) { return std::filesystem::temp_directory_path() / ("sss_cli_test_" + name); }
}  // namespace

TEST(Cli, BadInput) {
    expect_one_line_error("fit --material unobtainium --gaussians 4 --out /dev/null", "unobtainium");
    expect_one_line_error("fit --sigma-s-prime -1,1,1 --sigma-a 0.1,0.1,0.1 --gaussians 4 --out /dev/null", "sigma-s-prime");
    expect_one_line_error("fit --sigma-s-prime 1,1,1 --sigma-a nan,0.1,0.1 --gaussians 4 --out /dev/null", "sigma-a");
    expect_one_line_error("fit --sigma-s-prime 1,1 --sigma-a 0.1,0.1,0.1 --gaussians 4 --out /dev/null", "sigma-s-prime");
    expect_one_line_error("fit --mix wholemilk:0.5,espresso:0.4 --gaussians 4 --out /dev/null", "mix");
    expect_one_line_error("fit --material skin1 --eta nan --gaussians 4 --out /dev/null", "eta");
    expect_one_line_error("fit --material skin1 --eta -1 --gaussians 4 --out /dev/null", "eta");
    expect_one_line_error("fit --material skin1 --gaussians 0 --out /dev/null", "gaussians");
    expect_one_line_error("fit --material skin1 --model wrong --gaussians 3 --out /dev/null", "model");
    expect_one_line_error("mc --albedo 1.5", "albedo");
    expect_one_line_error("mc --albedo 0.5 --cos-incidence 0", "cos-incidence");
    const auto bad = tmp("bad.json");
    std::ofstream(bad) << "{\"layers\": [ {\"sigma_a\": [1, 2, 3], ";
    expect_one_line_error("fit --layers '" + bad.string() + "' --gaussians 3 --out /dev/null", "malformed");
    const auto neg = tmp("neg.json");
    std::ofstream(neg) << R"({"layers": [{"sigma_a": [1,1,1], "sigma_s_prime": [10,10,10], "thickness_mm": 0.1},
                                    {"sigma_a": [1,-1,1], "sigma_s_prime": [10,10,10], "semi_infinite": true}]})";
    expect_one_line_error("fit --layers '" + neg.string() + "' --gaussians 3 --out /dev/null", "layers[1].sigma_a");
    expect_one_line_error("fit --layers /nonexistent/layers.json --gaussians 3 --out /dev/null", "layers.json");
}

TEST(Cli, FitWritesAValidProfile) {
    const auto out = tmp("skin1.json");
    const CliRun r = run("fit --material skin1 --gaussians 4 --out '" + out.string() + "'");
    ASSERT_EQ(r.rc, 0) << r.out;
    const sss::DiffusionProfile p = sss::load_profile(out);
    EXPECT_EQ(p.gaussians.size(), 4u);
    ASSERT_TRUE(p.total_reflectance && p.fit_error);
    EXPECT_NEAR((*p.total_reflectance)[0], 0.436, 6e-4);
    EXPECT_LE((*p.fit_error)[0], 0.02);
    EXPECT_EQ(p.source["material"], "Skin1");
    EXPECT_EQ(p.eta, 1.3);
}

TEST(Cli, ProfileMcAndList) {
    CliRun r = run("profile --material wholemilk --radii 0,0.5,1 --json");
    ASSERT_EQ(r.rc, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["R"].size(), 3u);
    EXPECT_NEAR(j["total_reflectance"][0].get<double>(), 0.908, 6e-4);
    r = run("mc --albedo 0.9 --samples 20000 --seed 7 --json");
    ASSERT_EQ(r.rc, 0) << r.out;
    const auto m = nlohmann::json::parse(r.out);
    for (const char* k : {"total_reflectance", "standard_error", "samples", "seconds"}) EXPECT_TRUE(m.contains(k)) << k;
    r = run("list");
    ASSERT_EQ(r.rc, 0);
    EXPECT_NE(r.out.find("wholemilk"), std::string::npos);
    EXPECT_NE(r.out.find("espresso"), std::string::npos);
}

// Argument errors through the shared CLI helper (src/cli/cli.h): one line, exit 1.
TEST(Cli, ArgumentErrorsAreOneLineExitOne) {
    expect_one_line_error("--bogus", "subcommand");
    expect_one_line_error("fit --material skin1 --gaussians 3 --out /dev/null --bogus", "--bogus");
    expect_one_line_error("frobnicate", "subcommand");
    expect_one_line_error("fit --material skin1 --out /dev/null --gaussians", "--gaussians");  // missing value
    expect_one_line_error("fit --material skin1 --out /dev/null --gaussians abc", "--gaussians");
    expect_one_line_error("fit --material skin1 --out /dev/null --gaussians 4294967296", "--gaussians");
    expect_one_line_error("report --material skin1 --irradiance-size 4294967296", "--irradiance-size");
    expect_one_line_error("mc --albedo 0.5 --samples -1", "--samples");
    expect_one_line_error("mc --albedo 0.5 --seed 99999999999999999999999", "--seed");
    // --help is not an error.
    const CliRun h = run("--help");
    EXPECT_EQ(h.rc, 0) << h.out;
}
