// glTF 2.0 meshes through tinygltf. Debian's libtinygltf.so carries the implementation (and its
// stb_image), so no translation unit here defines TINYGLTF_IMPLEMENTATION.
#include <cmath>
#include <cstring>
#include <fstream>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "scene/limits.h"
#include "sss/input_file.h"

#include "scene/procedural_meshes.h"
#include "scene/scene_loader.h"

namespace scene {

namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& problem) {
    throw SceneError(path.string() + ": " + problem);
}

// Overflow-safe size arithmetic: a + b and a * b, or nothing when the result does not fit.
bool add_ok(size_t a, size_t b, size_t& out) { return !__builtin_add_overflow(a, b, &out); }
bool mul_ok(size_t a, size_t b, size_t& out) { return !__builtin_mul_overflow(a, b, &out); }

const char* component_name(int type) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
        case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
        case TINYGLTF_COMPONENT_TYPE_INT: return "INT";
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
        case TINYGLTF_COMPONENT_TYPE_DOUBLE: return "DOUBLE";
        default: return nullptr;
    }
}

// Where an accessor's elements lie: element e, component k is at data + start + stride e + comp_size k.
struct AccessorView {
    const uint8_t* data = nullptr;
    size_t start = 0, stride = 0, count = 0;
    int comp_size = 0;
};

// Checks accessor `index` against its buffer view and buffer (glTF 2.0 §3.6.2.4): the last element
// ends inside both, offset + stride (count - 1) + element size <= length, every step overflow-checked.
AccessorView locate(const tinygltf::Model& model, int index, int components, const std::filesystem::path& path,
                    const std::string& what) {
    if (index < 0 || size_t(index) >= model.accessors.size())
        fail(path, what + ": accessor " + std::to_string(index) + " does not exist (" + std::to_string(model.accessors.size()) + " accessors)");
    const tinygltf::Accessor& acc = model.accessors[size_t(index)];
    const std::string where = what + " (accessor " + std::to_string(index) + ")";
    if (acc.sparse.isSparse) fail(path, where + ": sparse accessors are not supported");
    const int comps = tinygltf::GetNumComponentsInType(uint32_t(acc.type));
    if (comps != components)
        fail(path, where + ": expected " + std::to_string(components) + " components per element, got " + std::to_string(comps));
    if (!component_name(acc.componentType)) fail(path, where + ": unknown component type " + std::to_string(acc.componentType));
    if (acc.bufferView < 0 || size_t(acc.bufferView) >= model.bufferViews.size())
        fail(path, where + ": no buffer view (accessors without data are not supported)");
    const tinygltf::BufferView& view = model.bufferViews[size_t(acc.bufferView)];
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
        fail(path, where + ": buffer view " + std::to_string(acc.bufferView) + " names buffer " + std::to_string(view.buffer) +
                       ", which does not exist");
    const auto& data = model.buffers[size_t(view.buffer)].data;
    AccessorView a;
    a.comp_size = tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType));
    a.count = acc.count;
    const size_t elem = size_t(a.comp_size) * size_t(components);
    a.stride = view.byteStride ? view.byteStride : elem;
    if (a.stride < elem) fail(path, where + ": byteStride " + std::to_string(view.byteStride) + " is smaller than an element (" + std::to_string(elem) + " bytes)");
    size_t view_end = 0, span = 0, last = 0, acc_end = 0;
    if (!add_ok(view.byteOffset, view.byteLength, view_end) || view_end > data.size())
        fail(path, where + ": buffer view " + std::to_string(acc.bufferView) + " runs past the end of its buffer (" +
                       std::to_string(data.size()) + " bytes)");
    if (a.count > 0) {
        if (!mul_ok(a.stride, a.count - 1, span) || !add_ok(span, elem, last) || !add_ok(acc.byteOffset, last, acc_end) ||
            acc_end > view.byteLength)
            fail(path, where + ": " + std::to_string(a.count) + " elements at offset " + std::to_string(acc.byteOffset) +
                           " run past the end of buffer view " + std::to_string(acc.bufferView) + " (" +
                           std::to_string(view.byteLength) + " bytes)");
    }
    a.start = view.byteOffset + acc.byteOffset;  // <= view_end <= data.size(): no overflow
    a.data = data.data();
    return a;
}

// Reads accessor `index` as `n` floats per element. Attributes are FLOAT, or for TEXCOORD_0 also
// normalised UNSIGNED_BYTE / UNSIGNED_SHORT mapped to [0, 1] (glTF 2.0 §3.7.2.1).
std::vector<float> read_floats(const tinygltf::Model& model, int index, int n, bool allow_normalized,
                               const std::filesystem::path& path, const std::string& what) {
    if (index < 0 || size_t(index) >= model.accessors.size()) locate(model, index, n, path, what);  // throws
    const tinygltf::Accessor& acc = model.accessors[size_t(index)];
    const int ct = acc.componentType;
    const std::string where = what + " (accessor " + std::to_string(index) + ")";
    if (!component_name(ct)) fail(path, where + ": unknown component type " + std::to_string(ct));
    if (ct != TINYGLTF_COMPONENT_TYPE_FLOAT) {
        const bool unsigned_int = ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
        if (!allow_normalized || !unsigned_int)
            fail(path, where + ": component type " + component_name(ct) + " is not allowed here (expected FLOAT" +
                           (allow_normalized ? ", or normalized UNSIGNED_BYTE / UNSIGNED_SHORT)" : ")"));
        if (!acc.normalized) fail(path, where + ": " + component_name(ct) + " texture coordinates must be normalized");
    } else if (acc.normalized) {
        fail(path, where + ": FLOAT accessors cannot be normalized");
    }
    const AccessorView a = locate(model, index, n, path, what);
    size_t total = 0;
    if (!mul_ok(a.count, size_t(n), total)) fail(path, where + ": element count overflows");
    std::vector<float> out(total);
    for (size_t e = 0; e < a.count; ++e)
        for (int k = 0; k < n; ++k) {
            const uint8_t* p = a.data + a.start + a.stride * e + size_t(a.comp_size) * size_t(k);
            float v = 0.0f;
            if (ct == TINYGLTF_COMPONENT_TYPE_FLOAT) {
                std::memcpy(&v, p, 4);
            } else if (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
                v = float(*p) / 255.0f;
            } else {
                uint16_t u;
                std::memcpy(&u, p, 2);
                v = float(u) / 65535.0f;
            }
            if (!std::isfinite(v)) fail(path, where + ": element " + std::to_string(e) + " is not finite");
            out[e * size_t(n) + size_t(k)] = v;
        }
    return out;
}

std::vector<uint32_t> read_indices(const tinygltf::Model& model, int index, const std::filesystem::path& path,
                                   const std::string& what) {
    if (index >= 0 && size_t(index) < model.accessors.size()) {
        const tinygltf::Accessor& acc = model.accessors[size_t(index)];
        const int ct = acc.componentType;
        if (component_name(ct) && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            fail(path, what + " (accessor " + std::to_string(index) + "): component type " + component_name(ct) +
                           " is not an index type (UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT)");
        if (acc.normalized) fail(path, what + " (accessor " + std::to_string(index) + "): indices cannot be normalized");
    }
    const AccessorView a = locate(model, index, 1, path, what);
    std::vector<uint32_t> out(a.count);
    for (size_t e = 0; e < a.count; ++e) {
        uint32_t v = 0;
        std::memcpy(&v, a.data + a.start + a.stride * e, size_t(a.comp_size));  // little endian
        out[e] = v;
    }
    return out;
}

glm::mat4 node_matrix(const tinygltf::Node& node, const std::filesystem::path& path, int index) {
    const auto finite = [&](const std::vector<double>& v, const char* what) {
        for (double x : v)
            if (!std::isfinite(x) || std::abs(x) > kMaxCoordinate)
                fail(path, "nodes[" + std::to_string(index) + "]." + what + ": values must be finite and within +-1e9");
    };
    finite(node.matrix, "matrix");
    finite(node.translation, "translation");
    finite(node.rotation, "rotation");
    finite(node.scale, "scale");
    if (node.matrix.size() == 16) return glm::mat4(glm::make_mat4(node.matrix.data()));
    glm::mat4 m(1.0f);
    if (node.translation.size() == 3) m = glm::translate(m, glm::vec3(glm::make_vec3(node.translation.data())));
    if (node.rotation.size() == 4)
        m *= glm::mat4_cast(glm::quat(float(node.rotation[3]), float(node.rotation[0]), float(node.rotation[1]),
                                      float(node.rotation[2])));
    if (node.scale.size() == 3) m = glm::scale(m, glm::vec3(glm::make_vec3(node.scale.data())));
    return m;
}

struct Loader {
    const tinygltf::Model& model;
    const std::filesystem::path& path;
    Mesh mesh;
    bool all_have_normals = true, all_have_tangents = true;
    int depth = 0;
    uint64_t node_visits = 0, instances = 0;

    void add_primitive(const tinygltf::Primitive& prim, const glm::mat4& m, int mesh_index, size_t prim_index) {
        const std::string where = "meshes[" + std::to_string(mesh_index) + "].primitives[" + std::to_string(prim_index) + "]";
        if (prim.extensions.count("KHR_draco_mesh_compression"))
            fail(path, where + ": Draco-compressed meshes (KHR_draco_mesh_compression) are not supported; export uncompressed");
        if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP || prim.mode == TINYGLTF_MODE_TRIANGLE_FAN)
            fail(path, where + ": triangle " + std::string(prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP ? "strips" : "fans") +
                           " are not supported; export triangle lists (mode 4)");
        if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) return;  // points and lines: not a surface
        if (++instances > kMaxMeshInstances)
            fail(path, "more than " + std::to_string(kMaxMeshInstances) + " mesh instances (primitives reached through the node graph)");
        const auto attr = [&](const char* name) {
            const auto it = prim.attributes.find(name);
            return it == prim.attributes.end() ? -1 : it->second;
        };
        if (attr("POSITION") < 0) fail(path, where + ": primitive without POSITION");
        if (attr("TEXCOORD_0") < 0) fail(path, where + ": primitive without TEXCOORD_0 (a UV atlas is required)");
        const auto pos = read_floats(model, attr("POSITION"), 3, false, path, where + ".POSITION");
        const auto uv = read_floats(model, attr("TEXCOORD_0"), 2, true, path, where + ".TEXCOORD_0");
        const size_t n = pos.size() / 3;
        if (uv.size() / 2 != n) fail(path, where + ": TEXCOORD_0 count differs from POSITION count");
        if (n > size_t(UINT32_MAX) || mesh.vertices.size() + n > size_t(UINT32_MAX))
            fail(path, where + ": more than 2^32 vertices");
        std::vector<float> nrm, tan;
        if (attr("NORMAL") >= 0) nrm = read_floats(model, attr("NORMAL"), 3, false, path, where + ".NORMAL");
        if (attr("TANGENT") >= 0) tan = read_floats(model, attr("TANGENT"), 4, false, path, where + ".TANGENT");
        if (nrm.size() / 3 != n) all_have_normals = false;
        if (tan.size() / 4 != n) all_have_tangents = false;
        std::vector<uint32_t> idx;
        if (prim.indices >= 0) {
            idx = read_indices(model, prim.indices, path, where + ".indices");
        } else {
            idx.resize(n);
            for (uint32_t i = 0; i < uint32_t(n); ++i) idx[i] = i;
        }
        if (idx.size() % 3 != 0) fail(path, where + ": index count " + std::to_string(idx.size()) + " is not a multiple of 3");
        for (uint32_t i : idx)
            if (i >= n) fail(path, where + ": index " + std::to_string(i) + " out of range (" + std::to_string(n) + " vertices)");
        if ((mesh.indices.size() + idx.size()) / 3 > kMaxTriangles)
            fail(path, "more than " + std::to_string(kMaxTriangles) + " triangles (the limit per scene)");
        const glm::mat3 nm = glm::transpose(glm::inverse(glm::mat3(m)));
        const bool identity = m == glm::mat4(1.0f);  // keep file values bit-exact
        const uint32_t base = uint32_t(mesh.vertices.size());
        for (size_t i = 0; i < n; ++i) {
            Vertex v;
            v.position = glm::vec3(m * glm::vec4(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1.0f));
            v.uv = {uv[2 * i], uv[2 * i + 1]};
            if (nrm.size() / 3 == n) {
                v.normal = glm::vec3(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]);
                if (!identity) v.normal = glm::normalize(nm * v.normal);
            }
            if (tan.size() / 4 == n) {
                glm::vec3 t(tan[4 * i], tan[4 * i + 1], tan[4 * i + 2]);
                if (!identity) t = glm::normalize(glm::mat3(m) * t);
                v.tangent = glm::vec4(t, tan[4 * i + 3] < 0.0f ? -1.0f : 1.0f);
            }
            if (!std::isfinite(v.position.x) || !std::isfinite(v.position.y) || !std::isfinite(v.position.z))
                fail(path, where + ": vertex " + std::to_string(i) + " is not finite after the node transforms");
            mesh.vertices.push_back(v);
        }
        const bool mirrored = glm::determinant(glm::mat3(m)) < 0.0f;  // keep counter-clockwise winding
        for (size_t t = 0; t < idx.size(); t += 3) {
            mesh.indices.push_back(base + idx[t]);
            mesh.indices.push_back(base + idx[t + (mirrored ? 2 : 1)]);
            mesh.indices.push_back(base + idx[t + (mirrored ? 1 : 2)]);
        }
    }

    void visit(int node_index, const glm::mat4& parent) {
        if (node_index < 0 || size_t(node_index) >= model.nodes.size())
            fail(path, "node " + std::to_string(node_index) + " does not exist (" + std::to_string(model.nodes.size()) + " nodes)");
        if (++depth > kMaxNodeDepth) fail(path, "node hierarchy deeper than " + std::to_string(kMaxNodeDepth) + " (a cycle?)");
        // A node graph may share children (a DAG): each path counts, so 24 levels of two edges to
        // the same child would otherwise expand to 2^24 visits.
        if (++node_visits > kMaxNodeVisits)
            fail(path, "node graph expands to more than " + std::to_string(kMaxNodeVisits) + " node visits (shared children?)");
        const tinygltf::Node& node = model.nodes[size_t(node_index)];
        const glm::mat4 m = parent * node_matrix(node, path, node_index);
        if (node.mesh >= 0) {
            if (size_t(node.mesh) >= model.meshes.size()) fail(path, "nodes[" + std::to_string(node_index) + "].mesh: mesh " + std::to_string(node.mesh) + " does not exist");
            const auto& prims = model.meshes[size_t(node.mesh)].primitives;
            for (size_t pi = 0; pi < prims.size(); ++pi) add_primitive(prims[pi], m, node.mesh, pi);
        }
        for (int child : node.children) visit(child, m);
        --depth;
    }
};

// tinygltf reads external buffers through these: the same bounded reader as every other input.
bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& file, void*) {
    try {
        const std::string bytes = sss::read_input_file(file, "glTF buffer", kMaxMeshFileBytes);
        out->assign(bytes.begin(), bytes.end());
        return true;
    } catch (const sss::Error& e) {
        if (err) *err += e.what();
        return false;
    }
}

// Images inside a glTF are not used (textures come from the scene file): never decode them.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
    return true;
}

// glTF 1.0 (asset.version "1.x", or a GLB header of version 1) is a different format that tinygltf
// misreads as an empty 2.0 model; name it instead.
void refuse_gltf1(std::string_view bytes, bool binary, const std::filesystem::path& path) {
    const auto refuse = [&] { fail(path, "glTF 1.0 is not supported (convert the file to glTF 2.0)"); };
    if (binary) {
        if (bytes.size() >= 8 && bytes.compare(0, 4, "glTF") == 0) {
            uint32_t version = 0;
            std::memcpy(&version, bytes.data() + 4, 4);
            if (version == 1) refuse();
        }
        return;
    }
    const nlohmann::json j = nlohmann::json::parse(bytes.begin(), bytes.end(), nullptr, false);
    if (j.is_object() && j.contains("asset") && j["asset"].is_object() && j["asset"].contains("version") &&
        j["asset"]["version"].is_string() && j["asset"]["version"].get<std::string>().rfind("1.", 0) == 0)
        refuse();
}

}  // namespace

Mesh load_gltf_mesh(const std::filesystem::path& path, bool flip_v) {
    std::string bytes;
    try {
        bytes = sss::read_input_file(path, "glTF file", kMaxMeshFileBytes);
    } catch (const sss::Error& e) {
        throw SceneError(e.what());
    }
    return parse_gltf_mesh(bytes, path, path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path(), flip_v);
}

Mesh parse_gltf_mesh(std::string_view bytes, const std::filesystem::path& path, const std::filesystem::path& base,
                     bool flip_v) {
    const bool binary = (bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0) || path.extension() == ".glb" ||
                        path.extension() == ".GLB";
    refuse_gltf1(bytes, binary, path);
    if (bytes.size() > size_t(UINT32_MAX)) fail(path, "glTF file larger than 4 GiB");
    tinygltf::TinyGLTF gltf;
    tinygltf::FsCallbacks fs{&tinygltf::FileExists, &tinygltf::ExpandFilePath, &read_whole_file, &tinygltf::WriteWholeFile, nullptr};
    gltf.SetFsCallbacks(fs);
    gltf.SetImageLoader(&skip_image, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    const std::string base_dir = base.string();
    bool ok = false;
    try {
        ok = binary ? gltf.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                                unsigned(bytes.size()), base_dir)
                    : gltf.LoadASCIIFromString(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), base_dir);
    } catch (const std::exception& e) {  // tinygltf lets some of nlohmann's and the allocator's through
        fail(path, "not a valid glTF " + std::string(binary ? "binary" : "file") + ": " + sss::one_line(e.what()));
    }
    if (!ok) fail(path, "not a valid glTF " + std::string(binary ? "binary" : "file") + (err.empty() ? "" : ": " + sss::one_line(err)));
    for (const auto& ext : model.extensionsRequired)
        if (ext == "KHR_draco_mesh_compression")
            fail(path, "Draco-compressed meshes (KHR_draco_mesh_compression) are not supported; export uncompressed");

    Loader loader{model, path, {}};
    loader.mesh.name = path.stem().string();
    if (!model.scenes.empty()) {
        const int s = model.defaultScene >= 0 && size_t(model.defaultScene) < model.scenes.size() ? model.defaultScene : 0;
        for (int n : model.scenes[size_t(s)].nodes) loader.visit(n, glm::mat4(1.0f));
    } else {
        for (size_t mi = 0; mi < model.meshes.size(); ++mi)
            for (size_t pi = 0; pi < model.meshes[mi].primitives.size(); ++pi)
                loader.add_primitive(model.meshes[mi].primitives[pi], glm::mat4(1.0f), int(mi), pi);
    }
    Mesh& mesh = loader.mesh;
    if (mesh.indices.empty()) fail(path, "no triangles in the default scene");
    if (!loader.all_have_normals) compute_smooth_normals(mesh);
    if (flip_v) flip_uv_v(mesh);
    // Flipping v mirrors the UV frame, so file tangents no longer match: regenerate them too.
    if (!loader.all_have_tangents || flip_v) generate_tangents(mesh);
    compute_bounds(mesh);
    return mesh;
}

namespace {

void write_gltf(const Mesh& mesh, const std::filesystem::path& path, bool binary) {
    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = "skin-sss make-assets";
    tinygltf::Buffer buffer;
    const auto add_view = [&](const void* data, size_t bytes, int target) {
        const size_t offset = buffer.data.size();
        buffer.data.resize(offset + ((bytes + 3) & ~size_t(3)), 0);  // 4-byte alignment
        std::memcpy(buffer.data.data() + offset, data, bytes);
        tinygltf::BufferView view;
        view.buffer = 0;
        view.byteOffset = offset;
        view.byteLength = bytes;
        view.target = target;
        model.bufferViews.push_back(view);
        return int(model.bufferViews.size() - 1);
    };
    const auto add_accessor = [&](int view, int component, int type, size_t count) {
        tinygltf::Accessor acc;
        acc.bufferView = view;
        acc.componentType = component;
        acc.type = type;
        acc.count = count;
        model.accessors.push_back(acc);
        return int(model.accessors.size() - 1);
    };
    std::vector<float> pos, nrm, tan, uv;
    for (const Vertex& v : mesh.vertices) {
        pos.insert(pos.end(), {v.position.x, v.position.y, v.position.z});
        nrm.insert(nrm.end(), {v.normal.x, v.normal.y, v.normal.z});
        tan.insert(tan.end(), {v.tangent.x, v.tangent.y, v.tangent.z, v.tangent.w});
        uv.insert(uv.end(), {v.uv.x, v.uv.y});
    }
    const size_t n = mesh.vertices.size();
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = add_accessor(add_view(pos.data(), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
    glm::vec3 lo(0.0f), hi(0.0f);
    if (n) lo = hi = mesh.vertices[0].position;
    for (const Vertex& v : mesh.vertices) lo = glm::min(lo, v.position), hi = glm::max(hi, v.position);
    model.accessors.back().minValues = {lo.x, lo.y, lo.z};  // required for POSITION by the spec
    model.accessors.back().maxValues = {hi.x, hi.y, hi.z};
    prim.attributes["NORMAL"] = add_accessor(add_view(nrm.data(), nrm.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                             TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
    prim.attributes["TANGENT"] = add_accessor(add_view(tan.data(), tan.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                              TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, n);
    prim.attributes["TEXCOORD_0"] = add_accessor(add_view(uv.data(), uv.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, n);
    prim.indices = add_accessor(add_view(mesh.indices.data(), mesh.indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, mesh.indices.size());
    model.buffers.push_back(std::move(buffer));
    tinygltf::Mesh gmesh;
    gmesh.name = mesh.name;
    gmesh.primitives.push_back(prim);
    model.meshes.push_back(gmesh);
    tinygltf::Node node;
    node.mesh = 0;
    node.name = mesh.name;
    model.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes = {0};
    model.scenes.push_back(scene);
    model.defaultScene = 0;

    std::filesystem::create_directories(path.parent_path().empty() ? "." : path.parent_path());
    tinygltf::TinyGLTF gltf;
    if (!gltf.WriteGltfSceneToFile(&model, path.string(), false, true, false, binary))
        throw SceneError(path.string() + ": cannot write glTF " + (binary ? "binary" : "file"));
}

}  // namespace

void write_glb(const Mesh& mesh, const std::filesystem::path& path) { write_gltf(mesh, path, true); }
void write_gltf_text(const Mesh& mesh, const std::filesystem::path& path) { write_gltf(mesh, path, false); }

}  // namespace scene
