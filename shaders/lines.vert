#version 330 core
// Coloured lines and points in world space (skeleton overlay, trajectories, contacts).
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec4 aColor;
uniform mat4 uViewProj;
uniform float uPointSize;
out vec4 vColor;

void main() {
    vColor = aColor;
    gl_PointSize = uPointSize;
    gl_Position = uViewProj * vec4(aPosition, 1.0);
}
