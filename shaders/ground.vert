#version 330 core
// A large ground quad; the grid is computed per fragment so it stays crisp at any zoom.
layout(location = 0) in vec3 aPosition;
uniform mat4 uViewProj;
out vec3 vWorld;

void main() {
    vWorld = aPosition;
    gl_Position = uViewProj * vec4(aPosition, 1.0);
}
