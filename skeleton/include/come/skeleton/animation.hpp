#pragma once
// An animation on a character's skeleton: per-frame local rotation and translation of every
// bone (scale stays at the rest scale), sampled at a fixed frame rate.
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "come/skeleton/character.hpp"

namespace come {

struct Animation {
    float fps = 20.0f;
    int frames = 0;
    int bones = 0;
    std::vector<glm::quat> rotations;     // frames x bones, local
    std::vector<glm::vec3> translations;  // frames x bones, local
    // For in-place animations: the ground-plane (XZ) motion removed from the root bone, per
    // frame, in the character's units: the translation an engine applies to the character's
    // object to get the original motion back. Empty otherwise.
    std::vector<glm::vec3> rootTrack;

    glm::quat& rotation(int f, int b) { return rotations[index(f, b)]; }
    const glm::quat& rotation(int f, int b) const { return rotations[index(f, b)]; }
    glm::vec3& translation(int f, int b) { return translations[index(f, b)]; }
    const glm::vec3& translation(int f, int b) const { return translations[index(f, b)]; }
    size_t index(int f, int b) const {
        return static_cast<size_t>(f) * static_cast<size_t>(bones) + static_cast<size_t>(b);
    }
};

// `frames` frames of the rest pose.
Animation restAnimation(const Skeleton& skeleton, int frames, float fps);
// Sizes match the skeleton, fps in (0, 1000], finite values, unit rotations; throws naming `what`.
void validateAnimation(const Skeleton& skeleton, const Animation& animation,
                       const std::string& what);
// Global transforms of every bone at one frame (rest scales applied).
std::vector<glm::mat4> animationGlobals(const Skeleton& skeleton, const Animation& animation,
                                        int frame);
std::vector<glm::vec3> animationGlobalPositions(const Skeleton& skeleton,
                                                const Animation& animation, int frame);
// Makes every bone's rotation track sign-continuous (q and -q are the same rotation; a track
// that flips sign interpolates the long way round).
void makeRotationsContinuous(Animation& animation);

}  // namespace come
