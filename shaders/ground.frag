#version 330 core
in vec3 vWorld;
uniform vec3 uEye;
uniform vec4 uBackground;
out vec4 fragColor;

float gridLine(vec2 p, float spacing) {
    vec2 q = p / spacing;
    vec2 d = abs(fract(q - 0.5) - 0.5) / fwidth(q);
    return 1.0 - min(min(d.x, d.y), 1.0);
}

void main() {
    vec2 p = vWorld.xz;
    float minor = gridLine(p, 0.5);
    float major = gridLine(p, 2.0);
    vec3 color = vec3(0.36, 0.38, 0.42);
    color = mix(color, vec3(0.46, 0.48, 0.52), minor * 0.6);
    color = mix(color, vec3(0.58, 0.60, 0.64), major);
    // Axes: X red, Z blue.
    float ax = 1.0 - min(abs(vWorld.z) / fwidth(vWorld.z), 1.0);
    float az = 1.0 - min(abs(vWorld.x) / fwidth(vWorld.x), 1.0);
    color = mix(color, vec3(0.75, 0.3, 0.3), ax);
    color = mix(color, vec3(0.3, 0.4, 0.8), az);
    // Fades into the background with distance, so the horizon does not alias.
    float fade = clamp(length(vWorld - uEye) / 40.0, 0.0, 1.0);
    fragColor = vec4(mix(color, uBackground.rgb, fade * fade), 1.0);
}
