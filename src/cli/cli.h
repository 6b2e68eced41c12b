// Command-line conventions shared by every program (skin-capture, skin-view, sss-fit, and any new
// one such as sss-reference or sss-bench): argument errors are ONE line on stderr,
// "<program>: error: <what>", and exit status 1; --help prints the help and exits 0.
//
// Use it in main() instead of CLI11_PARSE:
//
//     CLI::App app{"my-tool: what it does"};
//     float exposure = 1;
//     app.add_option("--exposure", exposure, "...")->check(cli::PositiveFinite);
//     if (const auto rc = cli::parse(app, argc, argv, "my-tool")) return *rc;
//     try { ... the work ... } catch (const std::exception& e) { cli::print_error("my-tool", e.what()); return 1; }
//
// Numbers: CLI11 already refuses "abc" and out-of-range integers ("4294967296" for a uint32_t).
// It reads "-1" into an unsigned option as 2^N - 1, so add cli::NonNegativeInteger to unsigned
// options; add cli::PositiveFinite / cli::NonNegativeFinite to floating options (CLI11 accepts
// "nan" and "inf"), CLI::Range(lo, hi) to signed integers. Sizes "WxH": cli::parse_size.
// Header-only: programs link only CLI11 (and include src/sss/one_line.h, header-only too).
#pragma once

#include <chrono>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <utility>

#include <CLI/CLI.hpp>

#include "sss/one_line.h"

namespace cli {

using sss::one_line;  // line breaks -> "; " (src/sss/one_line.h, shared with the error types)

// "<program>: error: <message>" on stderr, one line.
inline void print_error(std::string_view program, std::string_view message) {
    std::fprintf(stderr, "%.*s: error: %s\n", int(program.size()), program.data(), one_line(message).c_str());
}

// Parses argv. Returns nothing when the program should go on; otherwise the exit status to return
// from main: 0 after --help (printed to stdout), 1 after an argument error (printed as one line).
inline std::optional<int> parse(CLI::App& app, int argc, const char* const* argv, std::string_view program) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        print_error(program, e.what());
        return 1;
    }
    return std::nullopt;
}
inline std::optional<int> parse(CLI::App& app, int argc, char** argv, std::string_view program) {
    return parse(app, argc, const_cast<const char* const*>(argv), program);
}

// Floating-point option checks (CLI11 reads "nan", "inf" and "-1" as numbers): finite and above
// zero (or at least zero when zero_allowed).
inline CLI::Validator finite_number_check(bool zero_allowed, const char* name) {
    return CLI::Validator(
        [zero_allowed](std::string& s) -> std::string {
            double v = 0;
            try {
                v = std::stod(s);
            } catch (const std::exception&) {
                return "expected a number, got '" + s + "'";
            }
            if (std::isfinite(v) && (v > 0 || (zero_allowed && v == 0))) return std::string();
            return std::string("must be a finite number ") + (zero_allowed ? ">= 0" : "> 0") + ", got '" + s + "'";
        },
        name);
}
inline const CLI::Validator PositiveFinite = finite_number_check(false, "POSITIVE");
inline const CLI::Validator NonNegativeFinite = finite_number_check(true, "NON-NEGATIVE");
// Fractions such as error budgets (0.02 = 2 %): in (0, 1], so "2" meant as 2 % is refused instead
// of read as 200 % (with --method auto that silently drew every object with local diffuse light).
inline const CLI::Validator Fraction(
    [](std::string& s) -> std::string {
        if (auto e = PositiveFinite(s); !e.empty()) return e;
        if (std::stod(s) <= 1) return std::string();
        return "must be a fraction of at most 1 (0.02 = 2 %), got '" + s + "'";
    },
    "FRACTION");

// Unsigned options: digits only (no sign), so "-1" is not read as 2^N - 1.
inline const CLI::Validator NonNegativeInteger(
    [](std::string& s) -> std::string {
        uint64_t v = 0;
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (!s.empty() && s[0] != '-' && ec == std::errc() && end == s.data() + s.size()) return std::string();
        return ec == std::errc::result_out_of_range ? "'" + s + "' is too large" : "expected an integer >= 0, got '" + s + "'";
    },
    "UINT");

// A decimal integer in [lo, hi] (whole string, no sign unless lo < 0), or nothing.
inline std::optional<int64_t> parse_int(std::string_view s, int64_t lo, int64_t hi) {
    int64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size() || s.empty() || v < lo || v > hi) return std::nullopt;
    return v;
}

// "WxH" with 1 <= W, H <= max_side; throws std::runtime_error("<flag>: expected WxH ...") otherwise.
inline std::pair<uint32_t, uint32_t> parse_size(std::string_view s, std::string_view flag, uint32_t max_side = 16384) {
    const auto x = s.find('x');
    const auto fail = [&]() -> std::pair<uint32_t, uint32_t> {
        throw std::runtime_error(std::string(flag) + ": expected WxH with 1.." + std::to_string(max_side) + ", got '" +
                                 std::string(s) + "'");
    };
    if (x == std::string_view::npos) return fail();
    const auto w = parse_int(s.substr(0, x), 1, max_side), h = parse_int(s.substr(x + 1), 1, max_side);
    if (!w || !h) return fail();
    return {uint32_t(*w), uint32_t(*h)};
}

// Long work shows progress. While a program runs, a watcher prints one line on stderr every
// `every` seconds, "<program>: still <stage> (<elapsed> s)", naming the stage the program set last
// (e.g. "rendering frame 3 of 8"). Work that ends sooner prints nothing, so quick runs and error
// exits (the tests time those at under 5 s) keep their one line.
class ProgressNotice {
public:
    explicit ProgressNotice(std::string program, std::chrono::milliseconds every = std::chrono::seconds(10))
        : program_(std::move(program)), every_(every), start_(std::chrono::steady_clock::now()),
          watcher_([this] { watch(); }) {}
    ~ProgressNotice() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            done_ = true;
        }
        wake_.notify_all();
        watcher_.join();
    }
    ProgressNotice(const ProgressNotice&) = delete;
    ProgressNotice& operator=(const ProgressNotice&) = delete;

    void stage(std::string what) {
        std::lock_guard<std::mutex> lock(mutex_);
        stage_ = std::move(what);
    }

private:
    void watch() {
        std::unique_lock<std::mutex> lock(mutex_);
        while (!wake_.wait_for(lock, every_, [this] { return done_; })) {
            const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
            std::fprintf(stderr, "%s: still %s (%.0f s)\n", program_.c_str(), stage_.c_str(), s);
            std::fflush(stderr);
        }
    }

    std::string program_;
    std::chrono::milliseconds every_;
    std::chrono::steady_clock::time_point start_;
    std::mutex mutex_;
    std::condition_variable wake_;
    bool done_ = false;
    std::string stage_ = "starting";
    std::thread watcher_;  // last: starts once the members above exist
};

}  // namespace cli
