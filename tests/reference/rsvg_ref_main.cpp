// tessera-rsvg-ref IN.svg OUT.png WIDTH HEIGHT
//
// The librsvg reference render for the acceptance tests: the SVG fitted and centred in a
// WIDTH × HEIGHT canvas (xMidYMid meet), as Tessera's fitPageTransform does. `rsvg-convert -w -h`
// would stretch the drawing instead (ENVIRONMENT.md, "Reference renderers"). The canvas starts
// transparent; cairo's ARGB32 is premultiplied, and cairo writes straight-alpha PNG.

#include <cairo.h>
#include <librsvg/rsvg.h>

#include <charconv>
#include <cstdio>
#include <cstring>
#include <string>

namespace {

bool parseDimension(const char* text, int& out) {
    const char* end = text + std::strlen(text);
    auto [ptr, ec] = std::from_chars(text, end, out);
    return ec == std::errc() && ptr == end && out > 0 && out <= 32768;
}

int fail(const std::string& message) {
    std::fprintf(stderr, "tessera-rsvg-ref: %s\n", message.c_str());
    return 1;
}

/// Renders `handle` into a fresh surface; returns an empty string or the error.
std::string renderToPng(RsvgHandle* handle, int width, int height, const char* outPath) {
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
    cairo_t* cr = cairo_create(surface);
    const RsvgRectangle viewport{0, 0, double(width), double(height)};
    GError* error = nullptr;
    std::string problem;
    if (!rsvg_handle_render_document(handle, cr, &viewport, &error)) {
        problem = std::string("render failed: ") + (error ? error->message : "unknown error");
        if (error) g_error_free(error);
    }
    cairo_destroy(cr);
    cairo_surface_flush(surface);
    if (problem.empty()) {
        const cairo_status_t status = cairo_surface_write_to_png(surface, outPath);
        if (status != CAIRO_STATUS_SUCCESS)
            problem = std::string("cannot write '") + outPath + "': " +
                      cairo_status_to_string(status);
    }
    cairo_surface_destroy(surface);
    return problem;
}

} // namespace

int main(int argc, char** argv) {
    int width = 0, height = 0;
    if (argc != 5 || !parseDimension(argv[3], width) || !parseDimension(argv[4], height))
        return fail("usage: tessera-rsvg-ref IN.svg OUT.png WIDTH HEIGHT (1..32768)");
    GError* error = nullptr;
    RsvgHandle* handle = rsvg_handle_new_from_file(argv[1], &error);
    if (!handle) {
        std::string message = std::string("cannot load '") + argv[1] + "': " +
                              (error ? error->message : "unknown error");
        if (error) g_error_free(error);
        return fail(message);
    }
    const std::string problem = renderToPng(handle, width, height, argv[2]);
    g_object_unref(handle);
    if (!problem.empty()) return fail(problem);
    return 0;
}
