#pragma once
/// \file
/// Private to tessera_dl: names of the enums types.h does not name publicly, and the letters
/// of path verbs, for the JSON form and error messages.

#include "tessera/dl/types.h"

namespace tessera::dl::detail {

const char* fillRuleName(FillRule rule);
const char* lineJoinName(LineJoin join);
const char* lineCapName(LineCap cap);
const char* paintKindName(PaintKind kind);
const char* softMaskKindName(SoftMaskKind kind);
/// 'M', 'L', 'Q', 'C', 'Z' (the JSON path syntax); '?' when out of range.
char verbLetter(Verb verb);

} // namespace tessera::dl::detail
