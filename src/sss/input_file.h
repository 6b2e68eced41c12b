// Reading an input file with bounds: every loader of the project (scene, profile, layer file,
// glTF, texture probe) reads through here, so a device (/dev/zero), a FIFO, a directory or an
// oversized file is refused with one line naming the limit instead of reading forever.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace sss {

// Largest JSON input (scene, profile, layer file): the biggest shipped one is a few kB.
inline constexpr std::uintmax_t kMaxJsonFileBytes = std::uintmax_t(16) << 20;  // 16 MiB

// Throws sss::Error("<path>: <what>: ...") unless `path` names a regular file (after following
// symbolic links) of at most `max_bytes` bytes. Returns its size.
std::uintmax_t check_input_file(const std::filesystem::path& path, std::string_view what, std::uintmax_t max_bytes);

// check_input_file, then the whole file; a file that grows past the limit while read is refused too.
std::string read_input_file(const std::filesystem::path& path, std::string_view what, std::uintmax_t max_bytes);

}  // namespace sss
