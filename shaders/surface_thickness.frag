#version 330 core
// Thickness: each fluid sphere adds the length of the view ray inside it (blended additively).
// The depth test against the background keeps fluid hidden by an obstacle out of the sum.

in vec3 vCenterView;

uniform float uRadius;

out float thickness;

void main() {
    vec2 p = gl_PointCoord * 2.0 - 1.0;
    float r2 = dot(p, p);
    if (r2 > 1.0) discard;
    thickness = 2.0 * uRadius * sqrt(1.0 - r2);
}
