// Image files through OpenImageIO: PNG (8-bit sRGB) and EXR (linear half/float).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace scene {

struct ImageRgba32f {
    int width = 0, height = 0;
    std::vector<float> rgba;  // row-major from the top, 4 floats per pixel
};

struct ImageRgba8 {
    int width = 0, height = 0;
    std::vector<uint8_t> rgba;
};

void write_png(const std::filesystem::path& path, const ImageRgba8& image);
void write_exr(const std::filesystem::path& path, const ImageRgba32f& image);
ImageRgba8 read_png(const std::filesystem::path& path);  // any 8-bit image file OIIO reads; RGBA out
ImageRgba32f read_exr(const std::filesystem::path& path);

}  // namespace scene
