#version 330 core

in vec3 vNormalView;
in vec3 vPositionView;

uniform vec3 uColor;
uniform vec3 uLightDir;  // view space, unit length, towards the light

out vec4 fragColor;

void main() {
    vec3 n = normalize(vNormalView);
    if (!gl_FrontFacing) n = -n;  // the inside of a solid cut by the near plane
    vec3 toEye = normalize(-vPositionView);
    float diffuse = max(dot(n, uLightDir), 0.0);
    vec3 halfway = normalize(uLightDir + toEye);
    float specular = pow(max(dot(n, halfway), 0.0), 32.0);
    // A little light from the eye too, so faces turned from the light keep their shape.
    float rim = 0.15 * max(dot(n, toEye), 0.0);
    fragColor = vec4(uColor * (0.25 + 0.65 * diffuse + rim) + vec3(0.2 * specular), 1.0);
}
