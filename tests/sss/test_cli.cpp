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

TEST(Cli, BadSamplesEtaAndCaps) {
    // Photon counts: negative, fractional, overflowing (exponent, 2^64 - 1, beyond the cap).
    for (const char* n : {"-5", "2.5", "1e30", "18446744073709551615", "99999999999", "0", "12abc"}) {
        expect_one_line_error(std::string("mc --albedo 0.5 --samples '") + n + "'", "samples");
        expect_one_line_error(std::string("fit --material skin1 --model mc --samples '") + n + "' --gaussians 3 --out /dev/null", "samples");
    }
    // eta < 1 with total internal reflection at entry: no light enters.
    expect_one_line_error("mc --albedo 0.5 --eta 0.7 --cos-incidence 0.2", "cos-incidence");
    // K above the cap, and too many layers.
    expect_one_line_error("fit --material skin1 --gaussians 17 --out /dev/null", "gaussians");
    expect_one_line_error("fit --material skin1 --gaussians 64 --out /dev/null", "gaussians");
    const auto many = tmp("many.json");
    {
        std::ofstream o(many);
        o << "{\"layers\": [";
        for (int i = 0; i < 5001; ++i) o << "{\"sigma_a\": [1,1,1], \"sigma_s_prime\": [10,10,10], \"thickness_mm\": 0.1},";
        o << "{\"sigma_a\": [1,1,1], \"sigma_s_prime\": [10,10,10], \"semi_infinite\": true}]}";
    }
    expect_one_line_error("fit --layers '" + many.string() + "' --gaussians 3 --out /dev/null", "layers: at most 100");
    // Messages that name the parameter.
    expect_one_line_error("fit --material skin1 --concentration 1e308 --gaussians 3 --out /dev/null", "concentration");
    const auto yes = tmp("yes.json");
    std::ofstream(yes) << R"({"layers": [{"sigma_a": [1,1,1], "sigma_s_prime": [10,10,10], "semi_infinite": "yes"}]})";
    expect_one_line_error("fit --layers '" + yes.string() + "' --gaussians 3 --out /dev/null", "semi_infinite");
    // A binary file as a profile target: the error names the file, never echoes its bytes.
    const auto bin = tmp("binary.json");
    {
        std::ofstream o(bin, std::ios::binary);
        for (int i = 0; i < 256; ++i) o.put(char(i));
    }
    const CliRun r = run("fit --target-profile '" + bin.string() + "' --gaussians 3 --out /dev/null");
    EXPECT_EQ(r.rc, 1);
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_NE(r.out.find("binary.json: json: malformed JSON"), std::string::npos) << r.out;
    for (char ch : r.out) EXPECT_TRUE(ch == '\n' || (ch >= 32 && ch < 127)) << int(ch);
}

TEST(Cli, ListColumnsAreAligned) {
    const CliRun r = run("list");
    ASSERT_EQ(r.rc, 0);
    // Every row has its 2nd..5th columns starting where the header's do, with a blank before.
    std::vector<std::string> lines;
    size_t p = 0;
    while (p < r.out.size()) {
        const size_t e = r.out.find('\n', p);
        lines.push_back(r.out.substr(p, e - p));
        p = e + 1;
    }
    ASSERT_GT(lines.size(), 40u);
    std::vector<size_t> starts;
    for (size_t i = 1; i < lines[0].size(); ++i)
        if (lines[0][i] != ' ' && lines[0][i - 1] == ' ' && (i < 2 || lines[0][i - 2] == ' ')) starts.push_back(i);
    ASSERT_EQ(starts.size(), 4u) << lines[0];
    for (const auto& l : lines)
        for (size_t s : starts) {
            ASSERT_GT(l.size(), s) << l;
            EXPECT_EQ(l[s - 1], ' ') << l;
            EXPECT_NE(l[s], ' ') << l;
        }
}

TEST(Cli, ProfilePrintsSlabTransmittanceAndFitKeepsTheLight) {
    const CliRun r = run("profile --sigma-s-prime 1 --sigma-a 0.05 --eta 1.4 --model multipole --thickness 1 --radii 0.1,1");
    ASSERT_EQ(r.rc, 0) << r.out;
    EXPECT_NE(r.out.find("r_mm,R_r,R_g,R_b,T_r,T_g,T_b"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("total_transmittance,"), std::string::npos) << r.out;
    // The thin-top-layer stack (three-layer skin with a 0.01 mm epidermis) keeps the light at K = 6.
    const auto thin = tmp("thin.json");
    std::ofstream(thin) << R"({"layers": [
      {"name": "epidermis", "thickness_mm": 0.01, "eta": 1.4, "sigma_a": [2.1, 2.1, 5.0], "sigma_s_prime": [48, 60, 65]},
      {"name": "upper dermis", "thickness_mm": 0.2, "eta": 1.4, "sigma_a": [0.16, 0.19, 0.30], "sigma_s_prime": [32, 40, 46]},
      {"name": "bloody dermis", "semi_infinite": true, "eta": 1.4, "sigma_a": [0.085, 1.0, 25.0], "sigma_s_prime": [4.5, 4.7, 4.8]}]})";
    const auto out = tmp("thin-fit.json");
    const CliRun f = run("fit --layers '" + thin.string() + "' --gaussians 6 --out '" + out.string() + "'");
    ASSERT_EQ(f.rc, 0) << f.out;
    const auto p = sss::load_profile(out);
    const auto w = p.weight_sum();
    for (int c = 0; c < 3; ++c) {
        std::printf("[cli] thin-top stack K = 6: sum w / R_total channel %d = %.4f\n", c, w[c] / (*p.total_reflectance)[c]);
        EXPECT_GE(w[c] / (*p.total_reflectance)[c], 0.97);
    }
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
    expect_one_line_error("mc --albedo 0.5 --samples -1", "samples");
    expect_one_line_error("mc --albedo 0.5 --seed 99999999999999999999999", "--seed");
    // --help is not an error.
    const CliRun h = run("--help");
    EXPECT_EQ(h.rc, 0) << h.out;
}
