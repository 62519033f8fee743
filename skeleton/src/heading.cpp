#include "come/skeleton/heading.hpp"

#include <cmath>

namespace come {

namespace {
constexpr float kPi = 3.14159265358979f;
}

float wrapHeading(float heading) {
    const float h = std::remainder(heading, 2.0f * kPi);  // [-pi, pi]
    return h <= -kPi ? h + 2.0f * kPi : h;
}

float headingOf(float dx, float dz) {
    return wrapHeading(std::atan2(dx, dz));
}

glm::vec3 turnedBy(const glm::vec3& p, float heading) {
    const float c = std::cos(heading), s = std::sin(heading);
    return {c * p.x + s * p.z, p.y, -s * p.x + c * p.z};
}

JointClip turnedBy(JointClip clip, float heading) {
    if (heading == 0.0f) return clip;
    for (glm::vec3& p : clip.positions) p = turnedBy(p, heading);
    return clip;
}

}  // namespace come
