#include "camera.hpp"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace come::viewer {

glm::vec3 Camera::eye() const {
    const float yaw = glm::radians(yawDegrees), pitch = glm::radians(pitchDegrees);
    const glm::vec3 dir(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                        std::cos(yaw) * std::cos(pitch));
    return target + dir * distance;
}

glm::mat4 Camera::view() const {
    return glm::lookAt(eye(), target, glm::vec3(0, 1, 0));
}

glm::mat4 Camera::projection(float aspect) const {
    return glm::perspective(glm::radians(fovYDegrees), aspect, 0.05f, 200.0f);
}

glm::mat4 Camera::viewProjection(int width, int height) const {
    const float aspect = height > 0 ? float(width) / float(height) : 1.0f;
    return projection(aspect) * view();
}

void Camera::orbit(float dx, float dy) {
    yawDegrees = std::fmod(yawDegrees - dx * 0.3f, 360.0f);
    pitchDegrees = std::clamp(pitchDegrees + dy * 0.3f, -5.0f, 89.0f);
}

void Camera::pan(float dx, float dy, int heightPixels) {
    const glm::mat4 v = view();
    const glm::vec3 right(v[0][0], v[1][0], v[2][0]);
    const glm::vec3 up(v[0][1], v[1][1], v[2][1]);
    // World units per pixel at the target's depth, so the target follows the mouse.
    const float perPixel = 2.0f * distance * std::tan(glm::radians(fovYDegrees) * 0.5f) /
                           float(std::max(heightPixels, 1));
    target += (-dx * right + dy * up) * perPixel;
}

void Camera::zoom(float wheelSteps) {
    distance = std::clamp(distance * std::pow(0.9f, wheelSteps), 0.3f, 80.0f);
}

std::optional<glm::vec2> Camera::project(const glm::vec3& world, int width, int height) const {
    const glm::vec4 clip = viewProjection(width, height) * glm::vec4(world, 1.0f);
    if (clip.w <= 1e-6f) return std::nullopt;
    const glm::vec3 ndc = glm::vec3(clip) / clip.w;
    return glm::vec2((ndc.x * 0.5f + 0.5f) * float(width), (0.5f - ndc.y * 0.5f) * float(height));
}

std::optional<glm::vec3> Camera::groundHit(const glm::vec2& pixel, int width, int height) const {
    const glm::mat4 inv = glm::inverse(viewProjection(width, height));
    const float x = pixel.x / float(width) * 2.0f - 1.0f;
    const float y = 1.0f - pixel.y / float(height) * 2.0f;
    glm::vec4 nearPoint = inv * glm::vec4(x, y, -1.0f, 1.0f);
    glm::vec4 farPoint = inv * glm::vec4(x, y, 1.0f, 1.0f);
    const glm::vec3 a = glm::vec3(nearPoint) / nearPoint.w;
    const glm::vec3 b = glm::vec3(farPoint) / farPoint.w;
    const glm::vec3 d = b - a;
    if (std::abs(d.y) < 1e-9f) return std::nullopt;
    const float t = -a.y / d.y;
    if (t < 0.0f || t > 1.0f) return std::nullopt;
    return a + d * t;
}

Camera framingCamera(const glm::vec3& pelvis) {
    Camera camera;
    camera.target = glm::vec3(pelvis.x, 0.9f, pelvis.z);
    return camera;
}

}  // namespace come::viewer
