#include "gl_api.h"

namespace tessera::gpu {

const char* GlApi::load(Proc (*getProc)(const char*)) {
#define TESSERA_GL_LOAD(type, name)                                                                \
    name = reinterpret_cast<type>(getProc("gl" #name));                                            \
    if (name == nullptr) return "gl" #name;
    TESSERA_GL_FUNCTIONS(TESSERA_GL_LOAD)
#undef TESSERA_GL_LOAD
    return nullptr;
}

} // namespace tessera::gpu
