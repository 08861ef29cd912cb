#pragma once
/// \file
/// MuPDF calls that may throw (longjmp), wrapped so that they never do.
///
/// Each wrapper runs its call inside fz_try/fz_catch in a frame that holds only trivially
/// destructible values, and reports failure by its return value. C++ code calls these, never
/// the throwing MuPDF functions directly. All take the calling thread's own context.

#include "mupdf.h"

namespace tessera::import {

/// fz_outline_glyph: the glyph's outline under `trm`, or null (Type 3 glyph, bitmap glyph,
/// error). The caller drops a non-null result with fz_drop_path.
fz_path* outlineGlyphNoThrow(fz_context* ctx, fz_font* font, int gid, fz_matrix trm);

/// fz_convert_color; false (and `dst` zeroed, `dstCount` entries) on error.
bool convertColorNoThrow(fz_context* ctx, fz_colorspace* src, const float* srcValues,
                         fz_colorspace* dst, float* dstValues, int dstCount);

/// fz_get_pixmap_from_image at native size, or reduced by at most `reduce` (>= 1, MuPDF picks
/// a power-of-two subsampling it can decode cheaply). Null on error; drop with fz_drop_pixmap.
fz_pixmap* imagePixmapNoThrow(fz_context* ctx, fz_image* image, int reduce);

/// fz_new_pixmap: `width` × `height` in `space`, no alpha, samples uninitialized. Null on
/// error; drop with fz_drop_pixmap.
fz_pixmap* newPixmapNoThrow(fz_context* ctx, fz_colorspace* space, int width, int height);

/// fz_convert_pixmap to `dst`, keeping alpha. Null on error; drop with fz_drop_pixmap.
fz_pixmap* convertPixmapNoThrow(fz_context* ctx, fz_pixmap* pixmap, fz_colorspace* dst);

/// fz_process_shade with no scissor; false on error (callbacks may have run partly).
bool processShadeNoThrow(fz_context* ctx, fz_shade* shade, fz_matrix ctm,
                         fz_shade_prepare_fn* prepare, fz_shade_process_fn* process, void* arg);

/// fz_open_compressed_buffer: a stream of the buffer's decoded (unfiltered) bytes, or null on
/// error. The caller drops a non-null result with fz_drop_stream (which never throws).
fz_stream* openCompressedBufferNoThrow(fz_context* ctx, fz_compressed_buffer* buffer);

/// fz_read: up to `len` bytes into `data`; the count read, fewer than `len` only at the end of
/// the stream or on an error (`failed` then set; MuPDF itself treats most read errors as the
/// end of the data).
size_t readStreamNoThrow(fz_context* ctx, fz_stream* stream, unsigned char* data, size_t len,
                         bool& failed);

/// fz_run_t3_glyph into `device`; false on error.
bool runType3GlyphNoThrow(fz_context* ctx, fz_font* font, int gid, fz_matrix trm,
                          fz_device* device);

} // namespace tessera::import
