// Error messages are one line: every error type of the project (sss::Error, scene::SceneError) and
// every program's error print (src/cli/cli.h) fold the text through here, so a newline inside a
// file's own text (a JSON key with "\n", a library's multi-line message) cannot break the rule.
#pragma once

#include <string>
#include <string_view>

namespace sss {

// Line breaks become "; ", other control characters a space; trailing blanks and separators go.
inline std::string one_line(std::string_view text) {
    std::string s;
    s.reserve(text.size());
    for (char c : text) {
        if (c == '\n' || c == '\r') {
            while (!s.empty() && s.back() == ' ') s.pop_back();
            if (!s.empty() && s.back() != ';') s += "; ";
        } else {
            s += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? ' ' : c;
        }
    }
    while (!s.empty() && (s.back() == ' ' || s.back() == ';')) s.pop_back();
    return s;
}

}  // namespace sss
