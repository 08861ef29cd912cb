// Ends a transparency group (PDF 32000-1 §11.4.7, paper §6.1): its layers, read sample by
// sample, scaled by the group's opacity and soft mask, composited over the parent — by
// fixed-function Normal blending, or with BLEND by the group's blend mode against a copy of
// the parent's layers (layers.glsl).
#ifdef MULTISAMPLE
uniform sampler2DMSArray uLayers;
uniform sampler2DMSArray uMask;
uniform sampler2DMSArray uGroupAlpha;
uniform sampler2DMSArray uGroupShape;
#define FETCH(sampler, layer) texelFetch(sampler, ivec3(ivec2(gl_FragCoord.xy), layer), gl_SampleID)
#else
uniform sampler2DArray uLayers;
uniform sampler2DArray uMask;
uniform sampler2DArray uGroupAlpha;
uniform sampler2DArray uGroupShape;
#define FETCH(sampler, layer) texelFetch(sampler, ivec3(ivec2(gl_FragCoord.xy), layer), 0)
#endif
uniform float uOpacity;
// Soft mask (§11.6.5.2): 0 none; 1 alpha; 2 luminosity (PDF, Lum of §11.3.5.3); 3 luminance
// (CSS Masking §7.2). uMask holds the mask's group, drawn over its backdrop color.
uniform int uMaskKind;
uniform bool uHasTransfer;
uniform float uTransfer[256]; // TR sampled at 256 points over [0, 1]

/// The mask value at this sample, as the CPU's TileRenderer::renderSoftMask computes it.
float maskValue() {
    if (uMaskKind == 0) return 1.0;
    vec4 p = premultipliedOf(FETCH(uMask, 0));
    float v = p.a;
    if (uMaskKind != 1) {
        vec3 k = uMaskKind == 3 ? vec3(0.2125, 0.7154, 0.0721) : vec3(0.3, 0.59, 0.11);
        v = dot(k, p.rgb);
        // NChannel: the process complements read as RGB through K, R = (1 − c)(1 − k) …
        if (uComplemented) v *= premultipliedOf(FETCH(uMask, 1)).r;
    }
    v = clamp(v, 0.0, 1.0);
    if (uHasTransfer) v = uTransfer[int(floor(v * 255.0 + 0.5))];
    return v;
}

// A non-isolated group (§11.4.8) started from a copy of its backdrop P0 and kept its own
// alpha αg beside (uGroupAlpha's A): its result is Pg = Pn − (1 − αg)·P0, alpha αg.
uniform bool uNonIsolated;
// A group inside a knockout group kept its shape (uGroupShape's A, 0 or 1 a sample): it is
// drawn only there (uKnockoutShape, into the knockout group itself), or passed up to a parent
// that keeps one too (uShapeOnly).
uniform bool uKnockoutShape;
uniform bool uShapeOnly;

float gScale; // opacity × mask at this sample

#ifdef BLEND
#ifdef MULTISAMPLE
uniform sampler2DMSArray uBackdrop;
#else
uniform sampler2DArray uBackdrop;
#endif
// The parent's layers, unchanged since the group began — the backdrop, and a non-isolated
// group's P0 — or, into a knockout group, its initial backdrop (transparent: uClearBackdrop).
uniform bool uClearBackdrop;
vec4 backdropOf(int i) {
    return uClearBackdrop ? vec4(0.0) : premultipliedOf(FETCH(uBackdrop, uFirstLayer + i));
}
#endif

/// The group's result at output `i`, as P, scaled by opacity and mask (§11.6.5.1: a mask
/// scales the result's opacity).
vec4 sourceOf(int i) {
    vec4 p = premultipliedOf(FETCH(uLayers, uFirstLayer + i));
    if (uNonIsolated) {
        float ag = FETCH(uGroupAlpha, 0).a;
#ifdef BLEND
        p = vec4(clamp(p.rgb - (1.0 - ag) * backdropOf(i).rgb, vec3(0.0), vec3(ag)), ag);
#else
        p.a = ag; // only alpha-only passes (a parent's group alpha) take this path
#endif
    }
    return p * gScale;
}

#ifdef BLEND
vec4 keptOf(int i) { return backdropOf(i); } // groups keep no inks (uKeepInks is 0)
#define OUT(i) blendedOutput(i)
#else
// Premultiplied source for the fixed-function source-over.
#define OUT(i) ((i) < uLayerCount ? sourceOf(i) : vec4(0.0))
#endif

void main() {
    if (uKnockoutShape && FETCH(uGroupShape, 0).a < 0.5) discard;
    if (uShapeOnly) {
        float shape = FETCH(uGroupShape, 0).a;
        o0 = o1 = o2 = o3 = o4 = o5 = o6 = o7 = vec4(shape);
        return;
    }
    gScale = uOpacity * maskValue();
    o0 = OUT(0);
    o1 = OUT(1);
    o2 = OUT(2);
    o3 = OUT(3);
    o4 = OUT(4);
    o5 = OUT(5);
    o6 = OUT(6);
    o7 = OUT(7);
}
