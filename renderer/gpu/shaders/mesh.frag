// A mesh's pixel (renderer/scene's MeshPaint::shadeRow, at the pixel centre): the interpolated
// layer colors, or for a shading with a function the table entry at the interpolated t; outside
// the shading's BBox nothing.
in vec4 vValue[8];
uniform bool uHasFunction;
uniform sampler2DArray uTexels; // the table: entries × 1, a layer per output layer
uniform ivec2 uTexSize;
uniform vec2 uTableDomain;
uniform vec2 uOrigin; // device position of the framebuffer's pixel (0, 0)
uniform bool uHasBBox;
uniform vec4 uBBox;
uniform vec3 uToShadingX, uToShadingY;

vec4 meshLayer(int i) {
    if (i >= uLayerCount) return vec4(0.0);
    if (!uHasFunction) return vValue[i];
    float span = uTableDomain.y - uTableDomain.x;
    float s = span != 0.0 ? clamp((vValue[0].x - uTableDomain.x) / span, 0.0, 1.0) : 0.0;
    int entry = int(floor(s * float(uTexSize.x - 1) + 0.5));
    return texelFetch(uTexels, ivec3(entry, 0, uFirstLayer + i), 0);
}

void main() {
    if (uHasBBox) {
        vec3 d = vec3(floor(gl_FragCoord.xy) + 0.5 + uOrigin, 1.0);
        vec2 p = vec2(dot(uToShadingX, d), dot(uToShadingY, d));
        if (p.x < uBBox.x || p.x > uBBox.z || p.y < uBBox.y || p.y > uBBox.w) discard;
    }
    o0 = meshLayer(0);
    o1 = meshLayer(1);
    o2 = meshLayer(2);
    o3 = meshLayer(3);
    o4 = meshLayer(4);
    o5 = meshLayer(5);
    o6 = meshLayer(6);
    o7 = meshLayer(7);
}
