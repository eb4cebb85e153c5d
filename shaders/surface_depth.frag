#version 330 core
// The nearest point of each fluid sphere: its view distance into the colour target (0 is
// cleared for "no fluid") and its depth into the depth buffer, so the nearest sphere wins.

in vec3 vCenterView;

uniform mat4 uProjection;
uniform float uRadius;

out float viewDistance;

void main() {
    vec2 p = gl_PointCoord * 2.0 - 1.0;
    p.y = -p.y;  // gl_PointCoord starts at the top-left corner
    float r2 = dot(p, p);
    if (r2 > 1.0) discard;
    vec3 surface = vCenterView + vec3(p, sqrt(1.0 - r2)) * uRadius;
    vec4 clip = uProjection * vec4(surface, 1.0);
    gl_FragDepth = 0.5 * (gl_DepthRange.diff * clip.z / clip.w + gl_DepthRange.near + gl_DepthRange.far);
    viewDistance = -surface.z;
}
