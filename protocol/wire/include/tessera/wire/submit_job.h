#pragma once
/// \file
/// Jobs on the wire: SubmitJob (job parameters + display list + references to uploaded
/// resources) and the display list's own payload form.
///
/// Decoding is the one gate between the socket and the renderer. In order: the FlatBuffers
/// verifier (depth and table count bounded); every array's length against dl::Limits before
/// anything is reserved for it; a budget that refuses payloads whose records share data (so a
/// small payload cannot make the decoder allocate many times its size); resource references
/// resolved through a ResourceStore; then dl::validate(). What comes out is an immutable, valid
/// DisplayList, or a Status naming the limit or rule and, for content errors, the offending
/// command ("command 12 (fillPath): path out of range"; see commandIndexOf in messages.h).
/// No exception escapes and no input crashes the decoder. Thread-safe.

#include "tessera/dl/display_list.h"
#include "tessera/wire/job_params.h"
#include "tessera/wire/messages.h"
#include "tessera/wire/resource_store.h"

#include <span>
#include <vector>

namespace tessera::wire {

/// Image `index`'s pixels (kImage) or ICC profile `index`'s bytes (kIccProfile) were uploaded
/// before and are stored under `hash`; the payload leaves them out.
struct ResourceRef {
    ResourceKind kind = ResourceKind::kImage;
    uint32_t index = 0;
    Sha256Digest hash{};
    bool operator==(const ResourceRef&) const = default;
};

/// Client → server: render `displayList` as `params` says. The frame's request id is the job id
/// that Tile, Progress, JobDone and Cancel refer to.
struct SubmitJob {
    static constexpr MessageType kType = MessageType::kSubmitJob;
    JobParams params;
    dl::DisplayList displayList;
    /// Resources the payload names by hash instead of carrying; at most one per image/profile.
    std::vector<ResourceRef> resources;
    /// Decoding only: `displayList` is the object the DisplayListCache keeps, which later jobs
    /// with the same bytes get too (so what is prepared of it is worth keeping).
    bool listKept = false;
};

/// Named limits of the decoders (each has a test at limit + 1).
struct DecodeLimits {
    dl::Limits displayList; ///< passed to dl::validate() and checked before allocating
    JobLimits job;          ///< passed to validateJobParams()
    uint32_t maxDepth = 16; ///< FlatBuffers table nesting (the schema needs 3)
    /// FlatBuffers tables in one payload: above the 6 × maxResources + 3 a list at every
    /// default limit can hold (one table per color space, function, profile, mask, image and
    /// shading, plus the job, its parameters and its list).
    uint32_t maxTables = 8'000'000;
    uint32_t maxIccProfileBytes = 64u << 20; ///< bytes of one ICC profile
    /// Bytes one job may take from the resource store, all references together.
    uint64_t maxResolvedBytes = 1ull << 30;
};

/// The SubmitJob payload for protocol `version`: from 2 the list travels as a buffer of its
/// own (display_list_bytes, which servers keep decoded by its bytes), before that as a table
/// of the job's buffer. Images and profiles named in `job.resources` are written without
/// their bytes (the display list still holds them; the encoder does not re-hash them).
/// Errors: kInvalidArgument for a reference out of range or given twice; kLimitExceeded when
/// the payload would not fit one FlatBuffers buffer (2 GiB); kOutOfMemory.
[[nodiscard]] Result<std::vector<uint8_t>> encode(const SubmitJob& job,
                                                  uint16_t version = kMaxProtocolVersion);

class DisplayListCache;

/// Decodes a SubmitJob payload of either form (see the file comment). References resolve
/// through `store`; with no store, any reference fails with kNotFound. A list in
/// display_list_bytes form is looked up in `cache` (when given) by its bytes and references
/// and, when decoded here, kept there; a hit is neither checked against `limits` nor resolved
/// through `store` again (one cache goes with one `limits`: DisplayListCache). Errors: kProtocol
/// (not a valid FlatBuffers SubmitJob, or not exactly one form of list), kLimitExceeded (over a
/// named limit), kInvalidArgument / kUnbalanced (what validate() or validateJobParams() report),
/// kNotFound (a hash not in the store), kOutOfMemory.
[[nodiscard]] Result<SubmitJob> decodeSubmitJob(std::span<const uint8_t> payload,
                                                const DecodeLimits& limits = {},
                                                ResourceStore* store = nullptr,
                                                DisplayListCache* cache = nullptr);

/// The display list alone, as the payload of a FlatBuffers DisplayList table: for tools, tests
/// and fuzzing. Same checks as the SubmitJob codecs, without params or references.
[[nodiscard]] Result<std::vector<uint8_t>> encodeDisplayList(const dl::DisplayList& list);
/// Encodes a draft that need not be valid (tests and fuzz seeds build hostile payloads so).
[[nodiscard]] Result<std::vector<uint8_t>> encodeDisplayList(const dl::DisplayListData& data);
[[nodiscard]] Result<dl::DisplayList> decodeDisplayList(std::span<const uint8_t> payload,
                                                        const DecodeLimits& limits = {});

/// Checks job parameters against `limits`: enums in range; output size (both 0 = from dpi, or
/// both set) under maxOutputDimension / maxOutputPixels; dpi finite and > 0; tile size in
/// range; region inside the output; spots only for kNChannel, named, distinct, at most
/// maxSpots; key and deadline under their limits; page box finite. Errors: kInvalidArgument,
/// or kLimitExceeded for a value over a named limit.
Status validateJobParams(const JobParams& params, const JobLimits& limits = {});

} // namespace tessera::wire
