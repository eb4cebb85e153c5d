#version 330 core
// Shades a point sprite as a sphere and writes the sphere surface's depth, so that
// particles which overlap intersect as spheres rather than as flat discs.

in vec3 vCenterView;
in vec3 vColor;

uniform mat4 uProjection;
uniform float uRadius;
uniform vec3 uLightDir;  // view space, unit length, towards the light

out vec4 fragColor;

void main() {
    vec2 p = gl_PointCoord * 2.0 - 1.0;
    p.y = -p.y;  // gl_PointCoord starts at the top-left corner
    float r2 = dot(p, p);
    if (r2 > 1.0) discard;
    vec3 normal = vec3(p, sqrt(1.0 - r2));

    vec3 surface = vCenterView + normal * uRadius;
    vec4 clip = uProjection * vec4(surface, 1.0);
    float ndcDepth = clip.z / clip.w;
    gl_FragDepth = 0.5 * (gl_DepthRange.diff * ndcDepth + gl_DepthRange.near + gl_DepthRange.far);

    float diffuse = max(dot(normal, uLightDir), 0.0);
    vec3 halfway = normalize(uLightDir + vec3(0.0, 0.0, 1.0));
    float specular = pow(max(dot(normal, halfway), 0.0), 48.0);
    fragColor = vec4(vColor * (0.3 + 0.7 * diffuse) + vec3(0.3 * specular), 1.0);
}
