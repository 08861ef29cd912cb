#include "tessera/imageio/alpha.h"

namespace tessera::imageio {

void unpremultiplyPixels(uint8_t* rgba, uint64_t pixelCount) {
    for (uint64_t i = 0; i < pixelCount; ++i, rgba += 4) {
        const uint8_t a = rgba[3];
        if (a == 255) continue;
        for (int k = 0; k < 3; ++k) rgba[k] = unpremultiply(rgba[k], a);
    }
}

void premultiplyPixels(uint8_t* rgba, uint64_t pixelCount) {
    for (uint64_t i = 0; i < pixelCount; ++i, rgba += 4) {
        const uint8_t a = rgba[3];
        if (a == 255) continue;
        for (int k = 0; k < 3; ++k) rgba[k] = premultiply(rgba[k], a);
    }
}

} // namespace tessera::imageio
