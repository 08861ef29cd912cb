// Cover pass paints (paper §5.2.1): what shows through the stencil, one premultiplied color per
// color buffer. RGB: one RGBA buffer. NChannel: inks 3i, 3i+1, 3i+2 complemented (α·(1 − ink))
// in layer i's RGB, alpha replicated in every layer's A, so fixed-function Normal blending
// composites all inks at once. The image and shading math is the CPU reference's
// (renderer/scene: ImagePaint::shadeRow, ShadingPaint::shadeRow), in the same sample units
// (0..uMax) with the same rounding, on the same tables the scene prepared.
const int kSolid = 0, kImage = 1, kImageMask = 2, kShading = 3, kPattern = 4, kLayer = 5;
const int kNearest = 0, kBilinear = 1, kBicubic = 2;
const int kFunction = 0, kAxial = 1, kRadial = 2;

uniform int uPaint; // kLayer: uTexels is a single-sample paint layer of the tile's size
uniform vec4 uColor[8];     // kSolid: the layers' colors; kImageMask: the paint color's layers
uniform vec2 uOrigin;       // device position of the framebuffer's pixel (0, 0)
uniform float uMax;         // 255 or 65535: the working samples' range
uniform sampler2DArray uTexels; // image texels, shading table or pattern period, a layer per output
uniform ivec2 uTexSize;
// Images and patterns: device → texel (period) coordinates as two affine rows.
uniform vec3 uToTexelX, uToTexelY;
uniform int uFilter;
// Shadings (PDF 32000-1 §8.7.4.5).
uniform int uShadingKind;
uniform vec3 uToShadingX, uToShadingY;
uniform vec3 uCoords0, uCoords1; // x0 y0 r0 / x1 y1 r1 (axial: x0 y0 x1 / y1 _ _)
uniform bvec2 uExtend;
uniform bool uHasBBox;
uniform vec4 uBBox;
uniform vec3 uToDomainX, uToDomainY;
uniform vec4 uDomain;
#ifdef ALIASED
// An aliased paint: drawn only where at least half the pixel's samples are covered (the CPU
// thresholds area coverage at one half), in full there. A variant of its own: a shader that
// may discard loses the early stencil test every other cover relies on.
uniform sampler2DArray uAliasCoverage;
#define DISCARD_OUTSIDE()                                                                   \
    if (texelFetch(uAliasCoverage, ivec3(ivec2(gl_FragCoord.xy), 0), 0).r < 0.49) discard
#else
#define DISCARD_OUTSIDE()
#endif

float roundHalfUp(float v) { return floor(v + 0.5); }

vec4 fetch(ivec2 t, int layer) {
    ivec2 c = clamp(t, ivec2(0), uTexSize - 1);
    return texelFetch(uTexels, ivec3(c, uFirstLayer + layer), 0) * uMax;
}

float fetchMask(ivec2 t) {
    ivec2 c = clamp(t, ivec2(0), uTexSize - 1);
    return texelFetch(uTexels, ivec3(c, 0), 0).r * 255.0;
}

void cubicWeights(float t, out float w[4]) {
    // Catmull-Rom (a = −0.5), as ImagePaint's cubicWeights.
    float t2 = t * t, t3 = t2 * t;
    w[0] = -0.5 * t3 + t2 - 0.5 * t;
    w[1] = 1.5 * t3 - 2.5 * t2 + 1.0;
    w[2] = -1.5 * t3 + 2.0 * t2 + 0.5 * t;
    w[3] = 0.5 * t3 - 0.5 * t2;
}

// The filtered value of output layer `layer` (sample units), or the mask's coverage in [0, 255].
vec4 sampleImage(vec2 p, int layer, bool mask) {
    vec4 acc = vec4(0.0);
    if (uFilter == kNearest) {
        ivec2 t = ivec2(floor(p));
        return mask ? vec4(fetchMask(t)) : fetch(t, layer);
    }
    vec2 f = p - 0.5;
    vec2 f0 = floor(f);
    vec2 a = f - f0;
    ivec2 i = ivec2(f0);
    if (uFilter == kBilinear) {
        float w[4] = float[4]((1.0 - a.x) * (1.0 - a.y), a.x * (1.0 - a.y), (1.0 - a.x) * a.y,
                              a.x * a.y);
        ivec2 o[4] = ivec2[4](ivec2(0, 0), ivec2(1, 0), ivec2(0, 1), ivec2(1, 1));
        for (int k = 0; k < 4; ++k)
            acc += w[k] * (mask ? vec4(fetchMask(i + o[k])) : fetch(i + o[k], layer));
        return acc;
    }
    float wx[4], wy[4];
    cubicWeights(a.x, wx);
    cubicWeights(a.y, wy);
    for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 4; ++k) {
            ivec2 t = i + ivec2(k - 1, j - 1);
            acc += wx[k] * wy[j] * (mask ? vec4(fetchMask(t)) : fetch(t, layer));
        }
    return acc;
}

vec4 imageLayer(vec2 device, int layer) {
    // A pixel centre on a texel boundary takes the texel below and to the right of it, as the
    // CPU's ImagePaint::shadeRowAs does (kNearestTieNudge), not whichever side rounding picks.
    const float kNearestTieNudge = 1.0 / 256.0;
    vec3 d = vec3(device + (uFilter == kNearest ? vec2(kNearestTieNudge) : vec2(0.0)), 1.0);
    vec2 p = vec2(dot(uToTexelX, d), dot(uToTexelY, d));
    if (uPaint == kImageMask) {
        float m = clamp(sampleImage(p, 0, true).r / 255.0, 0.0, 1.0);
        vec4 color = uColor[layer] * uMax;
        return vec4(roundHalfUp(color.r * m), roundHalfUp(color.g * m), roundHalfUp(color.b * m),
                    roundHalfUp(color.a * m));
    }
    vec4 acc = sampleImage(p, layer, false);
    // Bicubic overshoots: keep the result valid premultiplied (each sample <= alpha).
    float alpha = clamp(acc.a, 0.0, uMax);
    return vec4(roundHalfUp(clamp(acc.r, 0.0, alpha)), roundHalfUp(clamp(acc.g, 0.0, alpha)),
                roundHalfUp(clamp(acc.b, 0.0, alpha)), roundHalfUp(alpha));
}

// s of the radial shading at shading-space point p (§8.7.4.5.4), or −1e30 when none.
float radialS(vec2 p) {
    float x0 = uCoords0.x, y0 = uCoords0.y, r0 = uCoords0.z;
    float cdx = uCoords1.x - x0, cdy = uCoords1.y - y0, dr = uCoords1.z - r0;
    float pdx = p.x - x0, pdy = p.y - y0;
    float a = cdx * cdx + cdy * cdy - dr * dr;
    float b = pdx * cdx + pdy * cdy + r0 * dr;
    float c = pdx * pdx + pdy * pdy - r0 * r0;
    const float none = -1e30;
    if (abs(a) < 1e-6 * max(1.0, cdx * cdx + cdy * cdy + dr * dr)) {
        if (b == 0.0) return none;
        float s = c / (2.0 * b);
        bool ok = r0 + s * dr >= 0.0 && (s >= 0.0 || uExtend.x) && (s <= 1.0 || uExtend.y);
        return ok ? s : none;
    }
    float disc = b * b - a * c;
    if (disc < 0.0) return none;
    float root = sqrt(disc);
    float s1 = (b + root) / a, s2 = (b - root) / a;
    if (s1 < s2) { float t = s1; s1 = s2; s2 = t; }
    if (r0 + s1 * dr >= 0.0 && (s1 >= 0.0 || uExtend.x) && (s1 <= 1.0 || uExtend.y)) return s1;
    if (r0 + s2 * dr >= 0.0 && (s2 >= 0.0 || uExtend.x) && (s2 <= 1.0 || uExtend.y)) return s2;
    return none;
}

vec4 entry1d(float s, int layer) {
    int i = int(roundHalfUp(clamp(s, 0.0, 1.0) * float(uTexSize.x - 1)));
    return fetch(ivec2(i, 0), layer);
}

vec4 shadingLayer(vec2 device, int layer) {
    vec3 d = vec3(device, 1.0);
    vec2 p = vec2(dot(uToShadingX, d), dot(uToShadingY, d));
    if (uHasBBox && (p.x < uBBox.x || p.x > uBBox.z || p.y < uBBox.y || p.y > uBBox.w))
        return vec4(0.0);
    if (uShadingKind == kAxial) {
        // §8.7.4.5.3: s = ((p − p0)·(p1 − p0)) / |p1 − p0|².
        float dx = uCoords0.z - uCoords0.x, dy = uCoords1.x - uCoords0.y;
        float len2 = dx * dx + dy * dy;
        if (!(len2 > 0.0)) return vec4(0.0);
        float s = ((p.x - uCoords0.x) * dx + (p.y - uCoords0.y) * dy) / len2;
        if (!(s >= 0.0 || uExtend.x) || !(s <= 1.0 || uExtend.y)) return vec4(0.0);
        return entry1d(s, layer);
    }
    if (uShadingKind == kRadial) {
        float s = radialS(p);
        return s == -1e30 ? vec4(0.0) : entry1d(s, layer);
    }
    // §8.7.4.5.2: the function's domain is mapped to shading space by Matrix.
    vec2 q = vec2(dot(uToDomainX, vec3(p, 1.0)), dot(uToDomainY, vec3(p, 1.0)));
    float u = (q.x - uDomain.x) / (uDomain.y - uDomain.x);
    float v = (q.y - uDomain.z) / (uDomain.w - uDomain.z);
    if (!(u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0)) return vec4(0.0);
    int n = uTexSize.x;
    float fu = u * float(n - 1), fv = v * float(n - 1);
    int i0 = min(int(fu), n - 2), j0 = min(int(fv), n - 2);
    float wu = fu - float(i0), wv = fv - float(j0);
    vec4 top = floor(mix(fetch(ivec2(i0, j0), layer), fetch(ivec2(i0 + 1, j0), layer), wu) + 0.5);
    vec4 bottom =
        floor(mix(fetch(ivec2(i0, j0 + 1), layer), fetch(ivec2(i0 + 1, j0 + 1), layer), wu) + 0.5);
    return floor(mix(top, bottom, wv) + 0.5);
}

// A tiling pattern's period (renderer/scene's PatternPeriod::sample): wrapped; the texel a
// point lands on the centre of, else the bilinear mix of the four around it.
vec4 patternLayer(vec2 device, int layer) {
    vec3 d = vec3(device, 1.0);
    vec2 n = vec2(uTexSize);
    vec2 p = vec2(dot(uToTexelX, d), dot(uToTexelY, d));
    vec2 w = p - floor(p / n) * n;
    w = mix(w, vec2(0.0), greaterThanEqual(w, n));
    vec2 f = w - floor(w);
    const float kOnCentre = 1.0 / 512.0;
    if (abs(f.x - 0.5) < kOnCentre && abs(f.y - 0.5) < kOnCentre)
        return fetch(min(ivec2(w), uTexSize - 1), layer);
    vec2 s = w - 0.5;
    vec2 s0 = floor(s);
    vec2 a = s - s0;
    ivec2 i0 = (ivec2(s0) + uTexSize) % uTexSize;
    ivec2 i1 = (i0 + 1) % uTexSize;
    vec4 top = mix(fetch(i0, layer), fetch(ivec2(i1.x, i0.y), layer), a.x);
    vec4 bottom = mix(fetch(ivec2(i0.x, i1.y), layer), fetch(i1, layer), a.x);
    return floor(top + (bottom - top) * a.y + 0.5);
}

vec4 layerColor(int i) {
    if (i >= uLayerCount) return vec4(0.0);
    if (uPaint == kSolid) return uColor[i];
    // The pixel centre, also when the pass runs per sample (a blend mode's, multisampled):
    // paints are evaluated per pixel, as the CPU reference does.
    vec2 device = floor(gl_FragCoord.xy) + 0.5 + uOrigin;
    vec4 v = uPaint == kShading   ? shadingLayer(device, i)
             : uPaint == kPattern ? patternLayer(device, i)
             : uPaint == kLayer   ? fetch(ivec2(floor(gl_FragCoord.xy)), i) // a mesh's pixels
                                  : imageLayer(device, i);
    return v / uMax;
}

#ifdef BLEND
// A paint with a blend mode (PDF §11.3.5): the target's layers under the cover, copied before
// it (a sample at a time when multisampled), are the backdrop; the pass writes the composite
// with fixed-function blending off. An element of a knockout group (§11.4.6) composites with
// the group's initial backdrop instead — a copy kept from the group's start, or transparent
// (uClearBackdrop) for an isolated knockout group — and so replaces what is under it.
uniform bool uClearBackdrop;
#ifdef MULTISAMPLE
uniform sampler2DMSArray uBackdrop;
vec4 backdropOf(int i) {
    if (uClearBackdrop) return vec4(0.0);
    return premultipliedOf(
        texelFetch(uBackdrop, ivec3(ivec2(gl_FragCoord.xy), uFirstLayer + i), gl_SampleID));
}
#else
uniform sampler2DArray uBackdrop;
vec4 backdropOf(int i) {
    if (uClearBackdrop) return vec4(0.0);
    return premultipliedOf(texelFetch(uBackdrop, ivec3(ivec2(gl_FragCoord.xy), uFirstLayer + i), 0));
}
#endif
vec4 sourceOf(int i) { return layerColor(i); }

// Overprint in a knockout group: the kept inks keep the surface's (a copy of it), not the
// initial backdrop's.
uniform bool uKeepFromCurrent;
#ifdef MULTISAMPLE
uniform sampler2DMSArray uCurrent;
#define CURRENT(i) texelFetch(uCurrent, ivec3(ivec2(gl_FragCoord.xy), uFirstLayer + (i)), gl_SampleID)
#else
uniform sampler2DArray uCurrent;
#define CURRENT(i) texelFetch(uCurrent, ivec3(ivec2(gl_FragCoord.xy), uFirstLayer + (i)), 0)
#endif
vec4 keptOf(int i) { return uKeepFromCurrent ? premultipliedOf(CURRENT(i)) : backdropOf(i); }

void main() {
    DISCARD_OUTSIDE();
    o0 = blendedOutput(0);
    o1 = blendedOutput(1);
    o2 = blendedOutput(2);
    o3 = blendedOutput(3);
    o4 = blendedOutput(4);
    o5 = blendedOutput(5);
    o6 = blendedOutput(6);
    o7 = blendedOutput(7);
}
#else
void main() {
    DISCARD_OUTSIDE();
    o0 = layerColor(0);
    o1 = layerColor(1);
    o2 = layerColor(2);
    o3 = layerColor(3);
    o4 = layerColor(4);
    o5 = layerColor(5);
    o6 = layerColor(6);
    o7 = layerColor(7);
}
#endif
