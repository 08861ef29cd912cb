// The resource walk of icc_space_installer.h. Every frame here holds plain values only (the
// rule of mupdf.h): MuPDF calls that may raise run inside the fz_try of
// installPageResourcesNoThrow, of installProfile or of installOpaqueJpx.
#include "icc_space_installer.h"

#include "jpx_decoder.h"
#include "mupdf_calls.h"

extern "C" {
#include <mupdf/pdf.h>
}

#include <cstring>

namespace tessera::import {
namespace {

/// How deep resources may nest (form in pattern in form ...) and how many objects the walk
/// looks at before it stops: a hostile file cannot make it run long.
constexpr int kMaxDepth = 32;
constexpr int kMaxVisits = 100000;

/// The walk's state. Trivially destructible on purpose.
struct Walk {
    fz_context* ctx = nullptr;
    const IccSpaceSink* sink = nullptr;
    uint64_t maxJpxPixels = 0;        ///< the largest JPX image decoded afresh
    unsigned char* visited = nullptr; ///< one bit per object number below xrefLength
    int xrefLength = 0;
    int visitsLeft = kMaxVisits;
};

using Visitor = void (*)(Walk* w, pdf_obj* obj, int depth);

/// False when `obj` was seen before (an indirect object, by number) or the walk is out of
/// depth or budget. Direct objects are parts of trees under indirect ones, so they cannot
/// form cycles; the visit budget bounds them anyway.
bool enter(Walk* w, pdf_obj* obj, int depth) {
    if (!obj || depth > kMaxDepth || --w->visitsLeft < 0) return false;
    if (!pdf_is_indirect(w->ctx, obj)) return true;
    const int num = pdf_to_num(w->ctx, obj);
    if (num <= 0 || num >= w->xrefLength) return true;
    const auto bit = static_cast<unsigned char>(1u << (num & 7));
    if (w->visited[num >> 3] & bit) return false;
    w->visited[num >> 3] |= bit;
    return true;
}

void forEachValue(Walk* w, pdf_obj* dict, int depth, Visitor visit) {
    const int n = pdf_dict_len(w->ctx, dict);
    for (int i = 0; i < n; ++i)
        visit(w, pdf_dict_get_val(w->ctx, dict, i), depth);
}

enum InstallOutcome : int { kInstalled, kNotDeviceLike, kUnreadable };

/// Whether `data` is an ICC profile at all: a full header with the 'acsp' signature at byte 36
/// (ICC.1:2010 §7.2).
bool isProfile(const unsigned char* data, size_t size) {
    return size >= 128 && std::memcmp(data + 36, "acsp", 4) == 0;
}

/// The MuPDF type a profile stands in for: its data color space (header bytes 16..19,
/// ICC.1:2010 §7.2.6) must be Gray, RGB or CMYK and agree with /N. FZ_COLORSPACE_NONE for
/// everything else (Lab, other n-color profiles).
enum fz_colorspace_type profileType(const unsigned char* data, int n) {
    if (n == 1 && std::memcmp(data + 16, "GRAY", 4) == 0) return FZ_COLORSPACE_GRAY;
    if (n == 3 && std::memcmp(data + 16, "RGB ", 4) == 0) return FZ_COLORSPACE_RGB;
    if (n == 4 && std::memcmp(data + 16, "CMYK", 4) == 0) return FZ_COLORSPACE_CMYK;
    return FZ_COLORSPACE_NONE;
}

/// Stores a fresh colorspace for the ICCBased space `key` (the object the interpreter passes
/// to pdf_load_colorspace) whose profile is `stream`. Raises nothing.
void installProfile(Walk* w, pdf_obj* key, pdf_obj* stream) {
    fz_context* ctx = w->ctx;
    // Loaded already (by page loading, or as another key equal to this one): leave it.
    if (void* known = pdf_find_item(ctx, fz_drop_colorspace_imp, key)) {
        fz_drop_colorspace(ctx, static_cast<fz_colorspace*>(known));
        return;
    }
    fz_buffer* buffer = nullptr;
    fz_colorspace* cs = nullptr;
    int outcome = kInstalled;
    fz_var(buffer);
    fz_var(cs);
    fz_var(outcome);
    fz_try(ctx) {
        const int n = pdf_dict_get_int(ctx, stream, PDF_NAME(N));
        buffer = pdf_load_stream(ctx, stream);
        unsigned char* data = nullptr;
        const size_t size = fz_buffer_storage(ctx, buffer, &data);
        const enum fz_colorspace_type type =
            isProfile(data, size) ? profileType(data, n) : FZ_COLORSPACE_NONE;
        if (!isProfile(data, size)) {
            outcome = kUnreadable;
        } else if (type == FZ_COLORSPACE_NONE) {
            outcome = kNotDeviceLike;
        } else {
            cs = fz_new_colorspace(ctx, type, 0, n, "ICCBased");
            pdf_store_item(ctx, key, cs, size);
            w->sink->installed(w->sink->arg, cs, data, size);
        }
    }
    fz_always(ctx) {
        fz_drop_colorspace(ctx, cs);
        fz_drop_buffer(ctx, buffer);
    }
    fz_catch(ctx) { outcome = kUnreadable; }
    if (outcome == kNotDeviceLike)
        w->sink->skipped(w->sink->arg,
                         "ICC profile other than Gray, RGB or CMYK (or unlike its /N) "
                         "used as its alternate");
    if (outcome == kUnreadable)
        w->sink->skipped(w->sink->arg, "unreadable ICC profile used as its alternate");
}

void visitColorSpace(Walk* w, pdf_obj* cs, int depth) {
    if (!enter(w, cs, depth)) return;
    fz_context* ctx = w->ctx;
    if (pdf_is_stream(ctx, cs)) { // a bare profile stream, which MuPDF also reads as ICCBased
        installProfile(w, cs, cs);
        return;
    }
    if (!pdf_is_array(ctx, cs)) return; // a device space's name
    pdf_obj* family = pdf_array_get(ctx, cs, 0);
    if (pdf_name_eq(ctx, family, PDF_NAME(ICCBased))) {
        pdf_obj* stream = pdf_array_get(ctx, cs, 1);
        if (pdf_is_stream(ctx, stream))
            installProfile(w, cs, stream);
        else
            w->sink->skipped(w->sink->arg, "ICCBased space without a profile stream");
    } else if (pdf_name_eq(ctx, family, PDF_NAME(Separation)) ||
               pdf_name_eq(ctx, family, PDF_NAME(DeviceN))) {
        // MuPDF 1.21 reads the alternate only; DeviceN attributes (Colorants, Process) it
        // ignores, so their spaces are never loaded.
        visitColorSpace(w, pdf_array_get(ctx, cs, 2), depth + 1);
    } else if (pdf_name_eq(ctx, family, PDF_NAME(Indexed)) ||
               pdf_name_eq(ctx, family, PDF_NAME(I)) ||
               pdf_name_eq(ctx, family, PDF_NAME(Pattern))) {
        visitColorSpace(w, pdf_array_get(ctx, cs, 1), depth + 1);
    }
}

/// Whether the last filter of `image` is JPXDecode.
bool isJpx(fz_context* ctx, pdf_obj* image) {
    pdf_obj* filter = pdf_dict_geta(ctx, image, PDF_NAME(Filter), PDF_NAME(F));
    if (pdf_is_array(ctx, filter))
        filter = pdf_array_get(ctx, filter, pdf_array_len(ctx, filter) - 1);
    return pdf_name_eq(ctx, filter, PDF_NAME(JPXDecode));
}

/// The JPX data at `data` decoded afresh without its extra components (jpx_decoder.h), as a
/// pixmap in `cs` (null: the JPX's own space). Null when there is nothing to ignore, or with
/// `failed` set when it cannot be decoded here. Raises nothing: no MuPDF call in this frame
/// raises, and decodeJpxColor throws nothing.
fz_pixmap* opaqueJpxPixmap(fz_context* ctx, const unsigned char* data, size_t size,
                           fz_colorspace* cs, uint64_t maxPixels, bool& failed) noexcept {
    JpxSpace space = JpxSpace::kUnknown;
    std::string why;
    const auto channels = static_cast<uint32_t>(cs ? fz_colorspace_n(ctx, cs) : 0);
    const std::optional<JpxColor> color =
        decodeJpxColor(data, size, channels, maxPixels, space, why);
    failed = !why.empty();
    if (!color) return nullptr;
    if (!cs)
        cs = space == JpxSpace::kGray   ? fz_device_gray(ctx)
             : space == JpxSpace::kCmyk ? fz_device_cmyk(ctx)
                                        : fz_device_rgb(ctx);
    fz_pixmap* pix =
        newPixmapNoThrow(ctx, cs, static_cast<int>(color->width), static_cast<int>(color->height));
    failed = pix == nullptr;
    if (!pix) return nullptr;
    const auto stride = static_cast<size_t>(fz_pixmap_stride(ctx, pix));
    const size_t rowBytes = size_t{color->channels} * color->width;
    unsigned char* samples = fz_pixmap_samples(ctx, pix);
    for (uint32_t y = 0; y < color->height; ++y)
        std::memcpy(samples + y * stride, color->samples.data() + y * rowBytes, rowBytes);
    return pix;
}

/// A JPX image whose codestream has an opacity channel that its dictionary says to ignore
/// (no /SMaskInData, or 0: PDF 32000-1 Table 89), which MuPDF 1.21 applies anyway and
/// premultiplies by, losing the color where it is 0: the opaque image is decoded here and put
/// into MuPDF's store under the image's object, which pdf_load_image looks up first. Images
/// with /SMask, /Mask, /Decode or /ImageMask, and those in other than a Gray, RGB or CMYK
/// space, stay MuPDF's. Raises nothing.
void installOpaqueJpx(Walk* w, pdf_obj* image) {
    fz_context* ctx = w->ctx;
    if (!isJpx(ctx, image) || pdf_dict_get_int(ctx, image, PDF_NAME(SMaskInData)) != 0 ||
        pdf_dict_get(ctx, image, PDF_NAME(SMask)) || pdf_dict_get(ctx, image, PDF_NAME(Mask)) ||
        pdf_dict_geta(ctx, image, PDF_NAME(Decode), PDF_NAME(D)) ||
        pdf_dict_get_bool(ctx, image, PDF_NAME(ImageMask)))
        return;
    if (void* known = pdf_find_item(ctx, fz_drop_image_imp, image)) {
        fz_drop_image(ctx, static_cast<fz_image*>(known));
        return;
    }
    fz_buffer* buffer = nullptr;
    fz_colorspace* cs = nullptr;
    fz_pixmap* pix = nullptr;
    fz_image* opaque = nullptr;
    int failed = 0;
    fz_var(buffer);
    fz_var(cs);
    fz_var(pix);
    fz_var(opaque);
    fz_var(failed);
    fz_try(ctx) {
        pdf_obj* space = pdf_dict_geta(ctx, image, PDF_NAME(ColorSpace), PDF_NAME(CS));
        if (space) cs = pdf_load_colorspace(ctx, space);
        const enum fz_colorspace_type type = cs ? fz_colorspace_type(ctx, cs) : FZ_COLORSPACE_NONE;
        if (!cs || type == FZ_COLORSPACE_GRAY || type == FZ_COLORSPACE_RGB ||
            type == FZ_COLORSPACE_CMYK) {
            // MuPDF leaves JPXDecode to its image loader: the stream's bytes are the JPX data.
            buffer = pdf_load_stream(ctx, image);
            unsigned char* data = nullptr;
            const size_t size = fz_buffer_storage(ctx, buffer, &data);
            bool undecodable = false;
            pix = opaqueJpxPixmap(ctx, data, size, cs, w->maxJpxPixels, undecodable);
            failed = undecodable;
            if (pix) {
                opaque = fz_new_image_from_pixmap(ctx, pix, nullptr);
                opaque->interpolate = pdf_dict_get_bool(ctx, image, PDF_NAME(Interpolate));
                pdf_store_item(ctx, image, opaque, fz_image_size(ctx, opaque));
            }
        }
    }
    fz_always(ctx) {
        fz_drop_image(ctx, opaque);
        fz_drop_pixmap(ctx, pix);
        fz_drop_colorspace(ctx, cs);
        fz_drop_buffer(ctx, buffer);
    }
    fz_catch(ctx) { failed = 1; }
    if (failed)
        w->sink->skipped(w->sink->arg,
                         "JPX image whose opacity channel SMaskInData 0 ignores drawn with it");
}

void visitResources(Walk* w, pdf_obj* resources, int depth);

void visitXObject(Walk* w, pdf_obj* xobject, int depth) {
    if (!enter(w, xobject, depth)) return;
    fz_context* ctx = w->ctx;
    if (pdf_name_eq(ctx, pdf_dict_get(ctx, xobject, PDF_NAME(Subtype)), PDF_NAME(Image))) {
        visitColorSpace(w, pdf_dict_geta(ctx, xobject, PDF_NAME(ColorSpace), PDF_NAME(CS)),
                        depth + 1);
        visitXObject(w, pdf_dict_get(ctx, xobject, PDF_NAME(SMask)), depth + 1);
        installOpaqueJpx(w, xobject); // its space installed just above
        return;
    }
    visitResources(w, pdf_dict_get(ctx, xobject, PDF_NAME(Resources)), depth + 1);
    visitColorSpace(w, pdf_dict_get(ctx, pdf_dict_get(ctx, xobject, PDF_NAME(Group)), PDF_NAME(CS)),
                    depth + 1);
}

void visitShading(Walk* w, pdf_obj* shading, int depth) {
    if (!enter(w, shading, depth)) return;
    visitColorSpace(w, pdf_dict_get(w->ctx, shading, PDF_NAME(ColorSpace)), depth + 1);
}

void visitPattern(Walk* w, pdf_obj* pattern, int depth) {
    if (!enter(w, pattern, depth)) return;
    visitResources(w, pdf_dict_get(w->ctx, pattern, PDF_NAME(Resources)), depth + 1);
    visitShading(w, pdf_dict_get(w->ctx, pattern, PDF_NAME(Shading)), depth + 1);
}

void visitExtGState(Walk* w, pdf_obj* gstate, int depth) {
    if (!enter(w, gstate, depth)) return;
    pdf_obj* smask = pdf_dict_get(w->ctx, gstate, PDF_NAME(SMask));
    if (pdf_is_dict(w->ctx, smask))
        visitXObject(w, pdf_dict_get(w->ctx, smask, PDF_NAME(G)), depth + 1);
}

void visitFont(Walk* w, pdf_obj* font, int depth) {
    if (!enter(w, font, depth)) return;
    if (pdf_name_eq(w->ctx, pdf_dict_get(w->ctx, font, PDF_NAME(Subtype)), PDF_NAME(Type3)))
        visitResources(w, pdf_dict_get(w->ctx, font, PDF_NAME(Resources)), depth + 1);
}

void visitResources(Walk* w, pdf_obj* resources, int depth) {
    if (!enter(w, resources, depth) || !pdf_is_dict(w->ctx, resources)) return;
    fz_context* ctx = w->ctx;
    forEachValue(w, pdf_dict_get(ctx, resources, PDF_NAME(ColorSpace)), depth + 1, visitColorSpace);
    forEachValue(w, pdf_dict_get(ctx, resources, PDF_NAME(XObject)), depth + 1, visitXObject);
    forEachValue(w, pdf_dict_get(ctx, resources, PDF_NAME(Pattern)), depth + 1, visitPattern);
    forEachValue(w, pdf_dict_get(ctx, resources, PDF_NAME(Shading)), depth + 1, visitShading);
    forEachValue(w, pdf_dict_get(ctx, resources, PDF_NAME(ExtGState)), depth + 1, visitExtGState);
    forEachValue(w, pdf_dict_get(ctx, resources, PDF_NAME(Font)), depth + 1, visitFont);
}

/// Annotation appearances (PDF §12.5.5): /AP's N, R and D are a stream or a dictionary of
/// streams by appearance state. fz_run_page runs them after the page's contents.
void visitAnnotations(Walk* w, pdf_obj* annots) {
    fz_context* ctx = w->ctx;
    const int count = pdf_array_len(ctx, annots);
    for (int i = 0; i < count; ++i) {
        pdf_obj* ap = pdf_dict_get(ctx, pdf_array_get(ctx, annots, i), PDF_NAME(AP));
        pdf_obj* const states[] = {PDF_NAME(N), PDF_NAME(R), PDF_NAME(D)};
        for (pdf_obj* which : states) {
            pdf_obj* appearance = pdf_dict_get(ctx, ap, which);
            if (pdf_is_stream(ctx, appearance))
                visitXObject(w, appearance, 1);
            else
                forEachValue(w, appearance, 1, visitXObject);
        }
    }
}

void walkPage(Walk* w, pdf_obj* page) {
    fz_context* ctx = w->ctx;
    visitResources(w, pdf_dict_get_inheritable(ctx, page, PDF_NAME(Resources)), 0);
    visitColorSpace(w, pdf_dict_get(ctx, pdf_dict_get(ctx, page, PDF_NAME(Group)), PDF_NAME(CS)),
                    0);
    visitAnnotations(w, pdf_dict_get(ctx, page, PDF_NAME(Annots)));
}

} // namespace

void installPageResourcesNoThrow(fz_context* ctx, fz_page* page, const IccSpaceSink& sink,
                                 uint64_t maxJpxPixels) {
    pdf_page* pdfPage = pdf_page_from_fz_page(ctx, page);
    if (!pdfPage || !pdfPage->obj || !sink.installed || !sink.skipped) return;
    Walk walk;
    walk.ctx = ctx;
    walk.sink = &sink;
    walk.maxJpxPixels = maxJpxPixels;
    fz_var(walk.visited);
    fz_try(ctx) {
        walk.xrefLength = pdf_xref_len(ctx, pdfPage->doc);
        walk.visited = static_cast<unsigned char*>(
            fz_calloc(ctx, static_cast<size_t>(walk.xrefLength) / 8 + 1, 1));
        walkPage(&walk, pdfPage->obj);
    }
    fz_always(ctx) { fz_free(ctx, walk.visited); }
    fz_catch(ctx) {
        // A broken object stops the walk; the spaces and images installed so far stay, the
        // rest are MuPDF's own (spaces fall back to their alternates).
        sink.skipped(sink.arg, "ICC profile search stopped by a broken object");
    }
}

} // namespace tessera::import

namespace tessera::import {

void findOutputIntentNoThrow(fz_context* ctx, fz_page* page, const IccSpaceSink& sink) {
    pdf_page* pdfPage = pdf_page_from_fz_page(ctx, page);
    if (!pdfPage || !sink.outputIntent || !sink.skipped) return;
    fz_buffer* buffer = nullptr;
    const char* problem = nullptr;
    fz_var(buffer);
    fz_var(problem);
    fz_try(ctx) {
        pdf_obj* intents = pdf_dict_getp(ctx, pdf_trailer(ctx, pdfPage->doc), "Root/OutputIntents");
        pdf_obj* chosen = nullptr;
        const int count = pdf_array_len(ctx, intents);
        for (int i = 0; i < count; ++i) {
            pdf_obj* intent = pdf_array_get(ctx, intents, i);
            if (!pdf_is_stream(ctx, pdf_dict_get(ctx, intent, PDF_NAME(DestOutputProfile))))
                continue;
            // PDF/X's intent names the press; prefer it over PDF/A's (usually sRGB) one.
            if (pdf_name_eq(ctx, pdf_dict_get(ctx, intent, PDF_NAME(S)), PDF_NAME(GTS_PDFX))) {
                chosen = intent;
                break;
            }
            if (!chosen) chosen = intent;
        }
        if (chosen) {
            pdf_obj* stream = pdf_dict_get(ctx, chosen, PDF_NAME(DestOutputProfile));
            const int n = pdf_dict_get_int(ctx, stream, PDF_NAME(N));
            buffer = pdf_load_stream(ctx, stream);
            unsigned char* data = nullptr;
            const size_t size = fz_buffer_storage(ctx, buffer, &data);
            if (!isProfile(data, size))
                problem = "unreadable output intent profile ignored";
            else if (profileType(data, n) == FZ_COLORSPACE_NONE)
                problem = "output intent profile other than Gray, RGB or CMYK (or unlike its /N) "
                          "ignored";
            else
                sink.outputIntent(sink.arg, data, size, n);
        }
    }
    fz_always(ctx) { fz_drop_buffer(ctx, buffer); }
    fz_catch(ctx) { problem = "unreadable output intent ignored"; }
    if (problem) sink.skipped(sink.arg, problem);
}

} // namespace tessera::import
