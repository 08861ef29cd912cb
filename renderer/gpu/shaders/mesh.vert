// Mesh shadings (PDF 32000-1 §8.7.4.5.5 – §8.7.4.5.8, paper §7.2): the device-space triangles
// renderer/scene's MeshPaint made of the mesh (patches subdivided to about a pixel), each vertex
// with what is interpolated across its triangle (Gouraud): the parameter t of a shading with a
// function, or the layer colors of its converted color. Drawn in paint order into a paint
// layer, each covering what earlier ones put there.
layout(location = 0) in vec2 aPosition;
layout(location = 1) in vec4 aValue[8]; // t in aValue[0].x; or the colors of this pass's layers
uniform vec4 uDevice;                   // as path.vert
out vec4 vValue[8];

void main() {
    for (int i = 0; i < 8; ++i)
        vValue[i] = aValue[i];
    gl_Position = vec4((aPosition - uDevice.xy) * uDevice.zw - 1.0, 0.0, 1.0);
}
