#pragma once
/// \file
/// Display lists shared by the dl unit tests.

#include "tessera/dl/builder.h"

#include <gtest/gtest.h>

namespace tessera::dl::testing {

/// A valid one-command list: a 10×10 rectangle filled red. Returned as data so tests can break
/// one field and validate again.
DisplayListData simpleData();

/// A valid list that uses every construct: each command tag, each paint kind, every color
/// space kind, sampled functions, an ICC profile, images and a mask, every shading kind, two
/// tiling patterns with cell sub-lists, a soft mask with content, groups with every flag,
/// dashed strokes.
DisplayListData everythingData();

/// A valid sampled function with every size 2 and domain [0, 1] per input.
SampledFunction linearFunction(uint32_t inputs, uint32_t outputs);

/// Validates with default limits; fails the test (and returns the data) if that fails.
DisplayList mustValidate(DisplayListData data, const Limits& limits = {});

/// Validates `data` and expects `code` with a message containing `fragment`.
void expectInvalid(DisplayListData data, ErrorCode code, const std::string& fragment,
                   const Limits& limits = {});

/// Field-by-field comparison, reporting each difference through gtest.
void expectSameData(const DisplayListData& a, const DisplayListData& b);

} // namespace tessera::dl::testing
