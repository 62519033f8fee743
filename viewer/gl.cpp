#include "gl.hpp"

#include <stdexcept>
#include <string>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#define COME_GL_DEFINE(type, name) type come_##name = nullptr;
COME_GL_FUNCTIONS(COME_GL_DEFINE)
#undef COME_GL_DEFINE

namespace come::gl {

void loadFunctions() {
#define COME_GL_LOAD(type, name)                                     \
    come_##name = reinterpret_cast<type>(glfwGetProcAddress(#name)); \
    if (!come_##name)                                                \
        throw std::runtime_error("OpenGL: function " #name " is missing (need 3.3 core)");
    COME_GL_FUNCTIONS(COME_GL_LOAD)
#undef COME_GL_LOAD
}

}  // namespace come::gl
