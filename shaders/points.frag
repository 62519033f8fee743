#version 330 core
// Round points: fragments outside the disc are discarded.
in vec4 vColor;
out vec4 fragColor;

void main() {
    vec2 d = gl_PointCoord * 2.0 - 1.0;
    if (dot(d, d) > 1.0) discard;
    fragColor = vColor;
}
