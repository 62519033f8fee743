#pragma once
// Private to the glTF readers: a parsed tinygltf model with bounds-checked access. tinygltf
// parses; nothing here trusts an index, offset or count before checking it.
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>

#include <tiny_gltf.h>

#include "come/skeleton/character.hpp"

namespace come::gltf {

struct Context {
    const tinygltf::Model& model;
    std::string file;
    const CharacterLimits& limits;

    [[noreturn]] void fail(const std::string& where, const std::string& message) const {
        throw std::runtime_error(file + ": " + where + ": " + message);
    }
};

// A validated view of one accessor's elements.
struct View {
    const unsigned char* base = nullptr;
    size_t stride = 0;
    int64_t count = 0;
    int components = 0;
    int componentType = 0;
    bool normalized = false;

    float get(int64_t i, int c) const;
    uint32_t getUint(int64_t i) const;
};

// Validates accessor `index` (components, component type, count <= maxCount, its bufferView
// and buffer bounds, alignment) and returns a view; errors name the accessor and `what`.
View viewAccessor(const Context& ctx, int index, const std::string& what, int components,
                  std::initializer_list<int> componentTypes, int64_t maxCount);

// Bounded parse: size limit, GLB container checks, JSON nesting bound, no image decoding,
// external buffers read (bounded) only below `baseDir` ("" refuses them).
void parseModel(std::string_view bytes, const std::string& file, const std::string& baseDir,
                const CharacterLimits& limits, tinygltf::Model& model);

// The bone name a node gets ("node<N>" when unnamed).
std::string nodeName(const tinygltf::Model& model, int node);

// The skeleton, meshes and materials of the model's character.
Character flatten(const Context& ctx);

}  // namespace come::gltf
