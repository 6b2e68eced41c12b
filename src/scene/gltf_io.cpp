// glTF 2.0 meshes through tinygltf. Debian's libtinygltf.so carries the implementation (and its
// stb_image), so no translation unit here defines TINYGLTF_IMPLEMENTATION.
#include <cmath>
#include <cstring>
#include <fstream>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <tiny_gltf.h>

#include "scene/procedural_meshes.h"
#include "scene/scene_loader.h"

namespace scene {

namespace {

std::string one_line(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
    for (char& ch : s)
        if (ch == '\n' || ch == '\r') ch = ';';
    return s;
}

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& problem) {
    throw SceneError(path.string() + ": " + problem);
}

// Reads accessor `index` as `n` floats per element (normalised integers mapped to [0, 1]).
std::vector<float> read_floats(const tinygltf::Model& model, int index, int n, const std::filesystem::path& path,
                               const std::string& what) {
    if (index < 0 || index >= int(model.accessors.size())) fail(path, what + ": accessor index out of range");
    const tinygltf::Accessor& acc = model.accessors[index];
    const int comps = tinygltf::GetNumComponentsInType(uint32_t(acc.type));
    if (comps != n) fail(path, what + ": expected " + std::to_string(n) + " components, got " + std::to_string(comps));
    if (acc.bufferView < 0 || acc.bufferView >= int(model.bufferViews.size()))
        fail(path, what + ": missing buffer view (sparse accessors are not supported)");
    const tinygltf::BufferView& view = model.bufferViews[acc.bufferView];
    if (view.buffer < 0 || view.buffer >= int(model.buffers.size())) fail(path, what + ": buffer index out of range");
    const auto& data = model.buffers[view.buffer].data;
    const int comp_size = tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType));
    if (comp_size <= 0) fail(path, what + ": unknown component type " + std::to_string(acc.componentType));
    const size_t elem = size_t(comp_size) * n;
    const size_t stride = view.byteStride ? view.byteStride : elem;
    const size_t start = view.byteOffset + acc.byteOffset;
    if (acc.count > 0 && (start + stride * (acc.count - 1) + elem > data.size() ||
                          acc.byteOffset + stride * (acc.count - 1) + elem > view.byteLength))
        fail(path, what + ": accessor runs past the end of its buffer");
    std::vector<float> out(acc.count * n);
    for (size_t e = 0; e < acc.count; ++e)
        for (int k = 0; k < n; ++k) {
            const uint8_t* p = data.data() + start + stride * e + size_t(comp_size) * k;
            float v = 0.0f;
            switch (acc.componentType) {
                case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&v, p, 4); break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = float(*p) / (acc.normalized ? 255.0f : 1.0f); break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                    uint16_t u;
                    std::memcpy(&u, p, 2);
                    v = float(u) / (acc.normalized ? 65535.0f : 1.0f);
                    break;
                }
                default: fail(path, what + ": unsupported component type " + std::to_string(acc.componentType));
            }
            if (!std::isfinite(v)) fail(path, what + ": element " + std::to_string(e) + " is not finite");
            out[e * n + k] = v;
        }
    return out;
}

std::vector<uint32_t> read_indices(const tinygltf::Model& model, int index, const std::filesystem::path& path) {
    const tinygltf::Accessor& acc = model.accessors.at(index);
    if (acc.type != TINYGLTF_TYPE_SCALAR || acc.bufferView < 0 || acc.bufferView >= int(model.bufferViews.size()))
        fail(path, "indices: expected a scalar accessor with a buffer view");
    const tinygltf::BufferView& view = model.bufferViews[acc.bufferView];
    const auto& data = model.buffers.at(view.buffer).data;
    const int size = tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType));
    const size_t start = view.byteOffset + acc.byteOffset;
    if (size != 1 && size != 2 && size != 4) fail(path, "indices: unsupported component type");
    if (start + size_t(size) * acc.count > data.size()) fail(path, "indices: accessor runs past the end of its buffer");
    std::vector<uint32_t> out(acc.count);
    for (size_t e = 0; e < acc.count; ++e) {
        uint32_t v = 0;
        std::memcpy(&v, data.data() + start + size_t(size) * e, size_t(size));  // little endian
        out[e] = v;
    }
    return out;
}

glm::mat4 node_matrix(const tinygltf::Node& node) {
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

    void add_primitive(const tinygltf::Primitive& prim, const glm::mat4& m, int mesh_index) {
        const std::string where = "meshes[" + std::to_string(mesh_index) + "]";
        if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) return;  // points and lines: not a surface
        const auto attr = [&](const char* name) {
            const auto it = prim.attributes.find(name);
            return it == prim.attributes.end() ? -1 : it->second;
        };
        if (attr("POSITION") < 0) fail(path, where + ": primitive without POSITION");
        if (attr("TEXCOORD_0") < 0) fail(path, where + ": primitive without TEXCOORD_0 (a UV atlas is required)");
        const auto pos = read_floats(model, attr("POSITION"), 3, path, where + ".POSITION");
        const auto uv = read_floats(model, attr("TEXCOORD_0"), 2, path, where + ".TEXCOORD_0");
        const size_t n = pos.size() / 3;
        if (uv.size() / 2 != n) fail(path, where + ": TEXCOORD_0 count differs from POSITION count");
        std::vector<float> nrm, tan;
        if (attr("NORMAL") >= 0) nrm = read_floats(model, attr("NORMAL"), 3, path, where + ".NORMAL");
        if (attr("TANGENT") >= 0) tan = read_floats(model, attr("TANGENT"), 4, path, where + ".TANGENT");
        if (nrm.size() / 3 != n) all_have_normals = false;
        if (tan.size() / 4 != n) all_have_tangents = false;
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
            mesh.vertices.push_back(v);
        }
        std::vector<uint32_t> idx;
        if (prim.indices >= 0) {
            idx = read_indices(model, prim.indices, path);
        } else {
            for (uint32_t i = 0; i < n; ++i) idx.push_back(i);
        }
        if (idx.size() % 3 != 0) fail(path, where + ": index count is not a multiple of 3");
        for (uint32_t i : idx)
            if (i >= n) fail(path, where + ": index " + std::to_string(i) + " out of range (" + std::to_string(n) + " vertices)");
        const bool mirrored = glm::determinant(glm::mat3(m)) < 0.0f;  // keep counter-clockwise winding
        for (size_t t = 0; t < idx.size(); t += 3) {
            mesh.indices.push_back(base + idx[t]);
            mesh.indices.push_back(base + idx[t + (mirrored ? 2 : 1)]);
            mesh.indices.push_back(base + idx[t + (mirrored ? 1 : 2)]);
        }
    }

    void visit(int node_index, const glm::mat4& parent) {
        if (node_index < 0 || node_index >= int(model.nodes.size())) fail(path, "node index out of range");
        if (++depth > 64) fail(path, "node hierarchy deeper than 64 (a cycle?)");
        const tinygltf::Node& node = model.nodes[node_index];
        const glm::mat4 m = parent * node_matrix(node);
        if (node.mesh >= 0) {
            if (node.mesh >= int(model.meshes.size())) fail(path, "node mesh index out of range");
            for (const auto& prim : model.meshes[node.mesh].primitives) add_primitive(prim, m, node.mesh);
        }
        for (int child : node.children) visit(child, m);
        --depth;
    }
};

}  // namespace

Mesh load_gltf_mesh(const std::filesystem::path& path, bool flip_v) {
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) fail(path, "cannot open glTF file");
    }
    tinygltf::TinyGLTF gltf;
    tinygltf::Model model;
    std::string err, warn;
    const bool binary = path.extension() == ".glb" || path.extension() == ".GLB";
    const bool ok = binary ? gltf.LoadBinaryFromFile(&model, &err, &warn, path.string())
                           : gltf.LoadASCIIFromFile(&model, &err, &warn, path.string());
    if (!ok) fail(path, "not a valid glTF " + std::string(binary ? "binary" : "file") + (err.empty() ? "" : ": " + one_line(err)));

    Loader loader{model, path, {}};
    loader.mesh.name = path.stem().string();
    if (!model.scenes.empty()) {
        const int s = model.defaultScene >= 0 && model.defaultScene < int(model.scenes.size()) ? model.defaultScene : 0;
        for (int n : model.scenes[s].nodes) loader.visit(n, glm::mat4(1.0f));
    } else {
        for (size_t mi = 0; mi < model.meshes.size(); ++mi)
            for (const auto& prim : model.meshes[mi].primitives) loader.add_primitive(prim, glm::mat4(1.0f), int(mi));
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

void write_glb(const Mesh& mesh, const std::filesystem::path& path) {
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
    if (!gltf.WriteGltfSceneToFile(&model, path.string(), false, true, false, true))
        throw SceneError(path.string() + ": cannot write glTF binary");
}

}  // namespace scene
