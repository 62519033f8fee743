#include "renderer.hpp"

#include <cstddef>

namespace come::viewer {

Renderer::Renderer()
    : ground_("ground.vert", "ground.frag"),
      lines_("lines.vert", "lines.frag"),
      points_("lines.vert", "points.frag") {
    const float s = 60.0f;
    const glm::vec3 quad[6] = {{-s, 0, -s}, {s, 0, -s}, {s, 0, s},
                               {-s, 0, -s}, {s, 0, s},  {-s, 0, s}};
    glGenVertexArrays(1, &groundVao_);
    glGenBuffers(1, &groundVbo_);
    glBindVertexArray(groundVao_);
    glBindBuffer(GL_ARRAY_BUFFER, groundVbo_);
    glBufferData(GL_ARRAY_BUFFER, sizeof(quad), quad, GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);

    glGenVertexArrays(1, &vao_);
    glGenBuffers(1, &vbo_);
    glBindVertexArray(vao_);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(ColoredVertex),
                          reinterpret_cast<void*>(offsetof(ColoredVertex, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(ColoredVertex),
                          reinterpret_cast<void*>(offsetof(ColoredVertex, color)));
    glBindVertexArray(0);
}

Renderer::~Renderer() {
    glDeleteBuffers(1, &groundVbo_);
    glDeleteVertexArrays(1, &groundVao_);
    glDeleteBuffers(1, &vbo_);
    glDeleteVertexArrays(1, &vao_);
}

void Renderer::beginFrame(int width, int height, const glm::mat4& viewProj, const glm::vec3& eye) {
    viewProj_ = viewProj;
    eye_ = eye;
    glViewport(0, 0, width, height);
    glClearColor(kBackground.x, kBackground.y, kBackground.z, kBackground.w);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_PROGRAM_POINT_SIZE);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
}

void Renderer::drawGround() {
    ground_.use();
    ground_.set("uViewProj", viewProj_);
    ground_.set("uEye", eye_);
    ground_.set("uBackground", kBackground);
    glBindVertexArray(groundVao_);
    // The ground never hides the lines drawn on it: they are lifted, and it writes depth.
    glDrawArrays(GL_TRIANGLES, 0, 6);
    glBindVertexArray(0);
}

void Renderer::upload(const std::vector<ColoredVertex>& vertices) {
    glBindVertexArray(vao_);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(ColoredVertex)),
                 vertices.data(), GL_STREAM_DRAW);
}

void Renderer::drawLines(const std::vector<ColoredVertex>& vertices, float width, bool onTop) {
    if (vertices.size() < 2) return;
    upload(vertices);
    lines_.use();
    lines_.set("uViewProj", viewProj_);
    lines_.set("uPointSize", 1.0f);
    if (onTop) glDisable(GL_DEPTH_TEST);
    glLineWidth(width);
    glDrawArrays(GL_LINES, 0, GLsizei(vertices.size() & ~size_t(1)));
    glLineWidth(1.0f);
    if (onTop) glEnable(GL_DEPTH_TEST);
    glBindVertexArray(0);
}

void Renderer::drawPoints(const std::vector<ColoredVertex>& vertices, float size, bool onTop) {
    if (vertices.empty()) return;
    upload(vertices);
    points_.use();
    points_.set("uViewProj", viewProj_);
    points_.set("uPointSize", size);
    if (onTop) glDisable(GL_DEPTH_TEST);
    glDrawArrays(GL_POINTS, 0, GLsizei(vertices.size()));
    if (onTop) glEnable(GL_DEPTH_TEST);
    glBindVertexArray(0);
}

}  // namespace come::viewer
