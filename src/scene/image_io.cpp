// Image files through OpenImageIO. PNG bytes are written as given (already sRGB-encoded); EXR is
// linear float. Every failure is a one-line SceneError naming the file.
#include "scene/image_io.h"

#include <OpenImageIO/imageio.h>
#include <png.h>

#include <csetjmp>
#include <cstring>
#include <fstream>
#include <type_traits>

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

void check_decoded_size(const std::filesystem::path& path, int w, int h) {
    if (w <= 0 || h <= 0) fail(path, "image has no pixels", "");
    if (w > kMaxTextureSide || h > kMaxTextureSide || uint64_t(w) * uint64_t(h) > kMaxTextureTexels)
        fail(path, "image is " + std::to_string(w) + "x" + std::to_string(h) + ", more than the limit of " +
                       std::to_string(kMaxTextureSide) + " texels a side and " + std::to_string(kMaxTextureTexels >> 20) +
                       " Mi texels", "");
}

// --- PNG through libpng itself --------------------------------------------------------------------
// OpenImageIO's PNG reader keeps libpng's default error handler, which prints "libpng error: ..."
// on stderr before OIIO returns its own error, so a corrupt texture gave two lines. Here libpng
// gets our handlers: an error becomes the one-line SceneError, warnings (e.g. "known incorrect
// sRGB profile" on valid files) are dropped. The transforms give what OIIO gives for UINT8 RGBA:
// palette and grey expanded, 16-bit scaled to 8 (no gamma change), alpha added as opaque.
struct PngDecode {
    const std::string* bytes = nullptr;
    size_t pos = 0;
    int width = 0, height = 0;
    std::vector<uint8_t> rgba;
    std::vector<png_bytep> rows;
    std::string message;
};

extern "C" void png_error_to_message(png_structp png, png_const_charp text) {
    static_cast<PngDecode*>(png_get_error_ptr(png))->message = text ? text : "libpng error";
    png_longjmp(png, 1);
}

extern "C" void png_drop_warning(png_structp, png_const_charp) {}

extern "C" void png_read_from_string(png_structp png, png_bytep out, png_size_t n) {
    auto* d = static_cast<PngDecode*>(png_get_io_ptr(png));
    if (n > d->bytes->size() - d->pos) png_error(png, "read error: hit end of file");
    std::memcpy(out, d->bytes->data() + d->pos, n);
    d->pos += n;
}

// The libpng calls, behind setjmp. Its frame holds only the two libpng pointers (set before setjmp);
// everything that changes afterwards lives in `d`, which the caller owns, so longjmp is safe.
// Returns false with d.message set on any libpng error; d.rgba stays empty when the header's size is
// over the limits (checked before decoding).
bool run_libpng(PngDecode& d) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &d, png_error_to_message, png_drop_warning);
    if (!png) {
        d.message = "libpng could not start";
        return false;
    }
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, nullptr);
        return false;
    }
    if (!info) png_error(png, "out of memory");
    png_set_read_fn(png, &d, png_read_from_string);
    png_read_info(png, info);
    d.width = int(png_get_image_width(png, info));
    d.height = int(png_get_image_height(png, info));
    if (d.width > 0 && d.height > 0 && d.width <= kMaxTextureSide && d.height <= kMaxTextureSide &&
        uint64_t(d.width) * uint64_t(d.height) <= kMaxTextureTexels) {
        png_set_expand(png);  // palette -> RGB, grey below 8 bits -> 8 bits, tRNS -> alpha
        png_set_scale_16(png);
        png_set_gray_to_rgb(png);
        png_set_add_alpha(png, 0xFF, PNG_FILLER_AFTER);
        png_set_interlace_handling(png);
        png_read_update_info(png, info);
        const size_t row = size_t(d.width) * 4;
        if (png_get_rowbytes(png, info) != row) png_error(png, "unexpected row layout after expansion");
        d.rgba.resize(row * size_t(d.height));
        d.rows.resize(size_t(d.height));
        for (size_t y = 0; y < d.rows.size(); ++y) d.rows[y] = d.rgba.data() + y * row;
        png_read_image(png, d.rows.data());
        png_read_end(png, nullptr);
    }
    png_destroy_read_struct(&png, &info, nullptr);
    return true;
}

std::vector<uint8_t> decode_png_rgba8(const std::filesystem::path& path, const std::string& bytes, int& w, int& h) {
    PngDecode d;
    d.bytes = &bytes;
    if (!run_libpng(d)) fail(path, "cannot decode image", "PNG: " + d.message);
    w = d.width;
    h = d.height;
    check_decoded_size(path, w, h);
    return std::move(d.rgba);
}

bool starts_as_png(const std::filesystem::path& path) {
    std::ifstream f(path, std::ios::binary);
    unsigned char sig[8] = {};
    return f.read(reinterpret_cast<char*>(sig), 8) && png_sig_cmp(sig, 0, 8) == 0;
}

// Reads any image OIIO decodes, converted to `type`, expanded to RGBA (grey -> RGB, alpha = 1).
template <class T>
std::vector<T> read_rgba(const std::filesystem::path& path, OIIO::TypeDesc type, T one, int& w, int& h) {
    try {
        sss::check_input_file(path, "image file", kMaxImageFileBytes);
        if constexpr (std::is_same_v<T, uint8_t>) {
            if (starts_as_png(path))
                return decode_png_rgba8(path, sss::read_input_file(path, "image file", kMaxImageFileBytes), w, h);
        }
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
    if (nc <= 0) fail(path, "image has no pixels", "");
    check_decoded_size(path, w, h);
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
