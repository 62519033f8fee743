#pragma once
// A character's meshes on the GPU and its joint palette (a texture buffer), drawn with
// shaders/skinned.*. Built from come::Character, so loader types never reach the renderer.
#include <vector>

#include <glm/mat4x4.hpp>

#include "come/skeleton/character.hpp"
#include "gl.hpp"
#include "shader_program.hpp"

namespace come::viewer {

class SkinnedMesh {
  public:
    explicit SkinnedMesh(const Character& character);
    ~SkinnedMesh();
    SkinnedMesh(const SkinnedMesh&) = delete;
    SkinnedMesh& operator=(const SkinnedMesh&) = delete;

    // `globals`: every bone's global transform this frame (animationGlobals); `model` places the
    // character in the world (unit scale, sample offset).
    void draw(const std::vector<glm::mat4>& globals, const glm::mat4& model,
              const glm::mat4& viewProj);

  private:
    struct Part {
        GLuint vao = 0, vbo[4] = {0, 0, 0, 0}, ibo = 0;
        GLsizei indexCount = 0;
        glm::vec4 color{0.8f};
    };
    ShaderProgram program_;
    std::vector<Part> parts_;
    std::vector<glm::mat4> inverseBind_;
    std::vector<glm::mat4> palette_;
    GLuint paletteBuffer_ = 0, paletteTexture_ = 0;
};

}  // namespace come::viewer
