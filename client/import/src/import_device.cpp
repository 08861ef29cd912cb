#include "import_device.h"

#include "page_translator.h"

#include <exception>
#include <new>

namespace tessera::import {
namespace {

/// A MuPDF device "derived" from fz_device (fitz/device.h): fz_device must come first.
struct ImportDevice {
    fz_device base;
    PageTranslator* translator;
};

/// Runs one translator call; C++ exceptions end the import through fail(), never escape.
/// Returns whether the import has failed.
template <typename F> bool runGuarded(PageTranslator& t, F&& call) noexcept {
    if (t.failed()) return true;
    try {
        call(t);
    } catch (const std::bad_alloc&) {
        t.fail(Status(ErrorCode::kOutOfMemory, "out of memory while importing"));
    } catch (const std::exception& e) {
        t.fail(Status(ErrorCode::kInternal, std::string("import failed: ") + e.what()));
    } catch (...) {
        t.fail(Status(ErrorCode::kInternal, "import failed"));
    }
    return t.failed();
}

/// Runs one translator call; once the import has failed (a limit, say) it raises FZ_ERROR_ABORT
/// so that the run stops at once. The cookie's abort flag is not enough: the PDF interpreter
/// polls it, but the SVG, XPS and HTML ones do not, and an SVG whose <use> elements nest two
/// deep per level would otherwise run for an exponential time. Only trivially destructible
/// objects live in this frame and the callbacks' when fz_throw unwinds them.
template <typename F> void guard(fz_context* ctx, fz_device* dev, F&& call) noexcept {
    if (runGuarded(*reinterpret_cast<ImportDevice*>(dev)->translator, call))
        fz_throw(ctx, FZ_ERROR_ABORT, "import stopped");
}

void fillPath(fz_context* ctx, fz_device* dev, const fz_path* path, int evenOdd, fz_matrix ctm,
              fz_colorspace* cs, const float* color, float alpha, fz_color_params params) {
    guard(ctx, dev, [&](PageTranslator& t) {
        t.fillPath(path, evenOdd != 0, ctm, cs, color, alpha, params);
    });
}

void strokePath(fz_context* ctx, fz_device* dev, const fz_path* path, const fz_stroke_state* stroke,
                fz_matrix ctm, fz_colorspace* cs, const float* color, float alpha,
                fz_color_params params) {
    guard(ctx, dev,
          [&](PageTranslator& t) { t.strokePath(path, stroke, ctm, cs, color, alpha, params); });
}

void clipPath(fz_context* ctx, fz_device* dev, const fz_path* path, int evenOdd, fz_matrix ctm,
              fz_rect) {
    guard(ctx, dev, [&](PageTranslator& t) { t.clipPath(path, evenOdd != 0, ctm); });
}

void clipStrokePath(fz_context* ctx, fz_device* dev, const fz_path* path,
                    const fz_stroke_state* stroke, fz_matrix ctm, fz_rect) {
    guard(ctx, dev, [&](PageTranslator& t) { t.clipStrokePath(path, stroke, ctm); });
}

void fillText(fz_context* ctx, fz_device* dev, const fz_text* text, fz_matrix ctm,
              fz_colorspace* cs, const float* color, float alpha, fz_color_params params) {
    guard(ctx, dev, [&](PageTranslator& t) { t.fillText(text, ctm, cs, color, alpha, params); });
}

void strokeText(fz_context* ctx, fz_device* dev, const fz_text* text, const fz_stroke_state* stroke,
                fz_matrix ctm, fz_colorspace* cs, const float* color, float alpha,
                fz_color_params params) {
    guard(ctx, dev,
          [&](PageTranslator& t) { t.strokeText(text, stroke, ctm, cs, color, alpha, params); });
}

void clipText(fz_context* ctx, fz_device* dev, const fz_text* text, fz_matrix ctm, fz_rect) {
    guard(ctx, dev, [&](PageTranslator& t) { t.clipText(text, ctm); });
}

void clipStrokeText(fz_context* ctx, fz_device* dev, const fz_text* text,
                    const fz_stroke_state* stroke, fz_matrix ctm, fz_rect) {
    guard(ctx, dev, [&](PageTranslator& t) { t.clipStrokeText(text, stroke, ctm); });
}

void fillShade(fz_context* ctx, fz_device* dev, fz_shade* shade, fz_matrix ctm, float alpha,
               fz_color_params params) {
    guard(ctx, dev, [&](PageTranslator& t) { t.fillShade(shade, ctm, alpha, params); });
}

void fillImage(fz_context* ctx, fz_device* dev, fz_image* image, fz_matrix ctm, float alpha,
               fz_color_params params) {
    guard(ctx, dev, [&](PageTranslator& t) { t.fillImage(image, ctm, alpha, params); });
}

void fillImageMask(fz_context* ctx, fz_device* dev, fz_image* image, fz_matrix ctm,
                   fz_colorspace* cs, const float* color, float alpha, fz_color_params params) {
    guard(ctx, dev,
          [&](PageTranslator& t) { t.fillImageMask(image, ctm, cs, color, alpha, params); });
}

void clipImageMask(fz_context* ctx, fz_device* dev, fz_image* image, fz_matrix ctm, fz_rect) {
    guard(ctx, dev, [&](PageTranslator& t) { t.clipImageMask(image, ctm); });
}

void popClip(fz_context* ctx, fz_device* dev) {
    guard(ctx, dev, [&](PageTranslator& t) { t.popClip(); });
}

void beginMask(fz_context* ctx, fz_device* dev, fz_rect area, int luminosity, fz_colorspace* cs,
               const float* backdrop, fz_color_params) {
    guard(ctx, dev, [&](PageTranslator& t) { t.beginMask(area, luminosity != 0, cs, backdrop); });
}

void endMask(fz_context* ctx, fz_device* dev) {
    guard(ctx, dev, [&](PageTranslator& t) { t.endMask(); });
}

void beginGroup(fz_context* ctx, fz_device* dev, fz_rect area, fz_colorspace* cs, int isolated,
                int knockout, int blendmode, float alpha) {
    guard(ctx, dev, [&](PageTranslator& t) {
        t.beginGroup(area, cs, isolated != 0, knockout != 0, blendmode, alpha);
    });
}

void endGroup(fz_context* ctx, fz_device* dev) {
    guard(ctx, dev, [&](PageTranslator& t) { t.endGroup(); });
}

int beginTile(fz_context* ctx, fz_device* dev, fz_rect area, fz_rect view, float xStep, float yStep,
              fz_matrix ctm, int) {
    guard(ctx, dev, [&](PageTranslator& t) { t.beginTile(area, view, xStep, yStep, ctm); });
    return 0; // 0 = "not cached": MuPDF runs the cell's content (pdf-op-run.c)
}

void endTile(fz_context* ctx, fz_device* dev) {
    guard(ctx, dev, [&](PageTranslator& t) { t.endTile(); });
}

} // namespace

fz_device* newImportDevice(fz_context* ctx, PageTranslator* translator) {
    auto* dev = fz_new_derived_device(ctx, ImportDevice);
    dev->translator = translator;
    fz_device& d = dev->base;
    d.fill_path = fillPath;
    d.stroke_path = strokePath;
    d.clip_path = clipPath;
    d.clip_stroke_path = clipStrokePath;
    d.fill_text = fillText;
    d.stroke_text = strokeText;
    d.clip_text = clipText;
    d.clip_stroke_text = clipStrokeText;
    d.ignore_text = nullptr; // invisible text (render mode 3) paints nothing
    d.fill_shade = fillShade;
    d.fill_image = fillImage;
    d.fill_image_mask = fillImageMask;
    d.clip_image_mask = clipImageMask;
    d.pop_clip = popClip;
    d.begin_mask = beginMask;
    d.end_mask = endMask;
    d.begin_group = beginGroup;
    d.end_group = endGroup;
    d.begin_tile = beginTile;
    d.end_tile = endTile;
    return &dev->base;
}

} // namespace tessera::import
