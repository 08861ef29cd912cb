#pragma once
/// \file
/// Private to tessera_wire: FlatBuffers forms of dl::Limits, JobLimits and JobParams.

#include "codec_internal.h"
#include "tessera/dl/limits.h"
#include "tessera/wire/job_params.h"

namespace tessera::wire::detail {

flatbuffers::Offset<fb::DisplayListLimits> encodeLimits(flatbuffers::FlatBufferBuilder& b,
                                                        const dl::Limits& limits);
flatbuffers::Offset<fb::JobLimits> encodeLimits(flatbuffers::FlatBufferBuilder& b,
                                                const JobLimits& limits);
dl::Limits decodeLimits(const fb::DisplayListLimits& in);
JobLimits decodeLimits(const fb::JobLimits& in);

flatbuffers::Offset<fb::JobParams> encodeJobParams(flatbuffers::FlatBufferBuilder& b,
                                                   const JobParams& params);
/// Copies the table (spots and key bounded by `limits` before they are copied) and checks the
/// result with validateJobParams().
Status decodeJobParams(const fb::JobParams& in, const JobLimits& limits, DecodeBudget& budget,
                       JobParams& out);

} // namespace tessera::wire::detail
