#pragma once
/// \file
/// Brings a PDF's embedded ICC profiles (ICCBased color spaces, PDF 32000-1 §8.6.5.5) past a
/// MuPDF built without ICC support.
///
/// Debian's MuPDF 1.21 is built with FZ_ENABLE_ICC=0 (its color-lcms.o is empty): its
/// load_icc_based never reads the profile stream and returns the space's /Alternate, or the
/// device space of its /N, and in the usual case that is the shared fz_device_rgb() itself. A
/// device call then cannot tell `/CS0 cs` (ICCBased) from `rg`, and fz_colorspace has no ICC
/// fields at all in that build (its u.icc member is compiled out). The profile is only in the
/// PDF object, so the importer walks the page's resources itself: for each ICCBased space it
/// reads the profile and puts a fresh fz_colorspace of the matching device type (Gray, RGB,
/// CMYK; MuPDF converts it by type like the device space) into MuPDF's resource store under
/// the very PDF object the interpreter will look up. pdf_load_colorspace checks that store
/// first, so every later use of the space, in content, images, shadings, groups and as the
/// alternate or base of Separation, DeviceN and Indexed spaces, reports the fresh pointer.

#include "mupdf.h"

#include <cstddef>
#include <cstdint>

namespace tessera::import {

/// Receives what installPageResourcesNoThrow finds. Neither call may throw or raise MuPDF errors.
struct IccSpaceSink {
    void* arg = nullptr;
    /// `cs` (n = the space's /N, type Gray, RGB or CMYK) now stands for an ICCBased space with
    /// the profile `profile` (`size` bytes, valid during the call only). The store holds `cs`;
    /// a sink that keeps the pointer takes its own reference.
    void (*installed)(void* arg, fz_colorspace* cs, const unsigned char* profile,
                      size_t size) = nullptr;
    /// An ICCBased space left to MuPDF, which uses its /Alternate or the device space of its
    /// /N; `construct` names why, as an import warning.
    void (*skipped)(void* arg, const char* construct) = nullptr;
    /// The document's output intent has the profile `profile` (`size` bytes, valid during the
    /// call only) of `n` components (1, 3 or 4, agreeing with the profile's header).
    void (*outputIntent)(void* arg, const unsigned char* profile, size_t size, int n) = nullptr;
};

/// Installs (see the file comment) the ICCBased spaces that `page` can use: those named by its
/// resources and, recursively, by the resources of its form XObjects, patterns, shadings, soft
/// masks, Type 3 fonts, images and annotation appearances, including alternates and bases of
/// other spaces. The same walk installs, under each image's object, an opaque decode of each JPX
/// image whose codestream carries an opacity channel that its dictionary says to ignore: no
/// /SMaskInData, or 0 (PDF 32000-1 Table 89), which MuPDF 1.21 applies anyway
/// (jpx_decoder.h); images over `maxJpxPixels` pixels, and those it cannot decode, stay MuPDF's,
/// the latter with a warning through sink.skipped. Call after fz_load_page and before
/// fz_run_page. Does nothing for documents other than PDF. Never raises MuPDF errors; a broken
/// object is skipped.
void installPageResourcesNoThrow(fz_context* ctx, fz_page* page, const IccSpaceSink& sink,
                                 uint64_t maxJpxPixels);

/// Reports the document's output intent (PDF 32000-1 §14.11.5) to sink.outputIntent: the
/// /DestOutputProfile of the catalog's /OutputIntents entry with /S /GTS_PDFX, else of the first
/// entry that has one. A profile that is unreadable or not Gray, RGB or CMYK is skipped with a
/// warning. Does nothing for documents other than PDF. Never raises MuPDF errors.
void findOutputIntentNoThrow(fz_context* ctx, fz_page* page, const IccSpaceSink& sink);

} // namespace tessera::import
