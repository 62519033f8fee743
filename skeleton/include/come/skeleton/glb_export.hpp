#pragma once
// Binary glTF 2.0 (.glb) export of a character with its skin, meshes, materials and an
// animation, written so that the Khronos glTF-Validator reports no errors: unit quaternions,
// normalised weights and normals, accessor bounds, aligned buffer views, a single skin root.
#include <filesystem>
#include <string>

#include "come/skeleton/animation.hpp"
#include "come/skeleton/character.hpp"

namespace come {

struct GlbExportOptions {
    std::string animationName = "come";
    bool includeMeshes = true;
    // With an in-place animation (non-empty rootTrack): also write a "root_motion" node whose
    // translation carries the removed root track, for engines that move characters themselves.
    bool rootMotionNode = true;
};

// The GLB bytes. `animation` may be null (skin and meshes only). Throws std::runtime_error when
// the character or the animation is inconsistent.
std::string encodeGlb(const Character& character, const Animation* animation,
                      const GlbExportOptions& options = {});
// encodeGlb written through writeFileAtomically.
void writeGlb(const std::filesystem::path& path, const Character& character,
              const Animation* animation, const GlbExportOptions& options = {});

}  // namespace come
