#pragma once
/// \file
/// Loading the codec module (codec.h): the first call to codecs() loads
/// `libtessera_codec_oiio.so`, and with it OpenImageIO.

#include "tessera/codec/codec.h"
#include "tessera/dl/status.h"

#include <string>
#include <vector>

namespace tessera::codec {

/// The module's file name.
inline constexpr const char* kModuleFileName = "libtessera_codec_oiio.so";

/// The codecs, the module loaded on the first call; every later call gives the same answer.
/// The module is looked for at $TESSERA_CODEC_MODULE when that is set, else in
/// `<the executable's directory>/../lib/tessera/` (the build tree's and the installed layout),
/// else where the build put it. Errors: kUnsupported in a build without OpenImageIO
/// (TESSERA_DEVICE_CHECK); kInternal, with the loader's reason, when the module cannot be
/// loaded or is of another ABI version. Thread-safe.
[[nodiscard]] Result<const Codecs*> codecs();

/// Whether codecs() has loaded the module in this process.
bool codecsLoaded();

/// Loads the module at `path` now, as codecs() does once (loading one file twice gives the same
/// codecs). For tests and diagnostics. Errors: kInternal, with the loader's reason.
[[nodiscard]] Result<const Codecs*> loadCodecModule(const std::string& path);

/// Where codecs() looks for the module after $TESSERA_CODEC_MODULE, in order; empty in a build
/// without OpenImageIO.
std::vector<std::string> codecModuleCandidates();

} // namespace tessera::codec
