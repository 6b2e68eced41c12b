// What every fuzz target checks besides "no crash, no sanitizer report": errors are one line and
// accepted inputs satisfy the loader's own post-conditions. A violation aborts, so libFuzzer keeps
// the input as a crash (turn it into a regression test in tests/scene or tests/sss).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace fuzz {

inline void require(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "fuzz: contract violated: %s\n", what);
        std::abort();
    }
}

inline void require_one_line(std::string_view message) {
    require(!message.empty(), "empty error message");
    require(message.find('\n') == std::string_view::npos && message.find('\r') == std::string_view::npos,
            "error message spans several lines");
}

}  // namespace fuzz
