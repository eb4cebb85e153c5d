#version 330 core
// Spray: fluid particles with few neighbours (kind 2), as point sprites of the points' radius.

layout(location = 0) in vec3 aPosition;
layout(location = 2) in float aKind;  // 0 fluid, 1 obstacle, 2 spray

uniform mat4 uView;
uniform mat4 uProjection;
uniform float uRadius;         // world units
uniform float uPixelsPerUnit;  // pixels covered by one world unit at view distance 1

out vec3 vCenterView;

void main() {
    vec4 view = uView * vec4(aPosition, 1.0);
    vCenterView = view.xyz;
    if (aKind < 1.5) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume: dropped
        gl_PointSize = 1.0;
        return;
    }
    gl_Position = uProjection * view;
    gl_PointSize = max(2.0 * uRadius * uPixelsPerUnit / max(-view.z, 1e-6), 1.0);
}
