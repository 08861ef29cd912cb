// What the cover, composite and mesh passes share (programs.cpp puts it before paint.frag,
// composite.frag and mesh.frag): the layer outputs, the stored forms of a layer's pixels, and —
// with BLEND — the PDF blend functions and the basic compositing formula, the GLSL twin of
// renderer/common's blend.h (PDF 32000-1:2008 §11.3.5, §11.3.6; paper §6), which the GPU tests
// hold it to.
//
// A layer stores RGB as premultiplied color; NChannel as Y = 1 − α·ink = α·(1 − ink) + (1 − α),
// the premultiplied complement over white (paper §5.1), three inks a layer, alpha in every A.
// P, the premultiplied additive form the formulas take, is the color for RGB and Y − (1 − α)
// for NChannel: the complement is what blends, so the additive formulas apply unchanged.
uniform int uFirstLayer;    // layer of output 0 (several passes when layers > draw buffers)
uniform int uLayerCount;    // outputs this pass writes
uniform bool uComplemented; // NChannel layers

layout(location = 0) out vec4 o0;
layout(location = 1) out vec4 o1;
layout(location = 2) out vec4 o2;
layout(location = 3) out vec4 o3;
layout(location = 4) out vec4 o4;
layout(location = 5) out vec4 o5;
layout(location = 6) out vec4 o6;
layout(location = 7) out vec4 o7;

/// A stored layer texel → P (colors, alpha).
vec4 premultipliedOf(vec4 stored) {
    if (uComplemented) stored.rgb = max(stored.rgb - vec3(1.0 - stored.a), vec3(0.0));
    return stored;
}

/// P → the stored form; colors clamped to [0, α] first, as the CPU's storeSurface does.
vec4 storedOf(vec4 p) {
    float a = clamp(p.a, 0.0, 1.0);
    vec3 c = clamp(p.rgb, vec3(0.0), vec3(a));
    return vec4(uComplemented ? c + vec3(1.0 - a) : c, a);
}

#ifdef BLEND
const int kNormal = 0, kMultiply = 1, kScreen = 2, kOverlay = 3, kDarken = 4, kLighten = 5,
          kColorDodge = 6, kColorBurn = 7, kHardLight = 8, kSoftLight = 9, kDifference = 10,
          kExclusion = 11, kHue = 12, kSaturation = 13, kColor = 14, kLuminosity = 15;

uniform int uBlend; // dl::BlendMode
uniform int uInks;  // color channels: 3 (RGB), 4 + spots (NChannel)
// Overprint (§11.7.4, NChannel): ink channels (bit i = ink i; x bits 0–31, y 32–63) the paint
// leaves as they were — their stored ink kept as the alpha changes.
uniform uvec2 uKeepInks;

bool kept(int ink) {
    return ink < 32 ? ((uKeepInks.x >> uint(ink)) & 1u) != 0u
                    : ink < 64 && ((uKeepInks.y >> uint(ink - 32)) & 1u) != 0u;
}

// The backdrop and source of output `i` of this pass as P, and what its kept inks keep (the
// surface as it was: the backdrop, except in a knockout group): the including shader defines
// them.
vec4 backdropOf(int i);
vec4 sourceOf(int i);
vec4 keptOf(int i);

float screen(float cb, float cs) { return cb + cs - cb * cs; }
float hardLight(float cb, float cs) { return cs <= 0.5 ? cb * 2.0 * cs : screen(cb, 2.0 * cs - 1.0); }

// Table 136.
float separable(int mode, float cb, float cs) {
    switch (mode) {
    case kMultiply: return cb * cs;
    case kScreen: return screen(cb, cs);
    case kOverlay: return hardLight(cs, cb);
    case kDarken: return min(cb, cs);
    case kLighten: return max(cb, cs);
    case kColorDodge:
        if (cb <= 0.0) return 0.0;
        return cs >= 1.0 ? 1.0 : min(1.0, cb / (1.0 - cs));
    case kColorBurn:
        if (cb >= 1.0) return 1.0;
        return cs <= 0.0 ? 0.0 : 1.0 - min(1.0, (1.0 - cb) / cs);
    case kHardLight: return hardLight(cb, cs);
    case kSoftLight: {
        if (cs <= 0.5) return cb - (1.0 - 2.0 * cs) * cb * (1.0 - cb);
        float d = cb <= 0.25 ? ((16.0 * cb - 12.0) * cb + 4.0) * cb : sqrt(cb);
        return cb + (2.0 * cs - 1.0) * (d - cb);
    }
    case kDifference: return abs(cb - cs);
    case kExclusion: return cb + cs - 2.0 * cb * cs;
    default: return cs;
    }
}

// Table 137's helpers.
float lum(vec3 c) { return dot(c, vec3(0.3, 0.59, 0.11)); }
vec3 clipColor(vec3 c) {
    float l = lum(c);
    float n = min(min(c.r, c.g), c.b), x = max(max(c.r, c.g), c.b);
    if (n < 0.0) c = vec3(l) + (c - vec3(l)) * (l / (l - n));
    if (x > 1.0) c = vec3(l) + (c - vec3(l)) * ((1.0 - l) / (x - l));
    return c;
}
vec3 setLum(vec3 c, float l) { return clipColor(c + vec3(l - lum(c))); }
float sat(vec3 c) { return max(max(c.r, c.g), c.b) - min(min(c.r, c.g), c.b); }
vec3 setSat(vec3 c, float s) {
    float cmax = max(max(c.r, c.g), c.b), cmin = min(min(c.r, c.g), c.b);
    return cmax > cmin ? (c - vec3(cmin)) * (s / (cmax - cmin)) : vec3(0.0);
}
vec3 nonSeparable(int mode, vec3 cb, vec3 cs) {
    if (mode == kHue) return setLum(setSat(cs, sat(cb)), lum(cb));
    if (mode == kSaturation) return setLum(setSat(cb, sat(cs)), lum(cb));
    if (mode == kColor) return setLum(cs, lum(cb));
    return setLum(cb, lum(cs)); // kLuminosity
}

/// The basic compositing formula (§11.3.6) for output `i`, as P:
///     Pr = (1 − αs)·Pb + (1 − αb)·Ps + αb·αs·B(cb, cs),   αr = αb + αs − αb·αs.
/// Non-separable modes act on the process components — R, G, B, or the complemented C, M, Y
/// of layer 0 — with K the backdrop's (the source's under Luminosity); spot colorants blend
/// only under separable, white-preserving modes, else Normal (§11.7.3).
vec4 composited(vec4 b, vec4 s, int layer) {
    float ab = b.a, as = s.a;
    if (as <= 0.0) return b;
    if (ab <= 0.0 || uBlend == kNormal) return s + (1.0 - as) * b;
    vec3 cb = clamp(b.rgb / ab, 0.0, 1.0), cs = clamp(s.rgb / as, 0.0, 1.0);
    int process = uComplemented ? 4 : 3;
    bool separableMode = uBlend <= kExclusion;
    bool spotsBlend = separableMode && uBlend != kDifference && uBlend != kExclusion;
    vec3 B = cs;
    if (!separableMode && layer == 0) B = nonSeparable(uBlend, cb, cs);
    for (int c = 0; c < 3; ++c) {
        int ink = layer * 3 + c;
        if (ink >= uInks) continue;
        if (separableMode && (ink < process || spotsBlend))
            B[c] = separable(uBlend, cb[c], cs[c]);
        else if (!separableMode && ink == 3)
            B[c] = uBlend == kLuminosity ? cs[c] : cb[c];
    }
    return vec4((1.0 - as) * b.rgb + (1.0 - ab) * s.rgb + ab * as * B, ab + as - ab * as);
}

vec4 blended(int i) {
    int layer = uFirstLayer + i;
    vec4 r = composited(backdropOf(i), sourceOf(i), layer);
    // A kept channel keeps its stored ink Y = P + (1 − α) as the alpha changes.
    if (uKeepInks != uvec2(0u)) {
        vec4 was = keptOf(i);
        for (int c = 0; c < 3; ++c)
            if (layer * 3 + c < uInks && kept(layer * 3 + c)) r[c] = was[c] + (r.a - was.a);
    }
    return r;
}

/// Output `i` of a pass that replaces its samples with the composite.
vec4 blendedOutput(int i) { return i < uLayerCount ? storedOf(blended(i)) : vec4(0.0); }
#endif
