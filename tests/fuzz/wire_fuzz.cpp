// libFuzzer target for tessera::wire: the frame reader and every payload decoder.
//
// Input: one selector byte, then the bytes under test.
//   selector % 16 in 1..14   the rest is a payload of that MessageType, decoded by its decoder
//   selector % 16 == 0       the rest is a byte stream for FrameReader, appended in chunks of
//                            (selector / 16 + 1) bytes; each frame's payload goes to its decoder
//   selector % 16 == 15      the rest is a DisplayList payload (decodeDisplayList)
// Each decoder must return a value or an error; a crash, a sanitizer report, a leak or a
// decoded display list that breaks its invariants is a finding.
#include "tessera/wire/frame.h"
#include "tessera/wire/list_cache.h"
#include "tessera/wire/messages.h"
#include "tessera/wire/submit_job.h"
#include "tessera/wire/tile.h"

#include <cstdlib>

namespace {

using namespace tessera;
using namespace tessera::wire;

/// A store with two small resources, so references that name them resolve.
LruResourceStore& store() {
    static LruResourceStore* s = [] {
        auto* created = new LruResourceStore(1 << 20);
        (void)created->insert(ResourceKind::kImage, std::vector<uint8_t>(12, 0x80));
        (void)created->insert(ResourceKind::kIccProfile, std::vector<uint8_t>(5, 0x01));
        return created;
    }();
    return *s;
}

/// A small cache of decoded lists, so that inputs reach its eviction too.
DisplayListCache& lists() {
    static auto* cache = new DisplayListCache({1 << 20, 8});
    return *cache;
}

/// Small limits so the fuzzer reaches them.
DecodeLimits smallLimits() {
    DecodeLimits l;
    l.displayList.maxCommands = 4096;
    l.displayList.maxVerbs = 1 << 16;
    l.displayList.maxPoints = 1 << 16;
    l.displayList.maxResources = 1024;
    l.displayList.maxImageBytes = 1 << 20;
    l.displayList.maxMeshVertices = 4096;
    l.maxTables = 20000;
    l.maxResolvedBytes = 1 << 16;
    return l;
}

void check(bool invariant) {
    if (!invariant) std::abort();
}

/// A decoded list must satisfy what validate() promises; spot-check the cheap parts.
void checkList(const dl::DisplayList& list) {
    const dl::DisplayListData& d = list.data();
    check(uint64_t{d.main.firstCommand} + d.main.commandCount <= d.commands.size());
    for (const dl::Command& c : list.mainCommands())
        check(c.transform < d.transforms.size());
    for (const dl::PathRange& p : d.paths) {
        check(uint64_t{p.firstVerb} + p.verbCount <= d.verbs.size());
        check(uint64_t{p.firstPoint} + p.pointCount <= d.points.size());
    }
}

void decodePayload(uint16_t type, std::span<const uint8_t> payload) {
    switch (static_cast<MessageType>(type)) {
    case MessageType::kHello: (void)decodeHello(payload); break;
    case MessageType::kWelcome: (void)decodeWelcome(payload); break;
    case MessageType::kSubmitJob: {
        auto job = decodeSubmitJob(payload, smallLimits(), &store(), &lists());
        if (job.isOk()) {
            checkList(job->displayList);
            check(validateJobParams(job->params, smallLimits().job).isOk());
            // What decodes must encode again, in both forms.
            check(encode(*job, 1).isOk());
            check(encode(*job, 2).isOk());
            // And decode the same again, whether the cache kept the list or not.
            auto again = decodeSubmitJob(payload, smallLimits(), &store(), &lists());
            check(again.isOk());
            check(again->displayList.data().commands.size() ==
                  job->displayList.data().commands.size());
        }
        break;
    }
    case MessageType::kTile: {
        auto tile = decodeTile(payload);
        if (tile.isOk()) check(tile->pixels.size() == tile->header.pixelBytes());
        break;
    }
    case MessageType::kProgress: (void)decodeProgress(payload); break;
    case MessageType::kJobDone: (void)decodeJobDone(payload); break;
    case MessageType::kError: (void)decodeError(payload); break;
    case MessageType::kBusy: (void)decodeBusy(payload); break;
    case MessageType::kCancel: (void)decodeCancel(payload); break;
    case MessageType::kUploadResource: (void)decodeUploadResource(payload); break;
    case MessageType::kUploadAck: (void)decodeUploadAck(payload); break;
    case MessageType::kPing: (void)decodePing(payload); break;
    case MessageType::kPong: (void)decodePong(payload); break;
    case MessageType::kDrain: (void)decodeDrain(payload); break;
    }
}

void readStream(std::span<const uint8_t> bytes, size_t chunk) {
    FrameReader reader(FrameLimits{1 << 20});
    for (size_t at = 0; at < bytes.size(); at += chunk) {
        reader.append(bytes.subspan(at, std::min(chunk, bytes.size() - at)));
        for (;;) {
            auto next = reader.next();
            if (!next.isOk()) return; // the stream is broken for good
            if (!next->has_value()) break;
            const Frame& frame = **next;
            check(frame.payload.size() == frame.header.payloadBytes);
            decodePayload(frame.header.type, frame.payload);
        }
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    const uint8_t selector = data[0];
    const std::span<const uint8_t> rest(data + 1, size - 1);
    const unsigned mode = selector % 16;
    if (mode == 0) {
        readStream(rest, selector / 16 + 1u);
    } else if (mode == 15) {
        auto list = decodeDisplayList(rest, smallLimits());
        if (list.isOk()) checkList(*list);
    } else {
        decodePayload(static_cast<uint16_t>(mode), rest);
    }
    return 0;
}
