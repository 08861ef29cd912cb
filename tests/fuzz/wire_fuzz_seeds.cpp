// Writes a seed corpus for tessera_wire_fuzz into the folder given as the only argument: one
// valid input per message type, frame streams, and the sample display lists (see the input
// format at the top of wire_fuzz.cpp).
#include "sample_lists.h"
#include "tessera/wire/frame.h"
#include "tessera/wire/messages.h"
#include "tessera/wire/submit_job.h"
#include "tessera/wire/tile.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace {

using namespace tessera;
using namespace tessera::wire;

int gWritten = 0;

void write(const std::filesystem::path& dir, const std::string& name, uint8_t selector,
           const std::vector<uint8_t>& bytes) {
    std::ofstream out(dir / name, std::ios::binary);
    out.put(static_cast<char>(selector));
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    ++gWritten;
}

template <typename T> std::vector<uint8_t> value(Result<T> r) {
    if (!r.isOk()) {
        std::fprintf(stderr, "seed: %s\n", r.status().toString().c_str());
        std::exit(1);
    }
    return std::move(r).value();
}

uint8_t selectorOf(MessageType type) { return static_cast<uint8_t>(type); }

void writeMessages(const std::filesystem::path& dir) {
    write(dir, "hello", selectorOf(MessageType::kHello), encode(Hello{{1, 2}, "token", "seed"}));
    write(dir, "welcome", selectorOf(MessageType::kWelcome),
          encode(Welcome{1, "tesserad", 1 << 20, {}, {}}));
    write(dir, "progress", selectorOf(MessageType::kProgress), encode(Progress{1, 4}));
    write(dir, "jobdone", selectorOf(MessageType::kJobDone),
          encode(JobDone{ErrorCode::kOk, "done", 4}));
    write(dir, "error", selectorOf(MessageType::kError),
          encode(Error{ErrorCode::kInvalidArgument, "command 1 (fillPath): bad", 1, false, 0}));
    write(dir, "busy", selectorOf(MessageType::kBusy), encode(Busy{100}));
    write(dir, "cancel", selectorOf(MessageType::kCancel), encode(Cancel{7}));
    write(dir, "upload", selectorOf(MessageType::kUploadResource),
          value(encode(UploadResource{ResourceKind::kImage, std::vector<uint8_t>(12, 0x80)})));
    write(dir, "ack", selectorOf(MessageType::kUploadAck), encode(UploadAck{}));
    write(dir, "ping", selectorOf(MessageType::kPing), encode(Ping{1}));
    write(dir, "pong", selectorOf(MessageType::kPong), encode(Pong{1}));
    write(dir, "drain", selectorOf(MessageType::kDrain), encode(Drain{1000, "bye"}));
    TileHeader tile;
    tile.rect = {0, 0, 2, 2};
    tile.strideBytes = 8;
    tile.backend = "cpu";
    write(dir, "tile", selectorOf(MessageType::kTile),
          value(encodeTilePayload(tile, std::vector<uint8_t>(16, 7))));
}

void writeLists(const std::filesystem::path& dir) {
    const dl::DisplayList simple = dl::testing::mustValidate(dl::testing::simpleData());
    const dl::DisplayList everything = dl::testing::mustValidate(dl::testing::everythingData());
    write(dir, "list-simple", 15, value(encodeDisplayList(simple)));
    write(dir, "list-everything", 15, value(encodeDisplayList(everything)));
    JobParams params;
    params.colorMode = ColorMode::kNChannel;
    params.spots = {"Gold"};
    write(dir, "job-simple", selectorOf(MessageType::kSubmitJob),
          value(encode(SubmitJob{params, simple, {}})));
    write(dir, "job-everything", selectorOf(MessageType::kSubmitJob),
          value(encode(SubmitJob{{}, everything, {}})));
    // Protocol 1's form: the list as a table of the job's buffer.
    write(dir, "job-simple-v1", selectorOf(MessageType::kSubmitJob),
          value(encode(SubmitJob{params, simple, {}}, 1)));
    write(dir, "job-everything-v1", selectorOf(MessageType::kSubmitJob),
          value(encode(SubmitJob{{}, everything, {}}, 1)));
    // The everything list names its ICC profile by the hash the fuzzer's store holds.
    const std::vector<ResourceRef> refs = {
        {ResourceKind::kIccProfile, 0, sha256(std::vector<uint8_t>(5, 0x01))}};
    write(dir, "job-reference", selectorOf(MessageType::kSubmitJob),
          value(encode(SubmitJob{{}, everything, refs})));
    // A stream: hello, job, ping, in chunks of 1 and of 16 bytes.
    std::vector<uint8_t> stream = value(encodeMessageFrame(Hello{{1}, "", "seed"}, 1));
    for (const auto& frame : {value(encodeMessageFrame(SubmitJob{{}, simple, {}}, 2)),
                              value(encodeMessageFrame(Ping{3}, 3))})
        stream.insert(stream.end(), frame.begin(), frame.end());
    write(dir, "stream-1", 0x00, stream);
    write(dir, "stream-16", 0xF0, stream);
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
        return 2;
    }
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    writeMessages(dir);
    writeLists(dir);
    std::printf("%d seeds written to %s\n", gWritten, dir.c_str());
    return 0;
}
