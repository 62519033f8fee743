#pragma once
// A linked GLSL program built from two files of the shaders/ folder; errors name the file and
// carry the driver's log.
#include <filesystem>
#include <string>

#include <glm/mat4x4.hpp>

#include "gl.hpp"

namespace come::viewer {

// shaders/ next to the executable's source tree (COME_SHADER_DIR), or $COME_SHADER_DIR.
std::filesystem::path shaderDirectory();

class ShaderProgram {
  public:
    ShaderProgram() = default;
    ShaderProgram(const std::string& vertexFile, const std::string& fragmentFile);
    ~ShaderProgram();
    ShaderProgram(const ShaderProgram&) = delete;
    ShaderProgram& operator=(const ShaderProgram&) = delete;
    ShaderProgram(ShaderProgram&& other) noexcept;
    ShaderProgram& operator=(ShaderProgram&& other) noexcept;

    void use() const { glUseProgram(id_); }
    GLint location(const char* name) const { return glGetUniformLocation(id_, name); }
    void set(const char* name, const glm::mat4& m) const;
    void set(const char* name, const glm::vec4& v) const;
    void set(const char* name, const glm::vec3& v) const;
    void set(const char* name, float v) const;
    void set(const char* name, int v) const;

  private:
    GLuint id_ = 0;
};

}  // namespace come::viewer
