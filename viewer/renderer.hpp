#pragma once
// Scene drawing that is not the character: the ground grid and batches of coloured lines and
// points (skeleton overlay, root trajectory, foot contacts, the trajectory tool's path).
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "gl.hpp"
#include "shader_program.hpp"

namespace come::viewer {

inline constexpr glm::vec4 kBackground{0.30f, 0.34f, 0.40f, 1.0f};

struct ColoredVertex {
    glm::vec3 position;
    glm::vec4 color;
};

class Renderer {
  public:
    Renderer();  // needs a current GL 3.3 context
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    void beginFrame(int width, int height, const glm::mat4& viewProj, const glm::vec3& eye);
    void drawGround();
    // Pairs of vertices; `onTop` draws without depth test (overlays that must stay visible).
    void drawLines(const std::vector<ColoredVertex>& vertices, float width, bool onTop);
    void drawPoints(const std::vector<ColoredVertex>& vertices, float size, bool onTop);

  private:
    void upload(const std::vector<ColoredVertex>& vertices);
    ShaderProgram ground_, lines_, points_;
    GLuint groundVao_ = 0, groundVbo_ = 0, vao_ = 0, vbo_ = 0;
    glm::mat4 viewProj_{1.0f};
    glm::vec3 eye_{0.0f};
};

}  // namespace come::viewer
