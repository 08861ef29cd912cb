// Property: encode → frame → decode → render equals rendering the original, byte for byte.
#include "tessera/cpu/cpu_renderer.h"
#include "wire_test_util.h"

namespace tessera::wire {
namespace {

using testing::mustOk;

struct Rendered {
    Status status;
    render::RgbaImage image;
};

Rendered renderCpu(render::Renderer& renderer, const dl::DisplayList& list) {
    Rendered out{Status::ok(), render::RgbaImage(64, 64)};
    render::RenderOptions options;
    options.width = 64;
    options.height = 64;
    options.pageToDevice = render::fitPageTransform(list.page(), 64, 64);
    options.threads = 1;
    options.tileSize = 32;
    out.status = renderer.render(list, out.image.target(), options);
    return out;
}

/// The list as the server sees it: a SubmitJob frame read back through FrameReader.
dl::DisplayList throughTheWire(const dl::DisplayList& list) {
    const auto frame = mustOk(encodeMessageFrame(SubmitJob{{}, list, {}}, 5));
    FrameReader reader;
    // Two appends, split mid-payload, as a socket might deliver it.
    reader.append(std::span<const uint8_t>(frame).first(frame.size() / 2));
    reader.append(std::span<const uint8_t>(frame).subspan(frame.size() / 2));
    auto next = reader.next();
    EXPECT_TRUE(next.isOk() && next->has_value());
    return mustOk(decodeSubmitJob((*next)->payload)).displayList;
}

void expectSameRender(render::Renderer& renderer, const dl::DisplayList& list) {
    const Rendered direct = renderCpu(renderer, list);
    const Rendered wired = renderCpu(renderer, throughTheWire(list));
    EXPECT_EQ(direct.status.code(), wired.status.code())
        << direct.status.toString() << " / " << wired.status.toString();
    ASSERT_TRUE(direct.status.isOk()) << direct.status.toString();
    const std::span<const uint8_t> a(direct.image.data(), direct.image.sizeBytes());
    const std::span<const uint8_t> b(wired.image.data(), wired.image.sizeBytes());
    EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << "pixels differ";
}

TEST(RenderRoundTrip, SimpleListRendersTheSame) {
    const auto renderer = cpu::createCpuRenderer(1);
    expectSameRender(*renderer, dl::testing::mustValidate(dl::testing::simpleData()));
}

TEST(RenderRoundTrip, RandomListsRenderTheSame) {
    const auto renderer = cpu::createCpuRenderer(1);
    uint64_t inked = 0;
    for (uint32_t seed = 1; seed <= 60; ++seed) {
        SCOPED_TRACE(seed);
        const dl::DisplayList list = testing::randomDrawableList(seed);
        expectSameRender(*renderer, list);
        const Rendered r = renderCpu(*renderer, list);
        for (size_t i = 3; i < r.image.sizeBytes(); i += 4)
            inked += r.image.data()[i] != 0;
    }
    EXPECT_GT(inked, 10000u); // the lists draw something: the comparison is not vacuous
}

TEST(RenderRoundTrip, UnsupportedConstructsFailTheSameWay) {
    // The everything list holds constructs the CPU backend does not draw yet; both lists must
    // give the same answer, whatever it is.
    const auto renderer = cpu::createCpuRenderer(1);
    const dl::DisplayList list = dl::testing::mustValidate(dl::testing::everythingData());
    const Rendered direct = renderCpu(*renderer, list);
    const Rendered wired = renderCpu(*renderer, throughTheWire(list));
    EXPECT_EQ(direct.status.code(), wired.status.code());
    EXPECT_EQ(direct.status.message(), wired.status.message());
}

} // namespace
} // namespace tessera::wire
