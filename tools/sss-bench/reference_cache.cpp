#include "reference_cache.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

#ifndef SSS_REFERENCE_SOURCE_HASH
#define SSS_REFERENCE_SOURCE_HASH "unknown"
#endif

namespace bench {
namespace {

// Bumped when the file layout below changes.
constexpr char kMagic[8] = {'S', 'S', 'S', 'R', 'E', 'F', '0', '1'};

struct Fnv {
    uint64_t h = 1469598103934665603ull;
    void bytes(const void* p, size_t n) {
        const auto* b = static_cast<const uint8_t*>(p);
        for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
    }
    template <class T> void pod(const T& v) { bytes(&v, sizeof(T)); }
    void str(const std::string& s) {
        pod(s.size());
        bytes(s.data(), s.size());
    }
    void vec(const glm::vec2& v) { pod(v.x), pod(v.y); }
    void vec(const glm::vec3& v) { pod(v.x), pod(v.y), pod(v.z); }
    void vec(const glm::vec4& v) { pod(v.x), pod(v.y), pod(v.z), pod(v.w); }
    void image(const std::optional<scene::Image8>& img) {
        pod(img.has_value());
        if (!img) return;
        pod(img->width), pod(img->height), pod(img->srgb);
        bytes(img->rgba.data(), img->rgba.size());
    }
};

void write_image(std::ofstream& out, const scene::ImageRgba32f& img, uint32_t w, uint32_t h) {
    if (img.rgba.size() != size_t(w) * h * 4) {
        // An image the method does not fill (e.g. no standard error): stored as zeros.
        std::vector<float> zero(size_t(w) * h * 4, 0.0f);
        out.write(reinterpret_cast<const char*>(zero.data()), std::streamsize(zero.size() * sizeof(float)));
        return;
    }
    out.write(reinterpret_cast<const char*>(img.rgba.data()), std::streamsize(img.rgba.size() * sizeof(float)));
}

bool read_image(std::ifstream& in, scene::ImageRgba32f& img, uint32_t w, uint32_t h) {
    img.width = int(w), img.height = int(h);
    img.rgba.resize(size_t(w) * h * 4);
    return bool(in.read(reinterpret_cast<char*>(img.rgba.data()), std::streamsize(img.rgba.size() * sizeof(float))));
}

bool load(const std::filesystem::path& path, TimedReference& out) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    char magic[8];
    uint32_t w = 0, h = 0;
    if (!in.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0) return false;
    if (!in.read(reinterpret_cast<char*>(&w), 4) || !in.read(reinterpret_cast<char*>(&h), 4)) return false;
    if (w == 0 || h == 0 || w > 16384 || h > 16384) return false;
    auto& f = out.frame;
    f.width = w, f.height = h;
    if (!read_image(in, f.radiance, w, h) || !read_image(in, f.diffuse, w, h) || !read_image(in, f.exitance, w, h) ||
        !read_image(in, f.diffuse_error, w, h))
        return false;
    std::vector<int32_t> ids(size_t(w) * h);
    if (!in.read(reinterpret_cast<char*>(ids.data()), std::streamsize(ids.size() * 4))) return false;
    f.object_id.assign(ids.begin(), ids.end());
    uint64_t n = 0;
    if (!in.read(reinterpret_cast<char*>(&out.seconds), 8) || !in.read(reinterpret_cast<char*>(&n), 8) || n > (1u << 24))
        return false;
    std::string stats(n, '\0');
    if (!in.read(stats.data(), std::streamsize(n))) return false;
    f.stats = nlohmann::json::parse(stats, nullptr, false);
    if (f.stats.is_discarded()) return false;
    out.from_cache = true;
    return true;
}

void store(const std::filesystem::path& path, const TimedReference& r) {
    std::filesystem::create_directories(path.parent_path());
    // Written under a temporary name and renamed, so an interrupted run leaves no torn file.
    const auto tmp = path.string() + ".tmp" + std::to_string(::getpid());
    {
        std::ofstream out(tmp, std::ios::binary);
        const auto& f = r.frame;
        out.write(kMagic, 8);
        out.write(reinterpret_cast<const char*>(&f.width), 4);
        out.write(reinterpret_cast<const char*>(&f.height), 4);
        for (const auto* img : {&f.radiance, &f.diffuse, &f.exitance, &f.diffuse_error}) write_image(out, *img, f.width, f.height);
        std::vector<int32_t> ids(f.object_id.begin(), f.object_id.end());
        ids.resize(size_t(f.width) * f.height, -1);
        out.write(reinterpret_cast<const char*>(ids.data()), std::streamsize(ids.size() * 4));
        out.write(reinterpret_cast<const char*>(&r.seconds), 8);
        const std::string stats = f.stats.dump();
        const uint64_t n = stats.size();
        out.write(reinterpret_cast<const char*>(&n), 8);
        out.write(stats.data(), std::streamsize(n));
        if (!out) throw std::runtime_error(tmp + ": cannot write the reference cache");
    }
    std::filesystem::rename(tmp, path);
}

}  // namespace

uint64_t scene_hash(const scene::Scene& s) {
    Fnv f;
    const auto& c = s.camera;
    f.vec(c.position), f.vec(c.target), f.vec(c.up);
    f.pod(c.orthographic), f.pod(c.fov_y_deg), f.pod(c.ortho_height), f.pod(c.near_plane), f.pod(c.far_plane);
    f.pod(s.lights.size());
    for (const auto& l : s.lights) {
        f.pod(l.type), f.vec(l.direction), f.vec(l.position), f.vec(l.color), f.pod(l.intensity);
        f.pod(l.inner_cone_deg), f.pod(l.outer_cone_deg), f.pod(l.cast_shadows), f.pod(l.shadow_map_size);
    }
    f.vec(s.ambient), f.vec(s.background);
    f.pod(s.objects.size());
    for (const auto& o : s.objects) {
        f.str(o.name);
        f.pod(o.mesh.vertices.size());
        for (const auto& v : o.mesh.vertices) f.vec(v.position), f.vec(v.normal), f.vec(v.tangent), f.vec(v.uv);
        f.bytes(o.mesh.indices.data(), o.mesh.indices.size() * sizeof(uint32_t));
        for (int i = 0; i < 4; ++i) f.vec(o.model[i]);
        f.pod(o.world_units_per_mm), f.pod(o.is_static);
        const auto& m = o.material;
        f.vec(m.albedo);
        f.image(m.albedo_texture), f.image(m.normal_texture), f.image(m.specular_texture);
        f.pod(m.roughness), f.pod(m.specular_intensity), f.pod(m.eta), f.pod(m.pre_scatter_mix);
        f.pod(m.profile.has_value());
        if (m.profile) f.str(sss::profile_to_json(*m.profile));
    }
    return f.h;
}

std::string ReferenceCache::key(uint64_t scene_hash_value, const reference::ReferenceOptions& o) {
    Fnv f;
    f.str(SSS_REFERENCE_SOURCE_HASH);
    f.pod(scene_hash_value);
    f.pod(o.width), f.pod(o.height), f.pod(o.method), f.pod(o.profile_model);
    f.pod(o.sample_spacing_mm), f.pod(o.max_surface_samples), f.pod(o.epsilon);
    f.pod(o.brute_samples), f.pod(o.near_samples), f.pod(o.tangent_share), f.pod(o.pixel_grid);
    f.pod(o.photons), f.pod(o.gather_radius_mm), f.pod(o.seed), f.pod(o.time_limit_s);
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(f.h));
    return buf;
}

TimedReference ReferenceCache::get(const scene::Scene& scene, const std::string& name,
                                   const reference::ReferenceOptions& options) {
    std::filesystem::path path;
    if (!dir_.empty()) {
        path = dir_ / (name + "-" + reference::method_name(options.method) + "-" + key(scene_hash(scene), options) + ".bin");
        TimedReference cached;
        if (load(path, cached) && cached.frame.width == options.width && cached.frame.height == options.height) return cached;
    }
    TimedReference r;
    const auto t0 = std::chrono::steady_clock::now();
    r.frame = reference::render_reference(scene, options);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!path.empty()) store(path, r);
    return r;
}

}  // namespace bench
