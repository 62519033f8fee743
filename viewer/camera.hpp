#pragma once
// An orbit camera around a target point: yaw/pitch/distance, pan moves the target, zoom scales
// the distance. Pure math (no GL), so tests project points with exactly the viewer's camera.
#include <optional>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace come::viewer {

struct Camera {
    glm::vec3 target{0.0f, 0.9f, 0.0f};
    float yawDegrees = 35.0f;    // about +Y; 0 looks along -Z from +Z
    float pitchDegrees = 15.0f;  // above the horizon
    float distance = 4.5f;
    float fovYDegrees = 45.0f;

    glm::vec3 eye() const;
    glm::mat4 view() const;
    glm::mat4 projection(float aspect) const;
    glm::mat4 viewProjection(int width, int height) const;

    void orbit(float dxPixels, float dyPixels);
    void pan(float dxPixels, float dyPixels, int heightPixels);
    void zoom(float wheelSteps);

    // Pixel (origin top-left, y down) where a world point lands; nullopt behind the camera.
    std::optional<glm::vec2> project(const glm::vec3& world, int width, int height) const;
    // Where the ray through a pixel meets the ground plane y = 0; nullopt when it does not.
    std::optional<glm::vec3> groundHit(const glm::vec2& pixel, int width, int height) const;
};

// The camera the viewer starts with for a clip whose pelvis is at `pelvis` (the headless shots
// and the tests use this).
Camera framingCamera(const glm::vec3& pelvis);

}  // namespace come::viewer
