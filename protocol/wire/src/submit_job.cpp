// SubmitJob and DisplayList payloads (submit_job.h): verification, resource resolution and
// validation around the table codecs.
#include "tessera/wire/submit_job.h"

#include "display_list_codec.h"
#include "params_codec.h"
#include "tessera/wire/list_cache.h"

#include <optional>

namespace tessera::wire {
namespace {

using detail::DecodeBudget;
using detail::invalid;
using detail::limitExceeded;
using detail::withContext;
using flatbuffers::FlatBufferBuilder;

/// Verifies `bytes` as a `T` under the decode limits. When the verifier refuses, it runs again
/// with one limit relaxed at a time, so that a payload refused only for its size gets
/// kLimitExceeded naming the limit rather than kProtocol. The relaxed table bound, payload / 4,
/// is one no buffer of this schema can pass (a table takes at least 4 bytes, and a leaf table
/// repeated through a vector costs a 4-byte offset each time), so the reruns stay bounded.
template <typename T>
Result<const T*> verifyPayload(std::span<const uint8_t> bytes, const char* what,
                               const DecodeLimits& limits) {
    Result<const T*> root = detail::verifyRoot<T>(bytes, what, {limits.maxDepth, limits.maxTables});
    if (root.isOk() || bytes.size() > detail::kMaxFlatBufferBytes) return root;
    const auto relaxedTables = static_cast<uint32_t>(bytes.size() / 4 + 16);
    if (relaxedTables > limits.maxTables &&
        detail::verifyRoot<T>(bytes, what, {limits.maxDepth, relaxedTables}).isOk())
        return Status(ErrorCode::kLimitExceeded, "maxTables (" + std::to_string(limits.maxTables) +
                                                     ") exceeded: " + what +
                                                     " payload holds more FlatBuffers tables");
    constexpr uint32_t kRelaxedDepth = 64;
    if (kRelaxedDepth > limits.maxDepth &&
        detail::verifyRoot<T>(bytes, what, {kRelaxedDepth, limits.maxTables}).isOk())
        return Status(ErrorCode::kLimitExceeded, "maxDepth (" + std::to_string(limits.maxDepth) +
                                                     ") exceeded: " + what +
                                                     " payload nests tables deeper");
    return root;
}

// ---------------------------------------------------------------------------------------------
// Resource references

fb::ResourceRef pack(const ResourceRef& r) {
    return fb::ResourceRef(detail::castEnum<fb::ResourceKind>(r.kind), r.index,
                           fb::Sha256(flatbuffers::span<const uint8_t, 32>(r.hash.data(), 32)));
}

Status unpack(const fb::ResourceRef* in, ResourceRef& out) {
    const auto kind = static_cast<uint8_t>(in->kind());
    if (kind >= kResourceKindCount) return invalid("unknown resource kind " + std::to_string(kind));
    out.kind = static_cast<ResourceKind>(kind);
    out.index = in->index();
    std::copy(in->hash().bytes()->begin(), in->hash().bytes()->end(), out.hash.begin());
    return Status::ok();
}

size_t resourceCount(const dl::DisplayListData& d, ResourceKind kind) {
    return kind == ResourceKind::kImage ? d.images.size() : d.iccProfiles.size();
}

/// Each reference names an existing image or profile, each at most once.
Status checkReferences(const std::vector<ResourceRef>& refs, const dl::DisplayListData& d,
                       detail::OmittedBytes& omitted) {
    omitted.imagePixels.assign(d.images.size(), false);
    omitted.profileBytes.assign(d.iccProfiles.size(), false);
    for (size_t i = 0; i < refs.size(); ++i) {
        const ResourceRef& r = refs[i];
        const std::string context = "resources[" + std::to_string(i) + "]: ";
        if (static_cast<uint8_t>(r.kind) >= kResourceKindCount)
            return invalid(context + "unknown resource kind");
        if (r.index >= resourceCount(d, r.kind))
            return invalid(context + resourceKindName(r.kind) + " " + std::to_string(r.index) +
                           " out of range");
        std::vector<bool>& seen =
            r.kind == ResourceKind::kImage ? omitted.imagePixels : omitted.profileBytes;
        if (seen[r.index])
            return invalid(context + resourceKindName(r.kind) + " " + std::to_string(r.index) +
                           " is referenced twice");
        seen[r.index] = true;
    }
    return Status::ok();
}

/// Bytes images already hold (pixels that came inline).
uint64_t inlineImageBytes(const dl::DisplayListData& d) {
    uint64_t total = 0;
    for (const dl::Image& im : d.images)
        total += im.pixels.size();
    return total;
}

/// Fills the referenced images' pixels and profiles' bytes from `store`, bounding what is
/// copied by maxResolvedBytes, maxImageBytes (a total) and maxIccProfileBytes first.
Status resolveReferences(const std::vector<ResourceRef>& refs, const DecodeLimits& limits,
                         ResourceStore* store, dl::DisplayListData& d) {
    detail::OmittedBytes seen;
    TESSERA_RETURN_IF_ERROR(checkReferences(refs, d, seen));
    uint64_t resolved = 0, imageBytes = inlineImageBytes(d);
    for (size_t i = 0; i < refs.size(); ++i) {
        const ResourceRef& r = refs[i];
        const std::string context = "resources[" + std::to_string(i) + "] (" +
                                    resourceKindName(r.kind) + " " + std::to_string(r.index) +
                                    "): ";
        const bool image = r.kind == ResourceKind::kImage;
        std::vector<uint8_t>& target =
            image ? d.images[r.index].pixels : d.iccProfiles[r.index].bytes;
        if (!target.empty()) return invalid(context + "has inline bytes and a reference");
        if (store == nullptr)
            return Status(ErrorCode::kNotFound, context + "no resource store to resolve it");
        Result<StoredResource> found = store->lookup(r.hash);
        if (!found.isOk()) return withContext(found.status(), context);
        if (found->kind != r.kind)
            return invalid(context + "the hash names a stored " + resourceKindName(found->kind));
        const uint64_t size = found->bytes->size();
        resolved += size;
        if (resolved > limits.maxResolvedBytes)
            return limitExceeded("maxResolvedBytes", limits.maxResolvedBytes, resolved,
                                 "bytes resolved by hash");
        if (image && (imageBytes += size) > limits.displayList.maxImageBytes)
            return limitExceeded("maxImageBytes", limits.displayList.maxImageBytes, imageBytes,
                                 "image bytes in total");
        if (!image && size > limits.maxIccProfileBytes)
            return limitExceeded("maxIccProfileBytes", limits.maxIccProfileBytes, size,
                                 "profile bytes");
        target.assign(found->bytes->begin(), found->bytes->end());
    }
    return Status::ok();
}

Result<dl::DisplayList> validated(dl::DisplayListData data, const DecodeLimits& limits) {
    return dl::validate(std::move(data), limits.displayList);
}

/// A DisplayList buffer of its own (decodeDisplayList's payload, or version 2's
/// display_list_bytes) as its unvalidated draft: aligned, verified, decoded within its budget.
Result<dl::DisplayListData> decodeListBuffer(std::span<const uint8_t> bytes, const char* what,
                                             const DecodeLimits& limits) {
    const detail::AlignedPayload aligned(bytes);
    Result<const fb::DisplayList*> root =
        verifyPayload<fb::DisplayList>(aligned.bytes(), what, limits);
    if (!root.isOk()) return root.status();
    DecodeBudget budget(bytes.size());
    dl::DisplayListData data;
    TESSERA_RETURN_IF_ERROR(detail::decodeDisplayListTable(**root, limits, budget, data));
    return data;
}

/// A decoded list draft with its references resolved, validated.
Result<dl::DisplayList> resolvedAndValidated(dl::DisplayListData data,
                                             const std::vector<ResourceRef>& refs,
                                             const DecodeLimits& limits, ResourceStore* store) {
    // Each reference names one image or profile: more than they are is an error.
    const uint64_t resources = uint64_t{data.images.size()} + data.iccProfiles.size();
    if (refs.size() > resources)
        return limitExceeded("one per image and profile", resources, refs.size(), "resources");
    TESSERA_RETURN_IF_ERROR(resolveReferences(refs, limits, store, data));
    return validated(std::move(data), limits);
}

/// The list table of a SubmitJob (either form), its resources resolved, validated.
Result<dl::DisplayList> decodeListTable(const fb::DisplayList& table,
                                        const std::vector<ResourceRef>& refs,
                                        const DecodeLimits& limits, ResourceStore* store,
                                        DecodeBudget& budget) {
    dl::DisplayListData data;
    TESSERA_RETURN_IF_ERROR(detail::decodeDisplayListTable(table, limits, budget, data));
    return resolvedAndValidated(std::move(data), refs, limits, store);
}

/// Version 2's form: the list's own buffer, decoded once per distinct bytes and references.
/// `kept`: whether the cache holds the list returned.
Result<dl::DisplayList> decodeListBytes(std::span<const uint8_t> bytes,
                                        const std::vector<ResourceRef>& refs,
                                        const DecodeLimits& limits, ResourceStore* store,
                                        DisplayListCache* cache, bool& kept) {
    if (cache != nullptr) {
        if (std::optional<dl::DisplayList> found = cache->find(bytes, refs)) {
            kept = true;
            return *found;
        }
    }
    Result<dl::DisplayListData> data =
        decodeListBuffer(bytes, "SubmitJob.display_list_bytes", limits);
    if (!data.isOk()) return data.status();
    Result<dl::DisplayList> list =
        resolvedAndValidated(std::move(data).value(), refs, limits, store);
    if (list.isOk() && cache != nullptr) kept = cache->insert(bytes, refs, *list);
    return list;
}

Result<SubmitJob> decodeJob(std::span<const uint8_t> payload, const DecodeLimits& limits,
                            ResourceStore* store, DisplayListCache* cache) {
    const detail::AlignedPayload aligned(payload);
    Result<const fb::SubmitJob*> root =
        verifyPayload<fb::SubmitJob>(aligned.bytes(), "SubmitJob", limits);
    if (!root.isOk()) return root.status();
    const fb::SubmitJob& in = **root;
    if (in.params() == nullptr) return Status(ErrorCode::kProtocol, "SubmitJob without params");
    if ((in.display_list() == nullptr) == (in.display_list_bytes() == nullptr))
        return Status(ErrorCode::kProtocol,
                      in.display_list() == nullptr
                          ? "SubmitJob without a display list"
                          : "SubmitJob with both display_list and display_list_bytes");
    DecodeBudget budget(payload.size());
    JobParams params;
    TESSERA_RETURN_IF_ERROR(withContext(
        detail::decodeJobParams(*in.params(), limits.job, budget, params), "job parameters: "));
    // Bounded by the most a list may hold; decodeListTable checks them against the list's own.
    std::vector<ResourceRef> refs;
    const uint64_t maxRefs = 2 * uint64_t{limits.displayList.maxResources};
    TESSERA_RETURN_IF_ERROR(detail::copyVector(in.resources(), maxRefs,
                                               "twice maxResources (one per image and profile)",
                                               "resources", budget, refs, unpack));
    bool kept = false;
    Result<dl::DisplayList> list =
        in.display_list() != nullptr
            ? decodeListTable(*in.display_list(), refs, limits, store, budget)
            : decodeListBytes({in.display_list_bytes()->data(), in.display_list_bytes()->size()},
                              refs, limits, store, cache, kept);
    if (!list.isOk()) return list.status();
    return SubmitJob{std::move(params), std::move(list).value(), std::move(refs), kept};
}

/// encodedSizeBound() of the list plus the job's own fields.
uint64_t jobSizeBound(const SubmitJob& job) {
    uint64_t n = detail::encodedSizeBound(job.displayList.data()) + 512 +
                 job.params.idempotencyKey.size() +
                 uint64_t{job.resources.size()} * sizeof(fb::ResourceRef);
    for (const std::string& s : job.params.spots)
        n += s.size() + 16;
    return n;
}

Status checkEncodable(uint64_t bound, const char* what) {
    if (bound > detail::kMaxFlatBufferBytes)
        return limitExceeded("the FlatBuffers buffer size", detail::kMaxFlatBufferBytes, bound,
                             std::string("bytes of ") + what + " (upper bound)");
    return Status::ok();
}

} // namespace

Result<std::vector<uint8_t>> encode(const SubmitJob& job, uint16_t version) {
    const dl::DisplayListData& d = job.displayList.data();
    detail::OmittedBytes omitted;
    TESSERA_RETURN_IF_ERROR(checkReferences(job.resources, d, omitted));
    const uint64_t bound = jobSizeBound(job);
    TESSERA_RETURN_IF_ERROR(checkEncodable(bound, "SubmitJob"));
    return detail::catchAllocationFailure("encoding a job", [&]() -> Result<std::vector<uint8_t>> {
        // Version 2: the list first, as a buffer of its own, then copied in whole.
        std::optional<FlatBufferBuilder> listBuilder;
        if (version >= 2) {
            listBuilder.emplace(static_cast<size_t>(detail::encodedSizeBound(d)));
            listBuilder->Finish(detail::encodeDisplayListTable(*listBuilder, d, omitted));
        }
        FlatBufferBuilder b(static_cast<size_t>(bound));
        flatbuffers::Offset<flatbuffers::Vector<uint8_t>> listBytes = 0;
        flatbuffers::Offset<fb::DisplayList> list = 0;
        if (listBuilder) {
            // 8-byte aligned, as the list's own 8-byte fields need: decoded in place.
            b.ForceVectorAlignment(listBuilder->GetSize(), 1, 8);
            listBytes = b.CreateVector(listBuilder->GetBufferPointer(), listBuilder->GetSize());
        } else {
            list = detail::encodeDisplayListTable(b, d, omitted);
        }
        const auto params = detail::encodeJobParams(b, job.params);
        flatbuffers::Offset<flatbuffers::Vector<const fb::ResourceRef*>> refs = 0;
        if (!job.resources.empty())
            refs = b.CreateVectorOfNativeStructs<fb::ResourceRef, ResourceRef>(
                job.resources.data(), job.resources.size(), &pack);
        b.Finish(fb::CreateSubmitJob(b, params, list, refs, listBytes));
        return detail::finishedBytes(b);
    });
}

Result<SubmitJob> decodeSubmitJob(std::span<const uint8_t> payload, const DecodeLimits& limits,
                                  ResourceStore* store, DisplayListCache* cache) {
    return detail::catchAllocationFailure("decoding a job",
                                          [&] { return decodeJob(payload, limits, store, cache); });
}

Result<std::vector<uint8_t>> encodeDisplayList(const dl::DisplayList& list) {
    return encodeDisplayList(list.data());
}

Result<std::vector<uint8_t>> encodeDisplayList(const dl::DisplayListData& data) {
    const uint64_t bound = detail::encodedSizeBound(data);
    TESSERA_RETURN_IF_ERROR(checkEncodable(bound, "DisplayList"));
    return detail::catchAllocationFailure("encoding a display list",
                                          [&]() -> Result<std::vector<uint8_t>> {
                                              FlatBufferBuilder b(static_cast<size_t>(bound));
                                              b.Finish(detail::encodeDisplayListTable(b, data));
                                              return detail::finishedBytes(b);
                                          });
}

Result<dl::DisplayList> decodeDisplayList(std::span<const uint8_t> payload,
                                          const DecodeLimits& limits) {
    return detail::catchAllocationFailure(
        "decoding a display list", [&]() -> Result<dl::DisplayList> {
            Result<dl::DisplayListData> data = decodeListBuffer(payload, "DisplayList", limits);
            if (!data.isOk()) return data.status();
            return validated(std::move(data).value(), limits);
        });
}

} // namespace tessera::wire
