#version 330 core
// Domain and obstacle boxes: edges as lines, obstacle faces as translucent triangles.

layout(location = 0) in vec3 aPosition;

uniform mat4 uViewProjection;

void main() {
    gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
