#pragma once
// GLFW, the GL 3.3 core context, the function loader and Dear ImGui's context and backends, set
// up in that order and torn down in reverse.
#include <string>

struct GLFWwindow;

namespace come::viewer {

class WindowContext {
  public:
    WindowContext(int width, int height, const std::string& title, bool vsync);
    ~WindowContext();
    WindowContext(const WindowContext&) = delete;
    WindowContext& operator=(const WindowContext&) = delete;
    GLFWwindow* window() const { return window_; }
    std::string rendererName() const;

  private:
    GLFWwindow* window_ = nullptr;
    bool imgui_ = false;
};

}  // namespace come::viewer
