#pragma once
/// \file
/// Private to tessera_dl: defaults the JSON form derives from other fields, shared by the
/// reader (which fills them in) and the writer (which omits fields equal to them).

#include "tessera/dl/types.h"

#include <string_view>
#include <vector>

namespace tessera::dl::detail {

/// Components a color space has unless "components" says otherwise: fixed for device kinds
/// and Separation, the colorant count for DeviceN, the profile's for ICC.
inline uint32_t derivedComponents(const ColorSpace& cs, const std::vector<IccProfile>& profiles) {
    switch (cs.kind) {
    case ColorSpaceKind::kGray:
    case ColorSpaceKind::kSeparation: return 1;
    case ColorSpaceKind::kCMYK: return 4;
    case ColorSpaceKind::kDeviceN: return static_cast<uint32_t>(cs.colorants.size());
    case ColorSpaceKind::kICC:
        return cs.iccProfile < profiles.size() ? profiles[cs.iccProfile].components : 3;
    case ColorSpaceKind::kRGB: break;
    }
    return 3;
}

/// [0, 1] for every input. Callers bound `inputs` (by maxColorants).
inline std::vector<float> defaultDomain(uint32_t inputs) {
    std::vector<float> domain;
    for (uint32_t i = 0; i < inputs; ++i) {
        domain.push_back(0.0f);
        domain.push_back(1.0f);
    }
    return domain;
}

/// Strict UTF-8 (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF), as strict as
/// the JSON parser, so a string the writer emits as text always reads back.
bool isValidUtf8(std::string_view text);

} // namespace tessera::dl::detail
