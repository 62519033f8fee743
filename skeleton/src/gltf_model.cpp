// Bounded parsing of glTF with tinygltf, and validated accessor views.
#include "gltf_model.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "come/skeleton/atomic_file.hpp"
#include "come/skeleton/json_depth.hpp"

namespace come::gltf {
namespace {

constexpr int kMaxJsonDepth = 64;

// Images are never needed for a character's skeleton and colours; not decoding them keeps
// stb_image away from hostile bytes.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
    return true;
}

struct FsData {
    std::string baseDir;
    size_t maxBytes;
};

bool fsExists(const std::string& path, void* user) {
    auto* fs = static_cast<FsData*>(user);
    if (fs->baseDir.empty()) return false;
    std::error_code ec;
    return std::filesystem::is_regular_file(path, ec);
}
std::string fsExpand(const std::string& path, void*) {
    return path;
}
bool fsRead(std::vector<unsigned char>* out, std::string* err, const std::string& path,
            void* user) {
    auto* fs = static_cast<FsData*>(user);
    if (fs->baseDir.empty()) {
        if (err) *err += "external file '" + path + "' refused (no base folder)\n";
        return false;
    }
    try {
        const std::string bytes = readFileLimited(path, fs->maxBytes);
        out->assign(bytes.begin(), bytes.end());
        return true;
    } catch (const std::exception& e) {
        if (err) *err += std::string(e.what()) + "\n";
        return false;
    }
}
bool fsWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "writing refused\n";
    return false;
}

uint32_t readU32(std::string_view bytes, size_t at) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;  // GLB is little-endian, as every supported host
}

// Checks the GLB container (header and chunk lengths) and returns the JSON chunk so that its
// nesting can be bounded before tinygltf parses it.
std::string_view glbJsonChunk(std::string_view bytes, const std::string& file) {
    auto fail = [&](const std::string& m) { throw std::runtime_error(file + ": GLB " + m); };
    if (bytes.size() < 20) fail("file shorter than its 12-byte header and a chunk header");
    if (readU32(bytes, 4) != 2) fail("version " + std::to_string(readU32(bytes, 4)) + " (need 2)");
    const uint64_t total = readU32(bytes, 8);
    if (total > bytes.size())
        fail("header length " + std::to_string(total) + " exceeds the file size " +
             std::to_string(bytes.size()));
    const uint64_t jsonLength = readU32(bytes, 12);
    if (readU32(bytes, 16) != 0x4E4F534Au) fail("first chunk is not JSON");
    if (20 + jsonLength > total) fail("JSON chunk length runs past the end of the file");
    uint64_t at = 20 + jsonLength;
    if (at + 8 <= total) {
        const uint64_t binLength = readU32(bytes, at);
        if (at + 8 + binLength > total) fail("BIN chunk length runs past the end of the file");
    } else if (at != total && at + 8 > total) {
        fail("trailing bytes after the JSON chunk are not a chunk");
    }
    return bytes.substr(20, jsonLength);
}

int componentSize(int type) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return 4;
        default:
            return 0;
    }
}

int componentCount(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR:
            return 1;
        case TINYGLTF_TYPE_VEC2:
            return 2;
        case TINYGLTF_TYPE_VEC3:
            return 3;
        case TINYGLTF_TYPE_VEC4:
            return 4;
        case TINYGLTF_TYPE_MAT2:
            return 4;
        case TINYGLTF_TYPE_MAT3:
            return 9;
        case TINYGLTF_TYPE_MAT4:
            return 16;
        default:
            return 0;
    }
}

}  // namespace

float View::get(int64_t i, int c) const {
    const unsigned char* p = base + static_cast<size_t>(i) * stride;
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float v;
            std::memcpy(&v, p + 4 * c, 4);
            return v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
            const float v = p[c];
            return normalized ? v / 255.0f : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p + 2 * c, 2);
            return normalized ? v / 65535.0f : static_cast<float>(v);
        }
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            int8_t v;
            std::memcpy(&v, p + c, 1);
            return normalized ? std::max(v / 127.0f, -1.0f) : static_cast<float>(v);
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            int16_t v;
            std::memcpy(&v, p + 2 * c, 2);
            return normalized ? std::max(v / 32767.0f, -1.0f) : static_cast<float>(v);
        }
        default:
            return 0.0f;
    }
}

uint32_t View::getUint(int64_t i) const {
    const unsigned char* p = base + static_cast<size_t>(i) * stride;
    if (componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) return p[0];
    if (componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
    }
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

// Validates accessor `index` against its bufferView and buffer, then returns a view. `what`
// says what the accessor is for; `types` the accepted (components, componentType) pairs.
View viewAccessor(const Context& ctx, int index, const std::string& what, int components,
                  std::initializer_list<int> componentTypes, int64_t maxCount) {
    const auto& model = ctx.model;
    const std::string where = "accessor " + std::to_string(index) + " (" + what + ")";
    if (index < 0 || index >= static_cast<int>(model.accessors.size()))
        ctx.fail(where, "index out of range");
    const tinygltf::Accessor& a = model.accessors[index];
    if (a.sparse.isSparse) ctx.fail(where, "sparse accessors are not supported");
    if (componentCount(a.type) != components)
        ctx.fail(where, "has " + std::to_string(componentCount(a.type)) + " components, expected " +
                            std::to_string(components));
    if (std::find(componentTypes.begin(), componentTypes.end(), a.componentType) ==
        componentTypes.end())
        ctx.fail(where, "component type " + std::to_string(a.componentType) + " not accepted");
    if (a.count == 0 || a.count > static_cast<size_t>(maxCount))
        ctx.fail(where, "count " + std::to_string(a.count) + " outside [1, " +
                            std::to_string(maxCount) + "]");
    if (a.bufferView < 0 || a.bufferView >= static_cast<int>(model.bufferViews.size()))
        ctx.fail(where, "bufferView " + std::to_string(a.bufferView) + " out of range");
    const tinygltf::BufferView& bv = model.bufferViews[a.bufferView];
    if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model.buffers.size()))
        ctx.fail(where, "bufferView " + std::to_string(a.bufferView) + " names buffer " +
                            std::to_string(bv.buffer) + " out of range");
    const auto& data = model.buffers[bv.buffer].data;
    const uint64_t element = static_cast<uint64_t>(componentSize(a.componentType)) * components;
    const uint64_t stride = bv.byteStride ? bv.byteStride : element;
    if (stride < element || stride > 252)
        ctx.fail(where, "byteStride " + std::to_string(bv.byteStride) + " invalid");
    // All terms are bounded (offsets by size_t, count by maxCount <= 2^32, stride <= 252), so the
    // 64-bit sums cannot overflow once the offsets are below 2^40.
    const uint64_t viewOffset = bv.byteOffset, viewLength = bv.byteLength, accOffset = a.byteOffset;
    if (viewOffset > (uint64_t(1) << 40) || viewLength > (uint64_t(1) << 40) ||
        accOffset > (uint64_t(1) << 40))
        ctx.fail(where, "offsets too large");
    if (viewOffset + viewLength > data.size())
        ctx.fail(where, "bufferView " + std::to_string(a.bufferView) +
                            " runs past the end of its buffer (" +
                            std::to_string(viewOffset + viewLength) + " > " +
                            std::to_string(data.size()) + " bytes)");
    const uint64_t end = accOffset + (static_cast<uint64_t>(a.count) - 1) * stride + element;
    if (end > viewLength)
        ctx.fail(where, "runs past the end of bufferView " + std::to_string(a.bufferView) + " (" +
                            std::to_string(end) + " > " + std::to_string(viewLength) + " bytes)");
    if (componentSize(a.componentType) > 1 &&
        ((viewOffset + accOffset) % componentSize(a.componentType) != 0 ||
         stride % componentSize(a.componentType) != 0))
        ctx.fail(where, "is not aligned to its component size");
    View v;
    v.base = data.data() + viewOffset + accOffset;
    v.stride = stride;
    v.count = static_cast<int64_t>(a.count);
    v.components = components;
    v.componentType = a.componentType;
    v.normalized = a.normalized;
    return v;
}

void parseModel(std::string_view bytes, const std::string& file, const std::string& baseDir,
                const CharacterLimits& limits, tinygltf::Model& model) {
    if (bytes.size() > limits.maxFileBytes)
        throw std::runtime_error(file + ": larger than " + std::to_string(limits.maxFileBytes) +
                                 " bytes");
    const bool binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
    checkJsonNesting(binary ? glbJsonChunk(bytes, file) : bytes, kMaxJsonDepth, file);
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(skipImage, nullptr);
    FsData fs{baseDir, limits.maxFileBytes};
    loader.SetFsCallbacks({fsExists, fsExpand, fsRead, fsWrite, &fs});
    std::string err, warn;
    bool ok = false;
    try {
        if (binary)
            ok = loader.LoadBinaryFromMemory(&model, &err, &warn,
                                             reinterpret_cast<const unsigned char*>(bytes.data()),
                                             static_cast<unsigned int>(bytes.size()), baseDir);
        else
            ok = loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                            static_cast<unsigned int>(bytes.size()), baseDir);
    } catch (const std::exception& e) {
        throw std::runtime_error(file + ": glTF parse error: " + e.what());
    }
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
        throw std::runtime_error(file +
                                 ": not a valid glTF: " + (err.empty() ? "unknown error" : err));
    }
}

std::string nodeName(const tinygltf::Model& model, int n) {
    return model.nodes[n].name.empty() ? "node" + std::to_string(n) : model.nodes[n].name;
}

}  // namespace come::gltf
