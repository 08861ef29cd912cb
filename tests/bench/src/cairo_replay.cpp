#include "tessera/bench/cairo_replay.h"

#include <cairo.h>
#include <cstring>
#include <vector>

namespace tessera::bench {
namespace {

cairo_matrix_t toCairo(const dl::Affine& m) {
    cairo_matrix_t out;
    cairo_matrix_init(&out, m.a, m.b, m.c, m.d, m.e, m.f);
    return out;
}

/// The command's user space → device: its transform first, then page → device.
void setUserToDevice(cairo_t* cr, const dl::Affine& transform, const cairo_matrix_t& pageToDevice) {
    cairo_matrix_t user = toCairo(transform), result;
    cairo_matrix_multiply(&result, &user, &pageToDevice); // applies `user` first
    cairo_set_matrix(cr, &result);
}

/// Builds the path in the current user space. Quadratics become cubics with control points at
/// 2/3 of the way from the ends to the quadratic's control point.
void buildPath(cairo_t* cr, const dl::DisplayList& list, uint32_t pathId) {
    const dl::PathRange& range = list.path(pathId);
    const auto verbs = list.verbs(range);
    const auto points = list.points(range);
    cairo_new_path(cr);
    size_t p = 0;
    dl::Point current{0, 0}, start{0, 0};
    for (dl::Verb verb : verbs) {
        switch (verb) {
        case dl::Verb::kMoveTo:
            current = start = points[p++];
            cairo_move_to(cr, current.x, current.y);
            break;
        case dl::Verb::kLineTo:
            current = points[p++];
            cairo_line_to(cr, current.x, current.y);
            break;
        case dl::Verb::kQuadTo: {
            const dl::Point q = points[p], end = points[p + 1];
            const dl::Point c1 = current + (q - current) * (2.0f / 3.0f);
            const dl::Point c2 = end + (q - end) * (2.0f / 3.0f);
            cairo_curve_to(cr, c1.x, c1.y, c2.x, c2.y, end.x, end.y);
            current = end;
            p += 2;
            break;
        }
        case dl::Verb::kCubicTo:
            cairo_curve_to(cr, points[p].x, points[p].y, points[p + 1].x, points[p + 1].y,
                           points[p + 2].x, points[p + 2].y);
            current = points[p + 2];
            p += 3;
            break;
        case dl::Verb::kClose:
            cairo_close_path(cr);
            current = start;
            break;
        }
    }
}

/// PDF 32000-1 §11.3.5 blend modes onto Cairo's operators (Cairo has all sixteen).
cairo_operator_t toCairo(dl::BlendMode mode) {
    static constexpr cairo_operator_t kOperators[dl::kBlendModeCount] = {
        CAIRO_OPERATOR_OVER,           CAIRO_OPERATOR_MULTIPLY,       CAIRO_OPERATOR_SCREEN,
        CAIRO_OPERATOR_OVERLAY,        CAIRO_OPERATOR_DARKEN,         CAIRO_OPERATOR_LIGHTEN,
        CAIRO_OPERATOR_COLOR_DODGE,    CAIRO_OPERATOR_COLOR_BURN,     CAIRO_OPERATOR_HARD_LIGHT,
        CAIRO_OPERATOR_SOFT_LIGHT,     CAIRO_OPERATOR_DIFFERENCE,     CAIRO_OPERATOR_EXCLUSION,
        CAIRO_OPERATOR_HSL_HUE,        CAIRO_OPERATOR_HSL_SATURATION, CAIRO_OPERATOR_HSL_COLOR,
        CAIRO_OPERATOR_HSL_LUMINOSITY,
    };
    return kOperators[static_cast<int>(mode)];
}

/// The replay's state across one list: Cairo context, the page matrix and what was left out.
class Replayer {
  public:
    Replayer(cairo_t* cr, const dl::DisplayList& list, const dl::Affine& pageToDevice)
        : mCr(cr), mList(list), mPageToDevice(toCairo(pageToDevice)) {}

    void run() {
        for (const dl::Command& command : mList.mainCommands())
            draw(command);
    }
    const CairoReplayStats& stats() const { return mStats; }

  private:
    void draw(const dl::Command& command);
    bool setSource(uint32_t paintId);
    void fill(const dl::Command& command);
    void stroke(const dl::Command& command);
    void applyStrokeStyle(const dl::StrokeStyle& style);
    void pushClip(const dl::Command& command);
    void beginGroup(uint32_t groupId);
    void endGroup();

    cairo_t* mCr;
    const dl::DisplayList& mList;
    cairo_matrix_t mPageToDevice;
    std::vector<dl::BlendMode> mGroupBlends;
    std::vector<float> mGroupOpacities;
    std::vector<double> mDashes;
    CairoReplayStats mStats;
};

void Replayer::draw(const dl::Command& command) {
    switch (command.tag) {
    case dl::CommandTag::kFillPath: fill(command); return;
    case dl::CommandTag::kStrokePath: stroke(command); return;
    case dl::CommandTag::kPushClipPath: pushClip(command); return;
    case dl::CommandTag::kPushClipStroke:
        cairo_save(mCr); // keeps push/pop balanced; the stroke outline clip itself is skipped
        ++mStats.skippedCommands;
        return;
    case dl::CommandTag::kPopClip: cairo_restore(mCr); return;
    case dl::CommandTag::kBeginGroup: beginGroup(command.resource); return;
    case dl::CommandTag::kEndGroup: endGroup(); return;
    case dl::CommandTag::kDrawImage:
    case dl::CommandTag::kDrawImageMask:
    case dl::CommandTag::kFillShading: ++mStats.skippedCommands; return;
    }
}

/// Sets a solid paint as the source; false for shading and pattern paints (not replayed).
bool Replayer::setSource(uint32_t paintId) {
    const dl::Paint& paint = mList.paint(paintId);
    if (paint.kind != dl::PaintKind::kSolid) return false;
    const auto c = mList.components(paint);
    double r = 0.5, g = 0.5, b = 0.5;
    switch (mList.colorSpace(paint.space).kind) {
    case dl::ColorSpaceKind::kGray: r = g = b = c[0]; break;
    case dl::ColorSpaceKind::kRGB: r = c[0], g = c[1], b = c[2]; break;
    case dl::ColorSpaceKind::kCMYK: // naive: no profile, as a Cairo-based renderer would do
        r = (1 - c[0]) * (1 - c[3]), g = (1 - c[1]) * (1 - c[3]), b = (1 - c[2]) * (1 - c[3]);
        break;
    default: ++mStats.unsupportedColors; break;
    }
    cairo_set_source_rgba(mCr, r, g, b, paint.alpha);
    cairo_set_operator(mCr, toCairo(paint.blend));
    return true;
}

void Replayer::fill(const dl::Command& command) {
    if (!setSource(command.paint)) {
        ++mStats.skippedCommands;
        return;
    }
    setUserToDevice(mCr, mList.transform(command.transform), mPageToDevice);
    buildPath(mCr, mList, command.path);
    cairo_set_fill_rule(mCr, command.fillRule == dl::FillRule::kEvenOdd ? CAIRO_FILL_RULE_EVEN_ODD
                                                                        : CAIRO_FILL_RULE_WINDING);
    cairo_fill(mCr);
}

void Replayer::applyStrokeStyle(const dl::StrokeStyle& style) {
    static constexpr cairo_line_join_t kJoins[] = {CAIRO_LINE_JOIN_MITER, CAIRO_LINE_JOIN_ROUND,
                                                   CAIRO_LINE_JOIN_BEVEL};
    static constexpr cairo_line_cap_t kCaps[] = {CAIRO_LINE_CAP_BUTT, CAIRO_LINE_CAP_ROUND,
                                                 CAIRO_LINE_CAP_SQUARE};
    cairo_set_line_join(mCr, kJoins[static_cast<int>(style.join)]);
    cairo_set_line_cap(mCr, kCaps[static_cast<int>(style.cap)]);
    cairo_set_miter_limit(mCr, style.miterLimit);
    if (style.width > 0) {
        cairo_set_line_width(mCr, style.width);
    } else {
        // PDF §8.4.3.2: width 0 is the thinnest line the device draws, one device pixel.
        cairo_identity_matrix(mCr);
        cairo_set_line_width(mCr, 1.0);
    }
    mDashes.clear();
    double period = 0;
    for (float d : mList.dashes(style)) {
        mDashes.push_back(d);
        period += d;
    }
    // Cairo puts the context in an error state for an all-zero array: treat it as solid.
    cairo_set_dash(mCr, mDashes.data(), period > 0 ? int(mDashes.size()) : 0, style.dashPhase);
}

void Replayer::stroke(const dl::Command& command) {
    if (!setSource(command.paint)) {
        ++mStats.skippedCommands;
        return;
    }
    setUserToDevice(mCr, mList.transform(command.transform), mPageToDevice);
    buildPath(mCr, mList, command.path);
    applyStrokeStyle(mList.stroke(command.stroke)); // after the path: width is in its space
    cairo_stroke(mCr);
}

void Replayer::pushClip(const dl::Command& command) {
    cairo_save(mCr);
    setUserToDevice(mCr, mList.transform(command.transform), mPageToDevice);
    buildPath(mCr, mList, command.path);
    cairo_set_fill_rule(mCr, command.fillRule == dl::FillRule::kEvenOdd ? CAIRO_FILL_RULE_EVEN_ODD
                                                                        : CAIRO_FILL_RULE_WINDING);
    cairo_clip(mCr);
}

/// A group becomes a Cairo group (always isolated, never knockout; soft masks are not
/// replayed and count as skipped). Its page-space bounds clip the group surface, as a renderer
/// that sizes group buffers by bounds does.
void Replayer::beginGroup(uint32_t groupId) {
    const dl::Group& group = mList.data().groups[groupId];
    if (group.softMask != dl::kNone || group.knockout) ++mStats.skippedCommands;
    cairo_save(mCr);
    if (!group.bounds.isEmpty()) {
        cairo_set_matrix(mCr, &mPageToDevice);
        cairo_new_path(mCr);
        cairo_rectangle(mCr, group.bounds.x0, group.bounds.y0, group.bounds.width(),
                        group.bounds.height());
        cairo_clip(mCr);
    }
    cairo_push_group(mCr);
    mGroupBlends.push_back(group.blend);
    mGroupOpacities.push_back(group.opacity);
}

void Replayer::endGroup() {
    cairo_pop_group_to_source(mCr);
    cairo_set_operator(mCr, toCairo(mGroupBlends.back()));
    cairo_paint_with_alpha(mCr, mGroupOpacities.back());
    mGroupBlends.pop_back();
    mGroupOpacities.pop_back();
    cairo_restore(mCr);
}

} // namespace

void CairoCanvas::SurfaceDeleter::operator()(cairo_surface_t* surface) const {
    cairo_surface_destroy(surface);
}

Result<CairoCanvas> CairoCanvas::create(uint32_t width, uint32_t height) {
    cairo_surface_t* surface =
        cairo_image_surface_create(CAIRO_FORMAT_ARGB32, int(width), int(height));
    const cairo_status_t status = cairo_surface_status(surface);
    if (status != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(surface);
        return Status(status == CAIRO_STATUS_NO_MEMORY ? ErrorCode::kOutOfMemory
                                                       : ErrorCode::kInternal,
                      std::string("cairo: ") + cairo_status_to_string(status));
    }
    return CairoCanvas(surface, width, height);
}

CairoReplayStats CairoCanvas::replay(const dl::DisplayList& list, const dl::Affine& pageToDevice) {
    cairo_t* cr = cairo_create(mSurface.get());
    cairo_set_operator(cr, CAIRO_OPERATOR_CLEAR);
    cairo_paint(cr);
    cairo_set_operator(cr, CAIRO_OPERATOR_OVER);
    Replayer replayer(cr, list, pageToDevice);
    replayer.run();
    cairo_destroy(cr);
    cairo_surface_flush(mSurface.get());
    return replayer.stats();
}

void CairoCanvas::readPixel(uint32_t x, uint32_t y, uint8_t rgba[4]) const {
    cairo_surface_flush(mSurface.get());
    const unsigned char* row = cairo_image_surface_get_data(mSurface.get()) +
                               size_t(y) * size_t(cairo_image_surface_get_stride(mSurface.get()));
    uint32_t argb = 0;
    std::memcpy(&argb, row + size_t(x) * 4, 4); // native-endian 0xAARRGGBB
    rgba[0] = uint8_t(argb >> 16), rgba[1] = uint8_t(argb >> 8), rgba[2] = uint8_t(argb);
    rgba[3] = uint8_t(argb >> 24);
}

} // namespace tessera::bench
