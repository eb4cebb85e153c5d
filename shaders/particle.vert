#version 330 core
// Particles as point sprites sized to their world radius. The fragment shader turns each
// sprite into a shaded sphere.

layout(location = 0) in vec3 aPosition;
layout(location = 1) in float aScalar;
layout(location = 2) in float aKind;  // 0 fluid, 1 obstacle

uniform mat4 uView;
uniform mat4 uProjection;
uniform float uRadius;         // world units
uniform float uPixelsPerUnit;  // pixels covered by one world unit at view distance 1
uniform float uScalarMin;
uniform float uScalarInvRange;
uniform int uColorByKind;      // 1: fixed colours per kind instead of the colour map
uniform int uShowObstacles;
uniform int uShowFluid;
uniform sampler1D uColorMap;
uniform int uColorMapSize;
uniform vec3 uObstacleGrey;
uniform vec3 uFluidKindColor;
uniform vec3 uObstacleKindColor;

out vec3 vCenterView;
out vec3 vColor;

void main() {
    bool obstacle = aKind > 0.5;
    vec4 view = uView * vec4(aPosition, 1.0);
    vCenterView = view.xyz;
    if (obstacle ? uShowObstacles == 0 : uShowFluid == 0) {
        // Outside the clip volume: the point is dropped before rasterisation.
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
        gl_PointSize = 1.0;
        vColor = vec3(0.0);
        return;
    }
    if (uColorByKind == 1) {
        vColor = obstacle ? uObstacleKindColor : uFluidKindColor;
    } else if (obstacle) {
        vColor = uObstacleGrey;
    } else {
        float t = clamp((aScalar - uScalarMin) * uScalarInvRange, 0.0, 1.0);
        // Texel centres, so t = 0 and t = 1 hit the first and last entries exactly.
        float n = float(uColorMapSize);
        vColor = texture(uColorMap, (t * (n - 1.0) + 0.5) / n).rgb;
    }
    gl_Position = uProjection * view;
    // The diameter 2r seen at depth d spans 2r / d units at distance 1, then scaled to pixels.
    gl_PointSize = max(2.0 * uRadius * uPixelsPerUnit / max(-view.z, 1e-6), 1.0);
}
