#pragma once
// BVH export of an animation on a character's hierarchy (or on the built-in SMPL skeleton),
// through the project's BVH writer. Bones become joints in depth-first order; bones whose
// translation moves (the root, a pelvis under a fixed root) get position channels.
#include <filesystem>

#include "come/skeleton/animation.hpp"
#include "come/skeleton/bvh.hpp"
#include "come/skeleton/character.hpp"

namespace come {

// Rotation channel order of the exported joints (as the Bandai Namco files: Z X Y).
BvhClip animationToBvh(const Skeleton& skeleton, const Animation& animation);
// animationToBvh then writeBvh (atomic).
void writeAnimationBvh(const std::filesystem::path& path, const Skeleton& skeleton,
                       const Animation& animation);

}  // namespace come
