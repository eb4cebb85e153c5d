#version 330 core
// Shaped obstacles: their surfaces, shaded, in the solid's pose.

layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;

uniform mat4 uModel;       // the solid's pose: a rotation and a translation
uniform mat4 uView;
uniform mat4 uProjection;

out vec3 vNormalView;
out vec3 vPositionView;

void main() {
    vec4 view = uView * uModel * vec4(aPosition, 1.0);
    vPositionView = view.xyz;
    vNormalView = mat3(uView) * mat3(uModel) * aNormal;  // rigid: no inverse transpose needed
    gl_Position = uProjection * view;
}
