// Image files through OpenImageIO. PNG bytes are written as given (already sRGB-encoded); EXR is
// linear float. Every failure is a one-line SceneError naming the file.
#include "scene/image_io.h"

#include <OpenImageIO/imageio.h>

#include "scene/limits.h"
#include "scene/scene.h"
#include "scene/scene_loader.h"

namespace scene {

namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& problem, const std::string& detail) {
    throw SceneError(path.string() + ": " + problem + (detail.empty() ? "" : " (" + sss::one_line(detail) + ")"));
}

void write_rgba(const std::filesystem::path& path, int w, int h, OIIO::TypeDesc type, const void* pixels, size_t count) {
    if (w <= 0 || h <= 0 || count != size_t(w) * h * 4) fail(path, "cannot write an image of this size", std::to_string(w) + "x" + std::to_string(h));
    auto out = OIIO::ImageOutput::create(path.string());
    if (!out) fail(path, "no image writer for this file type", OIIO::geterror());
    OIIO::ImageSpec spec(w, h, 4, type);
    spec.attribute("oiio:UnassociatedAlpha", 1);  // our alpha is straight: no premultiplication
    if (!out->open(path.string(), spec)) fail(path, "cannot open for writing", out->geterror());
    if (!out->write_image(type, pixels)) fail(path, "cannot write image", out->geterror());
    if (!out->close()) fail(path, "cannot finish writing image", out->geterror());
}

// Reads any image OIIO decodes, converted to `type`, expanded to RGBA (grey -> RGB, alpha = 1).
template <class T>
std::vector<T> read_rgba(const std::filesystem::path& path, OIIO::TypeDesc type, T one, int& w, int& h) {
    try {
        sss::check_input_file(path, "image file", kMaxImageFileBytes);
    } catch (const sss::Error& e) {
        throw SceneError(e.what());
    }
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // keep straight alpha as stored
    auto in = OIIO::ImageInput::open(path.string(), &config);
    if (!in) fail(path, "cannot open image", OIIO::geterror());
    // Only the header has been read so far: refuse a size claim before decoding (and allocating) it.
    const OIIO::ImageSpec& spec = in->spec();
    w = spec.width;
    h = spec.height;
    const int nc = spec.nchannels;
    if (w <= 0 || h <= 0 || nc <= 0) fail(path, "image has no pixels", "");
    if (w > kMaxTextureSide || h > kMaxTextureSide || uint64_t(w) * uint64_t(h) > kMaxTextureTexels)
        fail(path, "image is " + std::to_string(w) + "x" + std::to_string(h) + ", more than the limit of " +
                       std::to_string(kMaxTextureSide) + " texels a side and " + std::to_string(kMaxTextureTexels >> 20) +
                       " Mi texels", "");
    if (nc > 16) fail(path, "image has " + std::to_string(nc) + " channels (at most 16 are read)", "");
    if (spec.depth > 1) fail(path, "volume images are not supported", "");
    std::vector<T> src(size_t(w) * h * nc);
    if (!in->read_image(0, 0, 0, nc, type, src.data())) fail(path, "cannot decode image", in->geterror());
    in->close();
    std::vector<T> rgba(size_t(w) * h * 4);
    for (size_t p = 0; p < size_t(w) * h; ++p) {
        const T* s = &src[p * nc];
        T* d = &rgba[p * 4];
        if (nc >= 3) {
            d[0] = s[0], d[1] = s[1], d[2] = s[2];
        } else {
            d[0] = d[1] = d[2] = s[0];
        }
        d[3] = nc == 4 ? s[3] : nc == 2 ? s[1] : one;
    }
    return rgba;
}

}  // namespace

void write_png(const std::filesystem::path& path, const ImageRgba8& image) {
    write_rgba(path, image.width, image.height, OIIO::TypeDesc::UINT8, image.rgba.data(), image.rgba.size());
}

void write_exr(const std::filesystem::path& path, const ImageRgba32f& image) {
    write_rgba(path, image.width, image.height, OIIO::TypeDesc::FLOAT, image.rgba.data(), image.rgba.size());
}

ImageRgba8 read_png(const std::filesystem::path& path) {
    ImageRgba8 img;
    img.rgba = read_rgba<uint8_t>(path, OIIO::TypeDesc::UINT8, 255, img.width, img.height);
    return img;
}

ImageRgba32f read_exr(const std::filesystem::path& path) {
    ImageRgba32f img;
    img.rgba = read_rgba<float>(path, OIIO::TypeDesc::FLOAT, 1.0f, img.width, img.height);
    return img;
}

Image8 load_image8(const std::filesystem::path& path, bool srgb) {
    ImageRgba8 img = read_png(path);
    Image8 out;
    out.width = img.width;
    out.height = img.height;
    out.rgba = std::move(img.rgba);
    out.srgb = srgb;
    out.origin = path.string();
    return out;
}

}  // namespace scene
