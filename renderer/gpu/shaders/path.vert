// Stencil pass (paper §4.1): the fan triangles of a flattened path, in device pixels. Each
// contour's fan counts the path's winding number in the stencil's low bits; no color is written.
layout(location = 0) in vec2 aPosition;
uniform float uDepth; // window depth: the clip level this pass tests or writes
uniform vec4 uDevice; // x, y: the framebuffer's device origin; z, w: 2 / width, 2 / height

void main() {
    // Device y grows downwards and GL's window y upwards, so framebuffer row 0 holds device
    // row uDevice.y: glReadPixels then returns the rows top to bottom.
    gl_Position = vec4((aPosition - uDevice.xy) * uDevice.zw - 1.0, uDepth * 2.0 - 1.0, 1.0);
}
