#version 330 core
// One direction of the separable depth filter: a bilateral filter whose spatial part is a
// Gaussian in pixels with a radius that follows the size of a particle on screen (near fluid is
// filtered over more pixels than far fluid), and whose range part is a narrow window (after
// Truong & Yuksel 2018) around the plane through the centre: a Tukey biweight of a sample's
// distance from that plane, which falls smoothly to zero at uRange. A sample further off
// belongs to another surface and is ignored, as are pixels without fluid (0), so surfaces that
// overlap on screen stay apart and the silhouette does not move.
//
// The plane's slope along the pass comes from the depth half the filter radius away on either
// side (the flatter side where they disagree, bounded to surfaces at least 14 degrees from the
// view ray), so a surface seen at a grazing angle is filtered over its whole radius rather than
// only where its depth happens to be close to the centre's, and a one-sided neighbourhood at an
// edge does not pull the depth along the slope.

uniform sampler2D uDepth;   // view distance, 0 = no fluid
uniform vec2 uDirection;    // (1, 0) or (0, 1)
uniform float uRadius;      // world radius of a surface sphere
uniform float uPixelsPerUnit;
uniform float uFilterRadii; // filter radius in sphere radii on screen
uniform float uMaxPixels;
uniform int uMaxTaps;       // taps on each side at most
uniform float uRange;       // world units

out float smoothed;

float fetch(ivec2 p) {
    ivec2 size = textureSize(uDepth, 0);
    if (any(lessThan(p, ivec2(0))) || any(greaterThanEqual(p, size))) return 0.0;
    return texelFetch(uDepth, p, 0).r;
}

void main() {
    ivec2 c = ivec2(gl_FragCoord.xy);
    float zc = texelFetch(uDepth, c, 0).r;
    if (zc <= 0.0) {
        smoothed = 0.0;
        return;
    }
    ivec2 dir = ivec2(uDirection);
    float radiusPx = clamp(uFilterRadii * uRadius * uPixelsPerUnit / zc, 1.0, uMaxPixels);
    float sigma = 0.5 * radiusPx;
    int reach = int(ceil(radiusPx));
    int stride = max(1, (reach + uMaxTaps - 1) / uMaxTaps);
    int taps = reach / stride;  // on each side; the centre (i = 0) is always a tap

    // Depth slope per pixel along dir.
    int m = max(1, reach / 2);
    float maxSlope = 4.0 * zc / uPixelsPerUnit;  // one pixel spans zc / uPixelsPerUnit
    float za = fetch(c + dir * m), zb = fetch(c - dir * m);
    float ga = (za - zc) / float(m), gb = (zc - zb) / float(m);
    bool okA = za > 0.0 && abs(ga) <= maxSlope, okB = zb > 0.0 && abs(gb) <= maxSlope;
    float slope = 0.0;
    if (okA && okB) slope = abs(ga - gb) * float(m) < uRange ? 0.5 * (ga + gb) : (abs(ga) < abs(gb) ? ga : gb);
    else if (okA) slope = ga;
    else if (okB) slope = gb;

    float spatial = -0.5 / (sigma * sigma);
    float sum = 0.0, weights = 0.0;
    for (int k = -taps; k <= taps; ++k) {
        int i = k * stride;
        float z = fetch(c + dir * i);
        float onPlane = z - slope * float(i);  // the sample moved along the plane to the centre
        float d = (onPlane - zc) / uRange;
        if (z <= 0.0 || abs(d) >= 1.0) continue;
        float range = 1.0 - d * d;
        float w = exp(spatial * float(i * i)) * range * range;
        sum += w * onPlane;
        weights += w;
    }
    smoothed = sum / weights;  // the centre itself has weight 1
}
