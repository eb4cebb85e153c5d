#version 330 core
// Shades the smoothed fluid depth as water over the background (van der Laan et al. 2009):
// normals from the depth, Fresnel (Schlick) reflection of a sky, the background refracted by
// an offset that grows with the normal and the thickness, Beer-Lambert absorption by the
// thickness towards the colour of deep water, and a specular highlight. Pixels without fluid
// show the background unchanged. The depth written is the nearest of fluid and scene.

in vec2 vUv;
uniform vec2 uViewOrigin;  // the viewport's corner in the target framebuffer (window: beside the panels)

uniform sampler2D uBackground;  // RGBA8, everything but the fluid
uniform sampler2D uSceneDepth;  // depth buffer: nearest of scene and (unsmoothed) fluid
uniform sampler2D uThickness;   // summed chord lengths, world units
uniform sampler2D uDepth;       // smoothed view distance, 0 = no fluid
uniform mat4 uProjection;
uniform mat4 uInverseView;
uniform vec3 uUp;               // world up, for the sky
uniform vec3 uLightDir;         // view space, unit length, towards the light
uniform float uDiameter;        // particle diameter (twice the point radius), world units
uniform vec3 uBackgroundColor;

out vec4 fragColor;

// Absorption per particle diameter of thickness (red goes first, as in water) and the colour
// that thick water tends to.
const vec3 kAbsorption = vec3(0.55, 0.16, 0.08);
const vec3 kDeepWater = vec3(0.05, 0.32, 0.52);
const vec3 kZenith = vec3(0.30, 0.50, 0.80);
const vec3 kHorizon = vec3(0.80, 0.86, 0.92);
const float kRefraction = 0.012;  // uv offset per unit of normal and thickness (saturating)
const float kF0 = 0.06;  // reflectance facing the view: water is 0.02; more, so the sky reads at the angles a tank is seen from

ivec2 gSize;

vec3 viewPosition(ivec2 p, float z) {
    vec2 ndc = (vec2(p) + 0.5) / vec2(gSize) * 2.0 - 1.0;
    return vec3(ndc.x * z / uProjection[0][0], ndc.y * z / uProjection[1][1], -z);
}

// The difference towards the neighbour along d whose depth is closer to z (so an edge does not
// bend the normal), or a flat step when neither side has fluid.
vec3 tangent(ivec2 c, ivec2 d, float z, vec3 p) {
    ivec2 a = clamp(c + d, ivec2(0), gSize - 1), b = clamp(c - d, ivec2(0), gSize - 1);
    float za = texelFetch(uDepth, a, 0).r, zb = texelFetch(uDepth, b, 0).r;
    bool useA = za > 0.0 && (zb <= 0.0 || abs(za - z) <= abs(z - zb));
    if (useA) return viewPosition(c + d, za) - p;
    if (zb > 0.0) return p - viewPosition(c - d, zb);
    return viewPosition(c + d, z) - p;
}

void main() {
    gSize = textureSize(uDepth, 0);
    ivec2 c = ivec2(gl_FragCoord.xy - uViewOrigin);
    gl_FragDepth = texelFetch(uSceneDepth, c, 0).r;
    float z = texelFetch(uDepth, c, 0).r;
    if (z <= 0.0) {
        fragColor = vec4(texelFetch(uBackground, c, 0).rgb, 1.0);
        return;
    }
    vec3 p = viewPosition(c, z);
    vec3 n = normalize(cross(tangent(c, ivec2(1, 0), z, p), tangent(c, ivec2(0, 1), z, p)));
    vec3 v = normalize(-p);
    if (dot(n, v) < 0.0) n = -n;

    float cosine = clamp(dot(n, v), 0.0, 1.0);
    float fresnel = kF0 + (1.0 - kF0) * pow(1.0 - cosine, 5.0);
    vec3 reflected = mat3(uInverseView) * reflect(-v, n);
    float up = dot(reflected, uUp);
    vec3 sky = up >= 0.0 ? mix(kHorizon, kZenith, sqrt(up)) : mix(kHorizon, uBackgroundColor, min(-4.0 * up, 1.0));

    float thickness = texelFetch(uThickness, c, 0).r / uDiameter;
    vec2 offset = n.xy * kRefraction * (1.0 - exp(-0.25 * thickness));
    vec3 behind = texture(uBackground, vUv + offset).rgb;
    vec3 transmitted = exp(-kAbsorption * thickness);
    // Light scattered inside thick water is lit like a diffuse surface, so shapes read.
    vec3 scattered = kDeepWater * (0.55 + 0.45 * max(dot(n, uLightDir), 0.0));
    vec3 refracted = mix(scattered, behind, transmitted);

    vec3 halfway = normalize(uLightDir + v);
    float specular = pow(max(dot(n, halfway), 0.0), 120.0);
    fragColor = vec4(mix(refracted, sky, fresnel) + vec3(0.7 * specular), 1.0);
}
