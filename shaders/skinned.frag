#version 330 core
in vec3 vNormal;
in vec3 vWorld;
uniform vec4 uColor;
uniform vec3 uLightDir;
out vec4 fragColor;

void main() {
    vec3 n = normalize(vNormal);
    // Hemisphere ambient plus one key light: readable shapes without shadows.
    float hemi = 0.5 + 0.5 * n.y;
    float key = max(dot(n, normalize(uLightDir)), 0.0);
    vec3 color = uColor.rgb * (0.45 + 0.25 * hemi + 0.45 * key);
    fragColor = vec4(min(color, vec3(1.0)), uColor.a);
}
