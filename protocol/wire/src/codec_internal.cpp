// Shared pieces of the payload codecs (codec_internal.h).
#include "codec_internal.h"

namespace tessera::wire::detail {

Status limitExceeded(const char* limitName, uint64_t limit, uint64_t actual,
                     const std::string& what) {
    return Status(ErrorCode::kLimitExceeded, std::string(limitName) + " (" + std::to_string(limit) +
                                                 ") exceeded: " + std::to_string(actual) + " " +
                                                 what);
}

Status withContext(Status status, const std::string& context) {
    if (status.isOk()) return status;
    return Status(status.code(), context + status.message());
}

AlignedPayload::AlignedPayload(std::span<const uint8_t> payload) : mBytes(payload) {
    // An empty span may point anywhere (even at null): there is nothing to read or copy.
    if (payload.empty() || reinterpret_cast<uintptr_t>(payload.data()) % alignof(uint64_t) == 0)
        return;
    mCopy.resize((payload.size() + sizeof(uint64_t) - 1) / sizeof(uint64_t));
    std::memcpy(mCopy.data(), payload.data(), payload.size());
    mBytes =
        std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(mCopy.data()), payload.size());
}

std::vector<uint8_t> finishedBytes(flatbuffers::FlatBufferBuilder& builder) {
    const uint8_t* data = builder.GetBufferPointer();
    return std::vector<uint8_t>(data, data + builder.GetSize());
}

Status DecodeBudget::take(uint64_t count, uint64_t elementBytes, const char* what) {
    // count < 2^32 and elementBytes is a small struct size: the product cannot overflow.
    const uint64_t bytes = count * elementBytes;
    if (bytes > mRemaining)
        return invalid(std::string(what) + ": the payload's records share data (more bytes "
                                           "decoded than the payload holds)");
    mRemaining -= bytes;
    return Status::ok();
}

Status copyString(const flatbuffers::String* in, uint64_t maxBytes, const char* limitName,
                  const char* what, DecodeBudget& budget, std::string& out) {
    const uint64_t n = in == nullptr ? 0 : in->size();
    if (n > maxBytes) return limitExceeded(limitName, maxBytes, n, std::string("bytes of ") + what);
    TESSERA_RETURN_IF_ERROR(budget.take(n, 1, what));
    out.assign(in == nullptr ? "" : in->c_str(), n);
    return Status::ok();
}

flatbuffers::Offset<flatbuffers::String> stringOrNone(flatbuffers::FlatBufferBuilder& b,
                                                      const std::string& text) {
    return text.empty() ? 0 : b.CreateString(text);
}

flatbuffers::Offset<flatbuffers::Vector<flatbuffers::Offset<flatbuffers::String>>>
stringsOrNone(flatbuffers::FlatBufferBuilder& b, const std::vector<std::string>& texts) {
    if (texts.empty()) return 0;
    std::vector<flatbuffers::Offset<flatbuffers::String>> offsets;
    offsets.reserve(texts.size());
    for (const std::string& t : texts)
        offsets.push_back(b.CreateString(t));
    return b.CreateVector(offsets);
}

} // namespace tessera::wire::detail
