// A solid paint (paper §5.2.1): one premultiplied color per color buffer. RGB: one RGBA buffer.
// NChannel: inks 3i, 3i+1, 3i+2 complemented (α·(1 − ink)) in buffer i's RGB, alpha replicated
// in every buffer's A, so fixed-function Normal blending composites all inks at once.
uniform vec4 uColor[8];
layout(location = 0) out vec4 o0;
layout(location = 1) out vec4 o1;
layout(location = 2) out vec4 o2;
layout(location = 3) out vec4 o3;
layout(location = 4) out vec4 o4;
layout(location = 5) out vec4 o5;
layout(location = 6) out vec4 o6;
layout(location = 7) out vec4 o7;

void main() {
    o0 = uColor[0];
    o1 = uColor[1];
    o2 = uColor[2];
    o3 = uColor[3];
    o4 = uColor[4];
    o5 = uColor[5];
    o6 = uColor[6];
    o7 = uColor[7];
}
