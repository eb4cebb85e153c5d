#version 330 core
// One direction of the separable depth filter: a bilateral filter whose spatial part is a
// Gaussian in pixels with a radius that follows the size of a particle on screen (near fluid is
// filtered over more pixels than far fluid), and whose range part is a narrow window: a
// Tukey biweight of the depth difference that falls smoothly to zero at uRange, so a sample
// more than uRange nearer or farther than the centre belongs to another surface and is
// ignored, as are pixels without fluid (0). Surfaces that overlap on screen therefore stay
// apart, and the silhouette does not move. The window is symmetric, so a plane seen at an
// angle stays a plane, and smooth, so neighbouring pixels do not jump as samples leave it.

uniform sampler2D uDepth;   // view distance, 0 = no fluid
uniform vec2 uDirection;    // (1, 0) or (0, 1)
uniform float uRadius;      // world radius of a surface sphere
uniform float uPixelsPerUnit;
uniform float uFilterRadii; // filter radius in sphere radii on screen
uniform float uMaxPixels;
uniform int uMaxTaps;       // taps on each side at most
uniform float uRange;       // world units

out float smoothed;

void main() {
    ivec2 size = textureSize(uDepth, 0);
    ivec2 c = ivec2(gl_FragCoord.xy);
    float zc = texelFetch(uDepth, c, 0).r;
    if (zc <= 0.0) {
        smoothed = 0.0;
        return;
    }
    float radiusPx = clamp(uFilterRadii * uRadius * uPixelsPerUnit / zc, 1.0, uMaxPixels);
    float sigma = 0.5 * radiusPx;
    int reach = int(ceil(radiusPx));
    int stride = max(1, (reach + uMaxTaps - 1) / uMaxTaps);
    int taps = reach / stride;  // on each side; the centre (i = 0) is always a tap
    float spatial = -0.5 / (sigma * sigma);
    ivec2 dir = ivec2(uDirection);
    float sum = 0.0, weights = 0.0;
    for (int k = -taps; k <= taps; ++k) {
        int i = k * stride;
        ivec2 q = clamp(c + dir * i, ivec2(0), size - 1);
        float z = texelFetch(uDepth, q, 0).r;
        float d = (z - zc) / uRange;
        if (z <= 0.0 || abs(d) >= 1.0) continue;
        float range = 1.0 - d * d;
        float w = exp(spatial * float(i * i)) * range * range;
        sum += w * z;
        weights += w;
    }
    smoothed = sum / weights;  // the centre itself has weight 1
}
