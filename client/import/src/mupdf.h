#pragma once
/// \file
/// MuPDF's C headers, included once for the importer's translation units.
///
/// MuPDF reports errors with setjmp/longjmp (fz_try/fz_catch). The importer's rule: a MuPDF call
/// that may throw runs only inside an fz_try in a function whose frame holds no C++ object with
/// a non-trivial destructor, so a longjmp never skips a destructor (see mupdf_calls.h). Device
/// callbacks catch every C++ exception before returning into MuPDF (see import_device.cpp).

extern "C" {
#include <mupdf/fitz.h>
}
