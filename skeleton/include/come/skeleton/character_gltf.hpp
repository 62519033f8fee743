#pragma once
// Characters from glTF 2.0 (.glb or .gltf with embedded or neighbouring buffers), parsed with
// tinygltf and then checked by this loader before any buffer is read: every accessor and
// bufferView is bounds-checked, counts are bounded, images are never decoded.
#include <string>
#include <string_view>

#include "come/skeleton/animation.hpp"
#include "come/skeleton/character.hpp"

namespace come {

// Reads the first skin that a mesh uses (or the first skin): the skeleton is its joints plus
// their ancestors; the meshes are the triangle primitives of the nodes that use that skin.
// Throws std::runtime_error naming the file and the node, accessor or field at fault.
Character loadCharacterGltf(const std::string& path, const CharacterLimits& limits = {});
// The same from bytes in memory; `baseDir` resolves external buffer URIs ("" refuses them).
Character parseCharacterGltf(std::string_view bytes, const std::string& nameForErrors,
                             const std::string& baseDir, const CharacterLimits& limits = {});

struct GltfAnimated {
    Character character;
    Animation animation;
};
// The character plus its first animation sampled at `fps` from time 0 to the last key (LINEAR
// and STEP samplers; rotations by slerp). Channels on nodes outside the skeleton are ignored;
// bones without channels keep their rest transform.
GltfAnimated loadAnimatedGltf(const std::string& path, float fps,
                              const CharacterLimits& limits = {});

}  // namespace come
