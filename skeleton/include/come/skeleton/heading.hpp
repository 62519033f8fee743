#pragma once
// Headings: yaws about +Y through the origin, the way a clip faces over the ground (0 along +Z,
// HumanML3D's forward at frame 0; pi/2 along +X).
#include <glm/glm.hpp>

#include "come/skeleton/humanml3d.hpp"

namespace come {

// `heading` wrapped into (-pi, pi].
float wrapHeading(float heading);
// The heading of a direction over the ground, in (-pi, pi].
float headingOf(float dx, float dz);

// Turned by `heading` about +Y through the origin: +Z goes to the direction headingOf calls
// `heading`.
glm::vec3 turnedBy(const glm::vec3& p, float heading);
JointClip turnedBy(JointClip clip, float heading);

}  // namespace come
