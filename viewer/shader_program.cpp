#include "shader_program.hpp"

#include <cstdlib>
#include <stdexcept>
#include <utility>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

#include "come/skeleton/atomic_file.hpp"

namespace come::viewer {
namespace {

GLuint compile(GLenum type, const std::filesystem::path& path) {
    const std::string source = readFileLimited(path, size_t(1) << 20);
    const GLuint shader = glCreateShader(type);
    const char* text = source.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        std::vector<char> log(4096, '\0');
        glGetShaderInfoLog(shader, GLsizei(log.size()), nullptr, log.data());
        glDeleteShader(shader);
        throw std::runtime_error(path.string() + ": compile error: " + log.data());
    }
    return shader;
}

}  // namespace

std::filesystem::path shaderDirectory() {
    if (const char* env = std::getenv("COME_SHADER_DIR"); env && *env) return env;
    return COME_SHADER_DIR;
}

ShaderProgram::ShaderProgram(const std::string& vertexFile, const std::string& fragmentFile) {
    const auto dir = shaderDirectory();
    const GLuint vs = compile(GL_VERTEX_SHADER, dir / vertexFile);
    GLuint fs = 0;
    try {
        fs = compile(GL_FRAGMENT_SHADER, dir / fragmentFile);
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    id_ = glCreateProgram();
    glAttachShader(id_, vs);
    glAttachShader(id_, fs);
    glLinkProgram(id_);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(id_, GL_LINK_STATUS, &ok);
    if (!ok) {
        std::vector<char> log(4096, '\0');
        glGetProgramInfoLog(id_, GLsizei(log.size()), nullptr, log.data());
        glDeleteProgram(id_);
        id_ = 0;
        throw std::runtime_error(vertexFile + " + " + fragmentFile + ": link error: " + log.data());
    }
}

ShaderProgram::~ShaderProgram() {
    if (id_) glDeleteProgram(id_);
}

ShaderProgram::ShaderProgram(ShaderProgram&& other) noexcept : id_(std::exchange(other.id_, 0)) {}

ShaderProgram& ShaderProgram::operator=(ShaderProgram&& other) noexcept {
    if (this != &other) {
        if (id_) glDeleteProgram(id_);
        id_ = std::exchange(other.id_, 0);
    }
    return *this;
}

void ShaderProgram::set(const char* name, const glm::mat4& m) const {
    glUniformMatrix4fv(location(name), 1, GL_FALSE, glm::value_ptr(m));
}
void ShaderProgram::set(const char* name, const glm::vec4& v) const {
    glUniform4fv(location(name), 1, glm::value_ptr(v));
}
void ShaderProgram::set(const char* name, const glm::vec3& v) const {
    glUniform3fv(location(name), 1, glm::value_ptr(v));
}
void ShaderProgram::set(const char* name, float v) const {
    glUniform1f(location(name), v);
}
void ShaderProgram::set(const char* name, int v) const {
    glUniform1i(location(name), v);
}

}  // namespace come::viewer
