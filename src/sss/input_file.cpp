#include "sss/input_file.h"

#include <fstream>

#include "sss/profile.h"

namespace sss {

namespace {

std::string mib(std::uintmax_t bytes) {
    return bytes % (std::uintmax_t(1) << 20) == 0 ? std::to_string(bytes >> 20) + " MiB" : std::to_string(bytes) + " bytes";
}

}  // namespace

std::uintmax_t check_input_file(const std::filesystem::path& path, std::string_view what, std::uintmax_t max_bytes) {
    namespace fs = std::filesystem;
    const std::string head = path.string() + ": ";
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);  // follows symbolic links
    if (ec || !fs::exists(st)) throw Error(head + "cannot open " + std::string(what) + " (no such file)");
    if (fs::is_directory(st)) throw Error(head + "is a directory, not a " + std::string(what));
    if (!fs::is_regular_file(st))
        throw Error(head + "not a regular file (device, pipe or socket); a " + std::string(what) + " must be a file");
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec) throw Error(head + "cannot read the size of this " + std::string(what) + " (" + ec.message() + ")");
    if (size > max_bytes)
        throw Error(head + std::string(what) + " is " + std::to_string(size) + " bytes, more than the limit of " + mib(max_bytes));
    return size;
}

std::string read_input_file(const std::filesystem::path& path, std::string_view what, std::uintmax_t max_bytes) {
    const std::uintmax_t size = check_input_file(path, what, max_bytes);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path.string() + ": cannot open " + std::string(what));
    std::string text(size_t(size), '\0');
    in.read(text.data(), std::streamsize(size));
    if (in.gcount() != std::streamsize(size)) throw Error(path.string() + ": cannot read " + std::string(what) + " (short read)");
    if (in.peek() != std::char_traits<char>::eof())
        throw Error(path.string() + ": " + std::string(what) + " grew while being read (more than its size)");
    return text;
}

}  // namespace sss
