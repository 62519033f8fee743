#pragma once
// Characters and animations from what Assimp reads (FBX, DAE, BVH, glTF, ...), flattened into
// the project's structs. Assimp is the independent reader the exports are checked against.
#include <string>

#include "come/skeleton/animation.hpp"
#include "come/skeleton/character.hpp"

namespace come {

// The skeleton is every node that a mesh bone names plus its ancestors (all nodes when the file
// has no skinned mesh, as a BVH); meshes are the triangles of the skinned meshes, in a common
// model space. Throws std::runtime_error naming the file and what is wrong.
Character loadCharacterAssimp(const std::string& path, const CharacterLimits& limits = {});

struct AssimpAnimated {
    Character character;
    Animation animation;  // the file's first animation, sampled at `fps` from time 0
};

// The character plus its first animation sampled at `fps` (keys interpolated: lerp for
// translations, slerp for rotations). Bones without a channel keep their rest transform.
AssimpAnimated loadAnimatedAssimp(const std::string& path, float fps,
                                  const CharacterLimits& limits = {});

}  // namespace come
