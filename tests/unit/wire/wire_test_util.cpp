#include "wire_test_util.h"

namespace tessera::wire::testing {

void expectSameParams(const JobParams& a, const JobParams& b) {
    EXPECT_EQ(a.pageBox, b.pageBox);
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.dpi, b.dpi);
    EXPECT_EQ(a.tileSize, b.tileSize);
    EXPECT_EQ(a.region.x, b.region.x);
    EXPECT_EQ(a.region.y, b.region.y);
    EXPECT_EQ(a.region.width, b.region.width);
    EXPECT_EQ(a.region.height, b.region.height);
    EXPECT_EQ(a.colorMode, b.colorMode);
    EXPECT_EQ(a.spots, b.spots);
    EXPECT_EQ(a.antialias, b.antialias);
    EXPECT_EQ(a.backend, b.backend);
    EXPECT_EQ(a.priority, b.priority);
    EXPECT_EQ(a.deadlineMs, b.deadlineMs);
    EXPECT_EQ(a.idempotencyKey, b.idempotencyKey);
    EXPECT_EQ(a.allSpots, b.allSpots);
    EXPECT_EQ(a.outputProfile, b.outputProfile);
    EXPECT_EQ(a.displaySpace, b.displaySpace);
}

JobParams unusualParams() {
    JobParams p;
    p.pageBox = {1, 2, 300.5f, 400.25f};
    p.width = 1000;
    p.height = 700;
    p.dpi = 150.5f;
    p.tileSize = 128;
    p.region = {10, 20, 300, 200};
    p.colorMode = ColorMode::kNChannel;
    p.spots = {"PANTONE 123 C", "Varnish"};
    p.antialias = false;
    p.backend = render::BackendKind::kGpu;
    p.priority = PriorityClass::kBatch;
    p.deadlineMs = 12345;
    p.idempotencyKey = "job-42";
    p.outputProfile = 3;
    return p;
}

namespace {

class ListGenerator {
  public:
    explicit ListGenerator(uint32_t seed) : mRng(seed) {}

    dl::DisplayList generate() {
        const int count = uniform(3, 12);
        int open = 0;
        for (int i = 0; i < count; ++i) {
            const int kind = uniform(0, 9);
            if (kind <= 3)
                fill();
            else if (kind <= 5)
                stroke();
            else if (kind == 6 && open < 4) {
                mBuilder.pushClipPath(path(), transform(), rule());
                mOpen.push_back(false);
                ++open;
            } else if (kind == 7 && open < 4) {
                group();
                ++open;
            } else if (kind >= 8 && open > 0) {
                close();
                --open;
            }
        }
        while (open-- > 0)
            close();
        return mustOk(mBuilder.build());
    }

  private:
    int uniform(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(mRng); }
    float real(float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(mRng); }

    uint32_t path() {
        dl::PathBuilder p;
        p.moveTo(real(0, 64), real(0, 64));
        for (int i = uniform(1, 5); i > 0; --i) {
            switch (uniform(0, 2)) {
            case 0: p.lineTo(real(-8, 72), real(-8, 72)); break;
            case 1: p.quadTo(real(0, 64), real(0, 64), real(0, 64), real(0, 64)); break;
            default:
                p.cubicTo(real(0, 64), real(0, 64), real(0, 64), real(0, 64), real(0, 64),
                          real(0, 64));
            }
        }
        if (uniform(0, 1) == 1) p.close();
        if (uniform(0, 3) == 0) p.rect(real(0, 40), real(0, 40), real(4, 24), real(4, 24));
        return mBuilder.addPath(p);
    }

    uint32_t transform() {
        if (uniform(0, 2) != 0) return 0;
        return mBuilder.addTransform({real(0.5f, 1.5f), real(-0.3f, 0.3f), real(-0.3f, 0.3f),
                                      real(0.5f, 1.5f), real(-10, 10), real(-10, 10)});
    }

    dl::FillRule rule() {
        return uniform(0, 1) == 0 ? dl::FillRule::kNonZero : dl::FillRule::kEvenOdd;
    }

    uint32_t paint() {
        const uint32_t space = static_cast<uint32_t>(uniform(0, 2)); // gray, RGB, CMYK
        std::vector<float> components(space == dl::kDeviceGray  ? 1
                                      : space == dl::kDeviceRGB ? 3
                                                                : 4);
        for (float& c : components)
            c = real(0, 1);
        return mBuilder.addSolidPaint(space, components, uniform(0, 1) == 0 ? 1.0f : real(0.2f, 1));
    }

    void fill() { mBuilder.fillPath(path(), transform(), rule(), paint()); }

    void stroke() {
        dl::StrokeStyle style;
        style.width = real(0, 6);
        style.join = static_cast<dl::LineJoin>(uniform(0, 2));
        style.cap = static_cast<dl::LineCap>(uniform(0, 2));
        std::vector<float> dashes;
        if (uniform(0, 2) == 0) dashes = {real(1, 6), real(1, 6)};
        mBuilder.strokePath(path(), transform(), mBuilder.addStroke(style, dashes), paint());
    }

    void group() {
        dl::Group g;
        g.isolated = uniform(0, 1) == 1;
        g.opacity = uniform(0, 1) == 0 ? 1.0f : real(0.2f, 1);
        mBuilder.beginGroup(mBuilder.addGroup(g));
        mOpen.push_back(true);
    }

    void close() {
        if (mOpen.back())
            mBuilder.endGroup();
        else
            mBuilder.popClip();
        mOpen.pop_back();
    }

    std::mt19937 mRng;
    dl::DisplayListBuilder mBuilder{{0, 0, 64, 64}};
    std::vector<bool> mOpen; ///< true = group, false = clip
};

} // namespace

dl::DisplayList randomDrawableList(uint32_t seed) { return ListGenerator(seed).generate(); }

std::vector<uint8_t> patternBytes(size_t n, uint8_t salt) {
    std::vector<uint8_t> v(n);
    for (size_t i = 0; i < n; ++i)
        v[i] = static_cast<uint8_t>(i * 131 + salt);
    return v;
}

} // namespace tessera::wire::testing
