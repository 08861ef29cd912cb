#pragma once
/// \file
/// Private to tessera_wire: the DisplayList table, both ways.

#include "codec_internal.h"
#include "tessera/dl/display_list.h"
#include "tessera/wire/submit_job.h"

namespace tessera::wire::detail {

/// Which resources' bytes the encoder leaves out (they travel by hash instead).
struct OmittedBytes {
    std::vector<bool> imagePixels;  ///< per image; shorter = not omitted
    std::vector<bool> profileBytes; ///< per ICC profile
};

/// An upper bound of the bytes encodeDisplayListTable() writes for `data`.
uint64_t encodedSizeBound(const dl::DisplayListData& data);

/// Writes `data` as a DisplayList table. Precondition: encodedSizeBound(data) fits a buffer.
flatbuffers::Offset<fb::DisplayList> encodeDisplayListTable(flatbuffers::FlatBufferBuilder& b,
                                                            const dl::DisplayListData& data,
                                                            const OmittedBytes& omit = {});

/// Reads a verified DisplayList table into `out`, checking every array against `limits` before
/// reserving it and charging `budget` for what it copies. Does not validate the result.
Status decodeDisplayListTable(const fb::DisplayList& in, const DecodeLimits& limits,
                              DecodeBudget& budget, dl::DisplayListData& out);

} // namespace tessera::wire::detail
