#pragma once
/// \file
/// Internal to tessera::render_common: where Separation and DeviceN colorants go in a kCmyk
/// output (PDF 32000-1 §8.6.6.4–5), and the checks on OutputSpace::spots.

#include "tessera/dl/display_list.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace tessera::render::detail {

/// 0..3 for "Cyan", "Magenta", "Yellow", "Black" (PDF names are case-sensitive), else −1.
int processInkIndex(std::string_view name);

/// True for a name that needs a spot channel: not a process name, "All" or "None".
bool isSpotName(std::string_view name);

/// How one Separation or DeviceN space maps onto the ink channels C, M, Y, K, spots….
struct ColorantRoute {
    enum class Kind : uint8_t {
        kChannels,  ///< component i goes to channels[i]; −1 drops it ("None")
        kAll,       ///< Separation "All": the tint goes to every channel
        kAlternate, ///< a colorant has no channel: the whole space goes through its alternate
    };
    Kind kind = Kind::kAlternate;
    std::vector<int32_t> channels;
};
ColorantRoute routeColorants(const dl::ColorSpace& space, const std::vector<std::string>& spots);

/// The space proofs take a spot's appearance from: the first Separation naming it, else the
/// first DeviceN naming it (`component` is its index there); space kNone when none does.
struct SpotSource {
    uint32_t space = dl::kNone;
    uint32_t component = 0;
};
SpotSource findSpotSource(const dl::DisplayList& list, const std::string& spot);

/// kInvalidArgument unless `spots` are at most 32 (dl::Limits::maxColorants), unique, non-empty
/// and none is a process name, "All" or "None".
Status validateSpots(const std::vector<std::string>& spots);

} // namespace tessera::render::detail
