// Ends a transparency group (PDF 32000-1 §11.4.7, paper §6.1): its layers, read sample by
// sample, composited over the parent with the group's opacity by fixed-function Normal blending.
// RGB layers hold premultiplied color. NChannel layers hold complemented inks Y = 1 − α·ink
// (cleared to 1, alpha 0); the premultiplied source the blend needs is S = Y − (1 − α)
// (composite_n.h, compositeComplementedLayerN).
#ifdef MULTISAMPLE
uniform sampler2DMSArray uLayers;
#else
uniform sampler2DArray uLayers;
#endif
uniform int uFirstLayer;
uniform int uLayerCount; // layers this pass reads; outputs past it are not drawn
uniform float uOpacity;
uniform bool uComplemented;
layout(location = 0) out vec4 o0;
layout(location = 1) out vec4 o1;
layout(location = 2) out vec4 o2;
layout(location = 3) out vec4 o3;
layout(location = 4) out vec4 o4;
layout(location = 5) out vec4 o5;
layout(location = 6) out vec4 o6;
layout(location = 7) out vec4 o7;

vec4 layer(int i) {
    if (i >= uLayerCount) return vec4(0.0);
    ivec3 at = ivec3(ivec2(gl_FragCoord.xy), uFirstLayer + i);
#ifdef MULTISAMPLE
    vec4 y = texelFetch(uLayers, at, gl_SampleID);
#else
    vec4 y = texelFetch(uLayers, at, 0);
#endif
    if (uComplemented) y.rgb -= vec3(1.0 - y.a);
    return y * uOpacity;
}

void main() {
    o0 = layer(0);
    o1 = layer(1);
    o2 = layer(2);
    o3 = layer(3);
    o4 = layer(4);
    o5 = layer(5);
    o6 = layer(6);
    o7 = layer(7);
}
