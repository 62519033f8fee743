#include "skinned_mesh.hpp"

#include <stdexcept>

namespace come::viewer {
namespace {

template <typename T>
GLuint arrayBuffer(const std::vector<T>& data) {
    GLuint buffer = 0;
    glGenBuffers(1, &buffer);
    glBindBuffer(GL_ARRAY_BUFFER, buffer);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(T)), data.data(), GL_STATIC_DRAW);
    return buffer;
}

}  // namespace

SkinnedMesh::SkinnedMesh(const Character& character) : program_("skinned.vert", "skinned.frag") {
    for (const auto& bone : character.skeleton.bones) inverseBind_.push_back(bone.inverseBind);
    if (inverseBind_.empty()) throw std::runtime_error(character.name + ": character has no bones");
    for (const auto& mesh : character.meshes) {
        if (mesh.indices.empty()) continue;
        Part part;
        glGenVertexArrays(1, &part.vao);
        glBindVertexArray(part.vao);
        part.vbo[0] = arrayBuffer(mesh.positions);
        glEnableVertexAttribArray(0);
        glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
        part.vbo[1] = arrayBuffer(mesh.normals);
        glEnableVertexAttribArray(1);
        glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
        part.vbo[2] = arrayBuffer(mesh.joints);
        glEnableVertexAttribArray(2);
        glVertexAttribIPointer(2, 4, GL_UNSIGNED_SHORT, 0, nullptr);
        part.vbo[3] = arrayBuffer(mesh.weights);
        glEnableVertexAttribArray(3);
        glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 0, nullptr);
        glGenBuffers(1, &part.ibo);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, part.ibo);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(mesh.indices.size() * sizeof(uint32_t)),
                     mesh.indices.data(), GL_STATIC_DRAW);
        part.indexCount = GLsizei(mesh.indices.size());
        if (mesh.material >= 0 && size_t(mesh.material) < character.materials.size())
            part.color = character.materials[size_t(mesh.material)].baseColor;
        part.color.w = 1.0f;
        glBindVertexArray(0);
        parts_.push_back(part);
    }
    glGenBuffers(1, &paletteBuffer_);
    glGenTextures(1, &paletteTexture_);
    palette_.resize(inverseBind_.size());
}

SkinnedMesh::~SkinnedMesh() {
    for (auto& part : parts_) {
        glDeleteBuffers(4, part.vbo);
        glDeleteBuffers(1, &part.ibo);
        glDeleteVertexArrays(1, &part.vao);
    }
    glDeleteTextures(1, &paletteTexture_);
    glDeleteBuffers(1, &paletteBuffer_);
}

void SkinnedMesh::draw(const std::vector<glm::mat4>& globals, const glm::mat4& model,
                       const glm::mat4& viewProj) {
    if (globals.size() != inverseBind_.size())
        throw std::runtime_error("skinned mesh: pose has " + std::to_string(globals.size()) +
                                 " bones, character " + std::to_string(inverseBind_.size()));
    for (size_t i = 0; i < globals.size(); ++i) palette_[i] = globals[i] * inverseBind_[i];
    glBindBuffer(GL_TEXTURE_BUFFER, paletteBuffer_);
    glBufferData(GL_TEXTURE_BUFFER, GLsizeiptr(palette_.size() * sizeof(glm::mat4)),
                 palette_.data(), GL_STREAM_DRAW);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_BUFFER, paletteTexture_);
    glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, paletteBuffer_);

    program_.use();
    program_.set("uPalette", 0);
    program_.set("uViewProj", viewProj);
    program_.set("uModel", model);
    program_.set("uLightDir", glm::vec3(0.4f, 0.8f, 0.5f));
    for (const auto& part : parts_) {
        program_.set("uColor", part.color);
        glBindVertexArray(part.vao);
        glDrawElements(GL_TRIANGLES, part.indexCount, GL_UNSIGNED_INT, nullptr);
    }
    glBindVertexArray(0);
    glBindTexture(GL_TEXTURE_BUFFER, 0);
}

}  // namespace come::viewer
