#pragma once
/// \file
/// The fz_device that forwards MuPDF's device calls to a PageTranslator.

#include "mupdf.h"

namespace tessera::import {

class PageTranslator;

/// Creates the device (MuPDF allocates it; drop with fz_drop_device). May throw MuPDF errors:
/// call inside fz_try. Each callback catches every C++ exception the translator throws and
/// reports it through PageTranslator::fail, so none unwinds through MuPDF's C frames.
fz_device* newImportDevice(fz_context* ctx, PageTranslator* translator);

} // namespace tessera::import
