// Cover pass (paper §4.1) and layer compositing: one device-space rectangle, two triangles
// from gl_VertexID (a triangle strip of 4), no vertex buffer.
uniform float uDepth; // window depth: the clip level this pass tests or writes
uniform vec4 uDevice; // as path.vert
uniform vec4 uRect;   // x0, y0, x1, y1 in device pixels

void main() {
    vec2 corner = vec2(gl_VertexID & 1, gl_VertexID >> 1);
    vec2 p = mix(uRect.xy, uRect.zw, corner);
    gl_Position = vec4((p - uDevice.xy) * uDevice.zw - 1.0, uDepth * 2.0 - 1.0, 1.0);
}
