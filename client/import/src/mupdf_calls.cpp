#include "mupdf_calls.h"

#include <cstring>

// Every function here follows the same shape: locals are plain values, the fz_try block is left
// only by falling through (never by return or goto, which would leave MuPDF's try stack
// pushed), and a value set inside fz_try is read afterwards only if no error was raised.

namespace tessera::import {

fz_path* outlineGlyphNoThrow(fz_context* ctx, fz_font* font, int gid, fz_matrix trm) {
    fz_path* path = nullptr;
    fz_var(path);
    fz_try(ctx) { path = fz_outline_glyph(ctx, font, gid, trm); }
    fz_catch(ctx) { path = nullptr; }
    return path;
}

bool convertColorNoThrow(fz_context* ctx, fz_colorspace* src, const float* srcValues,
                         fz_colorspace* dst, float* dstValues, int dstCount) {
    int ok = 1;
    fz_var(ok);
    fz_try(ctx) {
        fz_convert_color(ctx, src, srcValues, dst, dstValues, nullptr, fz_default_color_params);
    }
    fz_catch(ctx) { ok = 0; }
    if (!ok) std::memset(dstValues, 0, sizeof(float) * static_cast<size_t>(dstCount));
    return ok != 0;
}

fz_pixmap* imagePixmapNoThrow(fz_context* ctx, fz_image* image, int reduce) {
    fz_pixmap* pixmap = nullptr;
    fz_var(pixmap);
    fz_try(ctx) {
        if (reduce <= 1) {
            pixmap = fz_get_pixmap_from_image(ctx, image, nullptr, nullptr, nullptr, nullptr);
        } else {
            // MuPDF sizes its decode from how large `ctm` draws the image: ask for 1/reduce.
            fz_matrix ctm = fz_scale(static_cast<float>(image->w) / static_cast<float>(reduce),
                                     static_cast<float>(image->h) / static_cast<float>(reduce));
            int w = 0, h = 0;
            pixmap = fz_get_pixmap_from_image(ctx, image, nullptr, &ctm, &w, &h);
        }
    }
    fz_catch(ctx) { pixmap = nullptr; }
    return pixmap;
}

fz_pixmap* newPixmapNoThrow(fz_context* ctx, fz_colorspace* space, int width, int height) {
    fz_pixmap* pixmap = nullptr;
    fz_var(pixmap);
    fz_try(ctx) { pixmap = fz_new_pixmap(ctx, space, width, height, nullptr, 0); }
    fz_catch(ctx) { pixmap = nullptr; }
    return pixmap;
}

fz_pixmap* convertPixmapNoThrow(fz_context* ctx, fz_pixmap* pixmap, fz_colorspace* dst) {
    fz_pixmap* out = nullptr;
    fz_var(out);
    fz_try(ctx) {
        out = fz_convert_pixmap(ctx, pixmap, dst, nullptr, nullptr, fz_default_color_params, 1);
    }
    fz_catch(ctx) { out = nullptr; }
    return out;
}

bool processShadeNoThrow(fz_context* ctx, fz_shade* shade, fz_matrix ctm,
                         fz_shade_prepare_fn* prepare, fz_shade_process_fn* process, void* arg) {
    int ok = 1;
    fz_var(ok);
    fz_try(ctx) { fz_process_shade(ctx, shade, ctm, fz_infinite_rect, prepare, process, arg); }
    fz_catch(ctx) { ok = 0; }
    return ok != 0;
}

fz_stream* openCompressedBufferNoThrow(fz_context* ctx, fz_compressed_buffer* buffer) {
    fz_stream* stream = nullptr;
    fz_var(stream);
    fz_try(ctx) { stream = fz_open_compressed_buffer(ctx, buffer); }
    fz_catch(ctx) { stream = nullptr; }
    return stream;
}

size_t readStreamNoThrow(fz_context* ctx, fz_stream* stream, unsigned char* data, size_t len,
                         bool& failed) {
    size_t count = 0;
    int ok = 1;
    fz_var(count);
    fz_var(ok);
    fz_try(ctx) { count = fz_read(ctx, stream, data, len); }
    fz_catch(ctx) { ok = 0; }
    if (!ok) {
        failed = true;
        return 0;
    }
    return count;
}

bool runType3GlyphNoThrow(fz_context* ctx, fz_font* font, int gid, fz_matrix trm,
                          fz_device* device) {
    int ok = 1;
    fz_var(ok);
    fz_try(ctx) { fz_run_t3_glyph(ctx, font, gid, trm, device); }
    fz_catch(ctx) { ok = 0; }
    return ok != 0;
}

} // namespace tessera::import
