#version 330 core
// A drop of spray: a soft white disc, lit a little like a sphere, most opaque at its centre.

in vec3 vCenterView;

uniform mat4 uProjection;
uniform float uRadius;
uniform vec3 uLightDir;  // view space, unit length, towards the light

out vec4 fragColor;

void main() {
    vec2 p = gl_PointCoord * 2.0 - 1.0;
    p.y = -p.y;
    float r2 = dot(p, p);
    if (r2 > 1.0) discard;
    vec3 normal = vec3(p, sqrt(1.0 - r2));
    vec4 clip = uProjection * vec4(vCenterView + normal * uRadius, 1.0);
    gl_FragDepth = 0.5 * (gl_DepthRange.diff * clip.z / clip.w + gl_DepthRange.near + gl_DepthRange.far);
    float light = 0.75 + 0.25 * max(dot(normal, uLightDir), 0.0);
    fragColor = vec4(vec3(0.92, 0.96, 1.0) * light, 0.7 * (1.0 - r2 * r2));
}
