// JSON scene files ("schema": "skin-scene/1", docs/scene-format.md) -> scene::Scene.
// Strict: unknown keys, wrong types and out-of-range numbers are errors naming file and field.
#include "scene/scene_loader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "sss/input_file.h"
#include "sss/model.h"

#include "scene/embedded_assets.h"
#include "scene/limits.h"
#include "scene/procedural_meshes.h"

namespace scene {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// A JSON value with its place in the file, for messages ("objects[0].material.roughness").
struct Field {
    const json& j;
    std::string path;
    const std::string& origin;

    [[noreturn]] void fail(const std::string& problem) const {
        throw SceneError(origin + ": " + path + ": " + problem);
    }
    Field child(const std::string& key) const { return {j.at(key), path.empty() ? key : path + "." + key, origin}; }
    Field item(size_t i) const { return {j.at(i), path + "[" + std::to_string(i) + "]", origin}; }
    bool has(const std::string& key) const { return j.contains(key); }

    // Object whose keys must all be in `allowed`: a misspelt key would otherwise be silently ignored.
    void expect_object(std::initializer_list<std::string_view> allowed) const {
        if (!j.is_object()) fail("expected an object");
        for (const auto& [key, value] : j.items()) {
            bool known = false;
            for (std::string_view a : allowed) known = known || a == key;
            if (!known) {
                std::string list;
                for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
                fail("unknown key \"" + key + "\" (allowed: " + list + ")");
            }
        }
    }
    double number() const {
        if (!j.is_number()) fail("expected a number");
        const double v = j.get<double>();
        if (!std::isfinite(v)) fail("must be finite");
        // Every number ends up a float in the renderer; 1e9 world units (1000 km if mm) keeps
        // products such as distance^2 finite in float.
        if (std::abs(v) > kMaxCoordinate) fail("must be within +-1e9, got " + json(v).dump());
        return v;
    }
    double positive() const {
        const double v = number();
        if (!(v > 0.0)) fail("must be > 0, got " + json(v).dump());
        return v;
    }
    // > 0, and not so small that its reciprocal (texels per mm, pixels per unit) overflows a float.
    double positive_at_least(double lo) const {
        const double v = positive();
        if (v < lo) fail("must be >= " + json(lo).dump() + ", got " + json(v).dump());
        return v;
    }
    double non_negative() const {
        const double v = number();
        if (v < 0.0) fail("must be >= 0, got " + json(v).dump());
        return v;
    }
    double in_range(double lo, double hi, bool lo_open, const char* range) const {
        const double v = number();
        if (v > hi || v < lo || (lo_open && v == lo)) fail(std::string("must be in ") + range + ", got " + json(v).dump());
        return v;
    }
    int integer(int lo, int hi) const {
        if (!j.is_number_integer()) fail("expected an integer");
        const auto v = j.get<int64_t>();
        if (v < lo || v > hi) fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
        return int(v);
    }
    bool boolean() const {
        if (!j.is_boolean()) fail("expected true or false");
        return j.get<bool>();
    }
    std::string string() const {
        if (!j.is_string()) fail("expected a string");
        return j.get<std::string>();
    }
    template <int N>
    glm::vec<N, float> vec() const {
        if (!j.is_array() || j.size() != N) fail("expected an array of " + std::to_string(N) + " numbers");
        glm::vec<N, float> v;
        for (int k = 0; k < N; ++k) v[k] = float(item(k).number());
        return v;
    }
    glm::vec3 colour() const {  // linear RGB, non-negative
        const glm::vec3 c = vec<3>();
        if (c.r < 0 || c.g < 0 || c.b < 0) fail("colour components must be >= 0");
        return c;
    }
    glm::vec3 direction() const {
        const glm::vec3 d = vec<3>();
        if (!(glm::length(d) > 1e-6f)) fail("direction must not be zero");
        return glm::normalize(d);
    }
};

// Where a path in the scene points: a file, or an entry of the embedded asset table.
struct Resolved {
    bool embedded = false;
    fs::path file;  // file path, or embedded name ("profiles/skin-gpugems3.json")
};

class SceneParser {
public:
    SceneParser(const fs::path& base_dir, std::string origin) : base_(base_dir.string()), origin_(std::move(origin)) {}

    Scene parse(std::string_view text) {
        json root;
        try {
            root = json::parse(text);
        } catch (const json::exception& e) {  // parse_error, or out_of_range for 1e999
            throw SceneError(origin_ + ": malformed JSON: " + e.what());
        }
        const Field f{root, "", origin_};
        if (!root.is_object()) throw SceneError(origin_ + ": expected a JSON object at top level");
        f.expect_object({"schema", "description", "camera", "lights", "ambient", "background", "objects"});
        if (!f.has("schema")) throw SceneError(origin_ + ": schema: missing (expected \"skin-scene/1\")");
        if (f.child("schema").string() != "skin-scene/1") f.child("schema").fail("expected \"skin-scene/1\"");
        if (f.has("description")) f.child("description").string();

        Scene scene;
        scene.origin = origin_;
        if (f.has("camera")) scene.camera = camera(f.child("camera"));
        if (f.has("ambient")) scene.ambient = f.child("ambient").colour();
        if (f.has("background")) scene.background = f.child("background").colour();
        if (f.has("lights")) {
            const Field lights = f.child("lights");
            if (!lights.j.is_array()) lights.fail("expected an array");
            for (size_t i = 0; i < lights.j.size(); ++i) scene.lights.push_back(light(lights.item(i)));
        }
        if (!f.has("objects")) throw SceneError(origin_ + ": objects: missing");
        const Field objects = f.child("objects");
        if (!objects.j.is_array() || objects.j.empty()) objects.fail("expected a non-empty array");
        if (objects.j.size() > size_t(kMaxObjects))
            objects.fail("more than " + std::to_string(kMaxObjects) + " objects (the limit per scene)");
        uint64_t triangles = 0;
        for (size_t i = 0; i < objects.j.size(); ++i) {
            scene.objects.push_back(object(objects.item(i)));
            for (size_t k = 0; k + 1 < scene.objects.size(); ++k)
                if (scene.objects[k].name == scene.objects.back().name)
                    objects.item(i).fail("name \"" + scene.objects.back().name + "\" is already used by objects[" +
                                         std::to_string(k) + "] (names must be unique)");
            triangles += scene.objects.back().mesh.indices.size() / 3;
            if (triangles > kMaxTriangles)
                objects.item(i).fail("the scene has more than " + std::to_string(kMaxTriangles) +
                                     " triangles (the limit per scene), " + std::to_string(triangles) + " so far");
        }
        return scene;
    }

private:
    std::string base_, origin_;

    bool embedded_base() const { return base_.rfind(kEmbeddedPrefix, 0) == 0; }

    Resolved resolve(const Field& f) const {
        const std::string s = f.string();
        if (s.empty()) f.fail("empty path");
        if (s.rfind(kEmbeddedPrefix, 0) == 0) return {true, fs::path(s.substr(kEmbeddedPrefix.size())).lexically_normal()};
        if (embedded_base())
            return {true, (fs::path(base_.substr(kEmbeddedPrefix.size())) / s).lexically_normal()};
        const fs::path p(s);
        return {false, p.is_absolute() ? p : (fs::path(base_) / p).lexically_normal()};
    }

    // The file behind `f` must exist: "cannot open <as written>" is the message users can act on.
    fs::path existing_file(const Field& f) const {
        const Resolved r = resolve(f);
        if (r.embedded) f.fail("\"" + f.string() + "\" is not a file (embedded scenes can only embed profiles)");
        std::ifstream probe(r.file, std::ios::binary);
        if (!probe) f.fail("cannot open " + f.string() + (r.file.string() != f.string() ? " (" + r.file.string() + ")" : ""));
        return r.file;
    }

    Camera camera(const Field& f) const {
        f.expect_object({"position", "target", "up", "projection", "fov_y_deg", "ortho_height", "near", "far"});
        Camera c;
        if (f.has("position")) c.position = f.child("position").vec<3>();
        if (f.has("target")) c.target = f.child("target").vec<3>();
        if (f.has("up")) c.up = f.child("up").direction();
        if (f.has("projection")) {
            const std::string p = f.child("projection").string();
            if (p != "perspective" && p != "orthographic") f.child("projection").fail("expected \"perspective\" or \"orthographic\"");
            c.orthographic = p == "orthographic";
        }
        if (f.has("fov_y_deg")) c.fov_y_deg = float(f.child("fov_y_deg").in_range(0.0, 179.0, true, "(0, 179]"));
        if (f.has("ortho_height")) c.ortho_height = float(f.child("ortho_height").positive_at_least(1e-6));
        if (f.has("near")) c.near_plane = float(f.child("near").positive());
        if (f.has("far")) c.far_plane = float(f.child("far").positive());
        if (c.near_plane > 0 && c.far_plane > 0 && !(c.far_plane > c.near_plane)) f.child("far").fail("must be greater than near");
        const glm::vec3 view = c.target - c.position;
        if (!(glm::length(view) > 1e-6f)) f.fail("position and target coincide");
        if (glm::length(glm::cross(glm::normalize(view), c.up)) < 1e-4f) f.fail("up is parallel to the view direction");
        return c;
    }

    Light light(const Field& f) const {
        f.expect_object({"type", "direction", "position", "color", "intensity", "inner_cone_deg", "outer_cone_deg",
                         "cast_shadows", "shadow_map_size"});
        Light l;
        if (!f.has("type")) f.fail("type: missing (\"directional\", \"point\" or \"spot\")");
        const std::string type = f.child("type").string();
        if (type == "directional") l.type = LightType::Directional;
        else if (type == "point") l.type = LightType::Point;
        else if (type == "spot") l.type = LightType::Spot;
        else f.child("type").fail("expected \"directional\", \"point\" or \"spot\", got \"" + type + "\"");
        const bool uses_direction = l.type != LightType::Point, uses_position = l.type != LightType::Directional;
        const auto require = [&](const char* key, bool used) {
            if (used && !f.has(key)) f.fail(std::string(key) + ": missing (a " + type + " light needs it)");
            if (!used && f.has(key)) f.child(key).fail("not used by a " + type + " light");
        };
        require("direction", uses_direction);
        require("position", uses_position);
        if (l.type != LightType::Spot)
            for (const char* key : {"inner_cone_deg", "outer_cone_deg"})
                if (f.has(key)) f.child(key).fail("only spot lights have a cone");
        if (uses_direction) l.direction = f.child("direction").direction();
        if (uses_position) l.position = f.child("position").vec<3>();
        if (f.has("color")) l.color = f.child("color").colour();
        if (f.has("intensity")) l.intensity = float(f.child("intensity").non_negative());
        if (f.has("inner_cone_deg")) l.inner_cone_deg = float(f.child("inner_cone_deg").in_range(0.0, 90.0, false, "[0, 90]"));
        if (f.has("outer_cone_deg")) l.outer_cone_deg = float(f.child("outer_cone_deg").in_range(0.0, 90.0, true, "(0, 90]"));
        if (l.type == LightType::Spot && l.inner_cone_deg > l.outer_cone_deg)
            f.child(f.has("inner_cone_deg") ? "inner_cone_deg" : "outer_cone_deg").fail("inner cone must not exceed the outer cone");
        if (f.has("cast_shadows")) l.cast_shadows = f.child("cast_shadows").boolean();
        if (f.has("shadow_map_size")) {
            const Field s = f.child("shadow_map_size");
            l.shadow_map_size = s.integer(16, 8192);
            if ((l.shadow_map_size & (l.shadow_map_size - 1)) != 0) s.fail("must be a power of two");
        }
        return l;
    }

    Mesh mesh(const Field& f, bool flip_v) const {
        if (f.j.is_string()) {
            const fs::path file = existing_file(f);
            try {
                return load_gltf_mesh(file, flip_v);
            } catch (const SceneError& e) {
                f.fail(e.what());
            }
        }
        f.expect_object({"procedural", "resolution", "size", "thickness", "uv_scale", "subdivisions", "radius", "segments"});
        if (!f.has("procedural")) f.fail("expected a glTF path or {\"procedural\": \"bust\" | \"slab\" | \"sphere\", ...}");
        const std::string kind = f.child("procedural").string();
        const auto only = [&](std::initializer_list<std::string_view> keys) {
            for (const auto& [key, value] : f.j.items()) {
                bool ok = key == "procedural";
                for (std::string_view k : keys) ok = ok || k == key;
                if (!ok) f.child(key).fail("not a parameter of the procedural " + kind);
            }
        };
        Mesh m;
        if (kind == "bust") {
            only({"resolution"});
            m = make_bust(f.has("resolution") ? f.child("resolution").integer(16, 512) : 128);
        } else if (kind == "slab") {
            only({"size", "thickness", "uv_scale", "subdivisions"});
            glm::vec2 size(100.0f), uv_scale(1.0f);
            if (f.has("size")) {
                size = f.child("size").vec<2>();
                if (!(size.x > 0 && size.y > 0)) f.child("size").fail("must be > 0");
            }
            if (f.has("uv_scale")) {
                uv_scale = f.child("uv_scale").vec<2>();
                if (!(uv_scale.x > 0 && uv_scale.y > 0)) f.child("uv_scale").fail("must be > 0");
            }
            const float thickness = f.has("thickness") ? float(f.child("thickness").non_negative()) : 0.0f;
            const int sub = f.has("subdivisions") ? f.child("subdivisions").integer(1, 1024) : 16;
            m = make_slab(size.x, size.y, thickness, uv_scale, sub);
        } else if (kind == "sphere") {
            only({"radius", "segments"});
            m = make_sphere(f.has("radius") ? float(f.child("radius").positive()) : 50.0f,
                            f.has("segments") ? f.child("segments").integer(4, 1024) : 64);
        } else {
            f.child("procedural").fail("expected \"bust\", \"slab\" or \"sphere\", got \"" + kind + "\"");
        }
        if (flip_v) {
            flip_uv_v(m);
            generate_tangents(m);
        }
        return m;
    }

    Image8 texture(const Field& f, bool srgb) const {
        const fs::path file = existing_file(f);
        try {
            return load_image8(file, srgb);
        } catch (const SceneError& e) {
            f.fail(e.what());
        }
    }

    sss::DiffusionProfile profile(const Field& f, std::string& origin_out) const {
        const Resolved r = resolve(f);
        try {
            sss::DiffusionProfile p;
            if (r.embedded) {
                const auto text = find_embedded_asset(r.file.generic_string());
                if (!text) f.fail("no embedded asset \"" + r.file.generic_string() + "\"");
                origin_out = std::string(kEmbeddedPrefix) + r.file.generic_string();
                p = sss::parse_profile_json(*text, origin_out);
            } else {
                origin_out = existing_file(f).string();
                p = sss::load_profile(origin_out);
            }
            // Older files carry no transmittance table: made here from the medium in `source`
            // (microseconds: closed-form multipole totals), none without a medium.
            if (!p.transmittance)
                if (const auto medium = sss::profile_medium(p, sss::ModelKind::Multipole, origin_out))
                    p.transmittance = sss::make_transmittance_table(*medium, p.weight_sum());
            return p;
        } catch (const sss::Error& e) {
            f.fail(e.what());
        } catch (const json::exception& e) {  // sss lets nlohmann's out_of_range (1e999) through
            f.fail(origin_out + ": malformed JSON (" + e.what() + ")");
        }
    }

    Material material(const Field& f, bool flip_v) const {
        f.expect_object({"albedo", "albedo_texture", "normal_texture", "specular_texture", "roughness",
                         "specular_intensity", "eta", "pre_scatter_mix", "profile"});
        Material m;
        if (f.has("albedo")) {
            m.albedo = f.child("albedo").colour();
            if (m.albedo.r > 1 || m.albedo.g > 1 || m.albedo.b > 1) f.child("albedo").fail("components must be in [0, 1]");
        }
        if (f.has("albedo_texture")) m.albedo_texture = texture(f.child("albedo_texture"), true);
        if (f.has("normal_texture")) {
            m.normal_texture = texture(f.child("normal_texture"), false);
            // Green follows +v of the file's UVs; after v' = 1 - v it must point the other way.
            if (flip_v)
                for (size_t p = 1; p < m.normal_texture->rgba.size(); p += 4) m.normal_texture->rgba[p] = 255 - m.normal_texture->rgba[p];
        }
        if (f.has("specular_texture")) m.specular_texture = texture(f.child("specular_texture"), false);
        if (f.has("roughness")) m.roughness = float(f.child("roughness").in_range(0.0, 1.0, true, "(0, 1]"));
        if (f.has("specular_intensity")) m.specular_intensity = float(f.child("specular_intensity").non_negative());
        if (f.has("pre_scatter_mix")) m.pre_scatter_mix = float(f.child("pre_scatter_mix").in_range(0.0, 1.0, false, "[0, 1]"));
        if (f.has("profile")) m.profile = profile(f.child("profile"), m.profile_origin);
        // eta defaults to the profile's, so one file describes the medium.
        if (f.has("eta")) m.eta = float(f.child("eta").positive());
        else if (m.profile) m.eta = float(m.profile->eta);
        return m;
    }

    static glm::mat4 transform(const Field& f) {
        f.expect_object({"translation", "rotation_deg", "scale"});
        glm::vec3 t(0.0f), r(0.0f), s(1.0f);
        if (f.has("translation")) t = f.child("translation").vec<3>();
        if (f.has("rotation_deg")) r = f.child("rotation_deg").vec<3>();
        if (f.has("scale")) {
            const Field sf = f.child("scale");
            s = sf.j.is_number() ? glm::vec3(float(sf.positive())) : sf.vec<3>();
            if (!(s.x > 0 && s.y > 0 && s.z > 0)) sf.fail("must be > 0");
            if (!(std::min({s.x, s.y, s.z}) >= 1e-6f && std::max({s.x, s.y, s.z}) <= 1e6f)) sf.fail("must be in [1e-6, 1e6]");
        }
        // M = T * Rz * Ry * Rx * S: rotate about x first (intrinsic XYZ read right to left).
        glm::mat4 m = glm::translate(glm::mat4(1.0f), t);
        m = glm::rotate(m, glm::radians(r.z), {0, 0, 1});
        m = glm::rotate(m, glm::radians(r.y), {0, 1, 0});
        m = glm::rotate(m, glm::radians(r.x), {1, 0, 0});
        return glm::scale(m, s);
    }

    Object object(const Field& f) const {
        f.expect_object({"name", "mesh", "transform", "world_units_per_mm", "static", "uv_flip_v", "material"});
        Object o;
        o.name = f.has("name") ? f.child("name").string() : f.path;
        const bool flip_v = f.has("uv_flip_v") && f.child("uv_flip_v").boolean();
        if (!f.has("mesh")) f.fail("mesh: missing");
        o.mesh = mesh(f.child("mesh"), flip_v);
        if (f.has("transform")) o.model = transform(f.child("transform"));
        if (f.has("world_units_per_mm"))
            o.world_units_per_mm = float(f.child("world_units_per_mm").positive_at_least(1e-6));
        if (f.has("static")) o.is_static = f.child("static").boolean();
        if (f.has("material")) o.material = material(f.child("material"), flip_v);
        // Texture-space diffusion renders the object into its UV atlas, so the atlas must be whole.
        if (o.material.profile) validate_uv_atlas(o.mesh, origin_ + ": " + f.path + ".mesh (" + o.name + ")");
        return o;
    }
};

std::string read_file(const fs::path& path) {
    try {
        return sss::read_input_file(path, "scene file", sss::kMaxJsonFileBytes);
    } catch (const sss::Error& e) {
        throw SceneError(e.what());
    }
}

}  // namespace

std::optional<std::string_view> find_embedded_asset(std::string_view name) {
    for (const EmbeddedAsset& a : embedded_assets())
        if (a.name == name) return a.content;
    return std::nullopt;
}

Scene parse_scene_json(std::string_view text, const fs::path& base_dir, std::string_view origin) {
    return SceneParser(base_dir, std::string(origin)).parse(text);
}

Scene load_scene_file(const fs::path& path) {
    const fs::path base = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    return parse_scene_json(read_file(path), base, path.string());
}

Scene default_scene() {
    const auto text = find_embedded_asset("scenes/default.json");
    if (!text) throw SceneError("embedded:scenes/default.json: missing from the build");
    return parse_scene_json(*text, std::string(kEmbeddedPrefix) + "scenes", std::string(kEmbeddedPrefix) + "scenes/default.json");
}

}  // namespace scene
