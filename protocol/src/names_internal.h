#pragma once
/// \file
/// Private to tessera_dl: names of the enums types.h does not name publicly, and the reverse
/// lookup the JSON reader uses. Every enum here has values 0..N-1 except ShadingKind (1..7).

#include "tessera/dl/types.h"

#include <optional>
#include <string_view>

namespace tessera::dl::detail {

const char* fillRuleName(FillRule rule);
const char* lineJoinName(LineJoin join);
const char* lineCapName(LineCap cap);
const char* paintKindName(PaintKind kind);
const char* softMaskKindName(SoftMaskKind kind);
/// 'M', 'L', 'Q', 'C', 'Z' (the JSON path syntax); '?' when out of range.
char verbLetter(Verb verb);

/// The enum value in [first, last] whose `nameOf` is `name`, or nullopt.
template <typename E, typename NameFn>
std::optional<E> enumFromName(std::string_view name, int first, int last, NameFn nameOf) {
    for (int i = first; i <= last; ++i) {
        const auto value = static_cast<E>(i);
        if (name == nameOf(value)) return value;
    }
    return std::nullopt;
}

} // namespace tessera::dl::detail
