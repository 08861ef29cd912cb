#pragma once
/// \file
/// The semantics of MuPDF's device calls, expressed as display-list commands.

#include "color_mapper.h"
#include "icc_space_installer.h"
#include "image_converter.h"
#include "mupdf.h"
#include "path_converter.h"
#include "shading_converter.h"
#include "tessera/dl/builder.h"
#include "tessera/import/importer.h"
#include "warnings.h"

#include <map>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

namespace tessera::import {

/// Translates one page's device calls into a display list.
///
/// Every MuPDF "push" (clip, soft mask, group, tile) is kept on a container stack, because
/// MuPDF closes clips, clip masks, clip text and soft masks alike with pop_clip: the stack says
/// which display-list command (kPopClip or kEndGroup) each pop means, and closes whatever a
/// malformed document leaves open so the list is always balanced.
///
/// Coordinates: MuPDF reports every call in page space. Inside a tiling pattern's cell the
/// commands are mapped back into cell space by the inverse of the pattern matrix (the top of
/// the space stack).
///
/// Methods may throw std::bad_alloc; they never raise MuPDF errors (they use mupdf_calls.h).
/// The device callbacks (import_device.cpp) catch and report through fail().
class PageTranslator {
  public:
    /// `svgSource`: the document is SVG, whose stroke-width 0 means "no stroke" where PDF's
    /// means the thinnest visible line; MuPDF's SVG reader passes the 0 through unchanged.
    PageTranslator(const dl::Limits& limits, bool svgSource);
    ~PageTranslator();
    PageTranslator(const PageTranslator&) = delete;
    PageTranslator& operator=(const PageTranslator&) = delete;

    /// Binds the run's context, device (for Type 3 glyphs) and cookie (to abort) and sets the
    /// page rectangle. Never throws.
    void begin(fz_context* ctx, fz_device* device, fz_cookie* cookie, fz_rect page) noexcept;

    // One method per fz_device callback (fitz/device.h), same arguments.
    void fillPath(const fz_path* path, bool evenOdd, fz_matrix ctm, fz_colorspace* cs,
                  const float* color, float alpha, fz_color_params params);
    void strokePath(const fz_path* path, const fz_stroke_state* stroke, fz_matrix ctm,
                    fz_colorspace* cs, const float* color, float alpha, fz_color_params params);
    void clipPath(const fz_path* path, bool evenOdd, fz_matrix ctm);
    void clipStrokePath(const fz_path* path, const fz_stroke_state* stroke, fz_matrix ctm);
    void fillText(const fz_text* text, fz_matrix ctm, fz_colorspace* cs, const float* color,
                  float alpha, fz_color_params params);
    void strokeText(const fz_text* text, const fz_stroke_state* stroke, fz_matrix ctm,
                    fz_colorspace* cs, const float* color, float alpha, fz_color_params params);
    void clipText(const fz_text* text, fz_matrix ctm);
    void clipStrokeText(const fz_text* text, const fz_stroke_state* stroke, fz_matrix ctm);
    void fillShade(fz_shade* shade, fz_matrix ctm, float alpha, fz_color_params params);
    void fillImage(fz_image* image, fz_matrix ctm, float alpha, fz_color_params params);
    void fillImageMask(fz_image* image, fz_matrix ctm, fz_colorspace* cs, const float* color,
                       float alpha, fz_color_params params);
    void clipImageMask(fz_image* image, fz_matrix ctm);
    void popClip();
    void beginMask(fz_rect area, bool luminosity, fz_colorspace* cs, const float* backdrop);
    void endMask();
    void beginGroup(fz_rect area, fz_colorspace* cs, bool isolated, bool knockout, int blendmode,
                    float alpha);
    void endGroup();
    void beginTile(fz_rect area, fz_rect view, float xStep, float yStep, fz_matrix ctm);
    void endTile();

    /// Where installPageResourcesNoThrow reports to: installed spaces go to the color mapper,
    /// skipped ones to the warnings. Call after begin(); the sink points at this translator.
    IccSpaceSink iccSpaceSink() noexcept;
    /// The largest JPX image installPageResourcesNoThrow decodes afresh: the page's image
    /// pixel limit, at most what the importer keeps of an image (ImageConverter).
    uint64_t maxJpxPixels() const noexcept;

    /// Records the first failure; later calls do nothing and the run is asked to abort.
    void fail(Status status) noexcept;
    bool failed() const { return mFailed; }
    const Status& failure() const { return mFailure; }

    /// Drops the MuPDF references the translator holds. Never throws; call before the context
    /// is dropped, whether or not the run succeeded.
    void releaseMupdf() noexcept;

    /// Closes what the document left open, then builds and validates the list.
    Result<ImportResult> finish(uint32_t pageCount);

  private:
    enum class ContainerKind : uint8_t {
        kClip,        ///< kPushClip*; closed by kPopClip
        kIgnoredClip, ///< a clip that could not be translated: its pop emits nothing
        kSoftClip,    ///< clip_image_mask: a group with a soft mask; closed by kEndGroup
        /// clip_image_mask not emitted yet: if the next call fills the image whose SMask this
        /// is (MuPDF's way of drawing /SMask images), the mask becomes the image's softMask;
        /// any other call first turns it into a kSoftClip (settleSoftClip)
        kPendingSoftClip,
        kUsedSoftClip, ///< a kPendingSoftClip that became an image's softMask; pop emits nothing
        kMaskContent,  ///< between begin_mask and end_mask: a sub-list is open
        kMaskedGroup,  ///< after end_mask: a group with the soft mask; pop_clip ends it
        kGroup,        ///< begin_group ... end_group
        kTile,         ///< begin_tile ... end_tile: a sub-list is open
    };
    struct TileState {
        fz_rect area, view;
        float xStep = 0, yStep = 0;
        fz_matrix ctm;
        bool invertible = false;
    };
    struct Container {
        ContainerKind kind;
        uint32_t subList = dl::kNone;
        bool luminosity = false;
        DlColor backdrop;
        bool hasBackdrop = false;
        TileState tile;
        fz_image* maskSource = nullptr; ///< kPendingSoftClip: the clip_image_mask image
        uint32_t maskImage = dl::kNone; ///< its DeviceGray image id
        fz_matrix maskCtm = {};
    };
    /// A color that replaces the device call's color inside an uncolored Type 3 glyph.
    struct GlyphColor {
        DlColor color;
        float alpha = 1;
    };
    struct PaintKey {
        DlColor color;
        float alpha;
        bool overprint;
        uint8_t overprintMode;
        bool operator==(const PaintKey& o) const;
    };
    /// kSoftMasked: kColor with the image's SMask as its softMask.
    enum class ImageUse : uint8_t { kColor, kStencil, kGray, kSoftMasked };

    // page_translator.cpp: emission helpers and containers.
    const dl::Affine& space() const { return mSpaces.back(); }
    uint32_t transformId(fz_matrix ctm);
    uint32_t addPath(const dl::PathBuilder& path);
    void noteCommand();
    dl::Rect pageRectOf(fz_rect r) const;
    void push(Container c);
    void closeTop();
    bool closeUntil(ContainerKind kind, const char* unbalancedWarning);
    void noteColorParams(fz_color_params params);
    /// Emits a pending (or used) soft clip on top of the stack as the masked group it stands
    /// for; every device call that draws or pushes calls it first.
    void settleSoftClip();
    void emitSoftClip(uint32_t maskImage, fz_matrix ctm);

    // page_translator_paint.cpp: paints, strokes, images, shadings.
    uint32_t solidPaint(fz_colorspace* cs, const float* color, float alpha);
    uint32_t solidPaint(const DlColor& color, float alpha);
    uint32_t strokeId(const fz_stroke_state* stroke);
    uint32_t imageId(fz_image* image, ImageUse use);
    /// `image` converted with softMask = `maskImage` (the id of its SMask, ImageUse::kGray).
    uint32_t softMaskedImageId(fz_image* image, uint32_t maskImage);
    uint32_t shadingId(fz_shade* shade);
    uint32_t imageTransformId(fz_matrix ctm);

    // page_translator_text.cpp: glyph outlines and Type 3 glyphs.
    bool appendSpanOutlines(const fz_text_span& span, dl::PathBuilder& path);
    void runType3Span(const fz_text_span& span, fz_matrix ctm, const GlyphColor* color);
    static bool isType3(fz_context* ctx, fz_font* font);

    dl::Limits mLimits;
    bool mSvgSource = false;
    dl::DisplayListBuilder mBuilder;
    Warnings mWarnings;
    fz_context* mCtx = nullptr;
    fz_device* mDevice = nullptr;
    fz_cookie* mCookie = nullptr;
    dl::Rect mPage = {};
    std::unique_ptr<ColorMapper> mColors;
    std::unique_ptr<ImageConverter> mImages;
    std::unique_ptr<ShadingConverter> mShadings;

    std::vector<Container> mStack;
    std::vector<dl::Affine> mSpaces = {dl::Affine::identity()};
    std::optional<GlyphColor> mGlyphColor;
    /// The last device call's overprint (noteColorParams): paints made for it carry it.
    bool mOverprint = false;
    uint8_t mOverprintMode = 0;
    int mType3Depth = 0;

    std::optional<std::pair<PaintKey, uint32_t>> mLastPaint;
    std::optional<std::pair<ConvertedStroke, uint32_t>> mLastStroke;
    std::map<std::pair<fz_image*, ImageUse>, uint32_t> mImageIds; ///< images are kept
    std::map<fz_shade*, uint32_t> mShadingIds;                    ///< shadings are kept

    uint64_t mCommands = 0, mVerbs = 0, mPoints = 0;
    bool mFailed = false;
    Status mFailure;
};

} // namespace tessera::import
