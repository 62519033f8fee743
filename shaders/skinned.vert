#version 330 core
// GPU skinning: the joint palette (model-space skinning matrices) lives in a texture buffer,
// four RGBA32F texels per bone, so any bone count fits without uniform limits.
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in uvec4 aJoints;
layout(location = 3) in vec4 aWeights;
uniform samplerBuffer uPalette;
uniform mat4 uViewProj;
uniform mat4 uModel;
out vec3 vNormal;
out vec3 vWorld;

mat4 bone(uint index) {
    int base = int(index) * 4;
    return mat4(texelFetch(uPalette, base), texelFetch(uPalette, base + 1),
                texelFetch(uPalette, base + 2), texelFetch(uPalette, base + 3));
}

void main() {
    // Renormalised so that files whose weights do not sum to one still keep their volume.
    float total = aWeights.x + aWeights.y + aWeights.z + aWeights.w;
    vec4 w = total > 0.0 ? aWeights / total : vec4(1.0, 0.0, 0.0, 0.0);
    mat4 skin = w.x * bone(aJoints.x) + w.y * bone(aJoints.y) + w.z * bone(aJoints.z) +
                w.w * bone(aJoints.w);
    vec4 world = uModel * skin * vec4(aPosition, 1.0);
    vNormal = normalize(mat3(uModel * skin) * aNormal);
    vWorld = world.xyz;
    gl_Position = uViewProj * world;
}
