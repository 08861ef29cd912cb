#include "icc_transform.h"

#include "tessera/render/color_manager.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <utility>

namespace tessera::render::detail {

std::unique_ptr<LcmsContext> LcmsContext::create() {
    std::unique_ptr<LcmsContext> self(new LcmsContext());
    self->mContext = cmsCreateContext(nullptr, self.get());
    if (self->mContext == nullptr) return nullptr;
    cmsSetLogErrorHandlerTHR(self->mContext, &LcmsContext::onError);
    return self;
}

LcmsContext::~LcmsContext() {
    if (mContext != nullptr) cmsDeleteContext(mContext);
}

std::string LcmsContext::takeError() {
    std::lock_guard<std::mutex> lock(mMutex);
    return std::exchange(mLastError, {});
}

void LcmsContext::onError(cmsContext context, cmsUInt32Number /*code*/, const char* text) {
    auto* self = static_cast<LcmsContext*>(cmsGetContextUserData(context));
    if (self == nullptr) return;
    std::lock_guard<std::mutex> lock(self->mMutex);
    // Keep every message of one failure (lcms often reports a cause, then its consequence),
    // bounded so a pathological profile cannot grow it.
    if (self->mLastError.size() > 512) return;
    if (!self->mLastError.empty()) self->mLastError += "; ";
    self->mLastError += text != nullptr ? text : "unknown lcms2 error";
}

namespace {

std::string withCause(std::string message, LcmsContext& context) {
    const std::string cause = context.takeError();
    if (!cause.empty()) message += ": " + cause;
    return message;
}

struct FloatFormat {
    cmsUInt32Number format = 0;
    uint32_t channels = 0;
    float scale = 1.0f; ///< display-list value × scale = lcms value
    bool clamp = true;
};

/// PDF 32000-1 §8.6.5.5: an ICCBased profile is gray, RGB, CMYK or Lab. lcms's float formats
/// take CMYK as 0..100 % ink and Lab as its own values; gray and RGB as 0..1.
bool floatFormatOf(cmsColorSpaceSignature space, FloatFormat& out) {
    switch (space) {
    case cmsSigGrayData: out = {TYPE_GRAY_FLT, 1, 1.0f, true}; return true;
    case cmsSigRgbData: out = {TYPE_RGB_FLT, 3, 1.0f, true}; return true;
    case cmsSigCmykData: out = {TYPE_CMYK_FLT, 4, 100.0f, true}; return true;
    case cmsSigLabData: out = {TYPE_Lab_FLT, 3, 1.0f, false}; return true;
    default: return false;
    }
}

std::string signatureName(cmsColorSpaceSignature space) {
    std::string name(4, ' ');
    for (int i = 0; i < 4; ++i)
        name[i] = char((uint32_t(space) >> (24 - 8 * i)) & 0xFF);
    return "'" + name + "'";
}

} // namespace

Result<ProfileHandle> openProfile(LcmsContext& context, std::span<const uint8_t> bytes,
                                  const std::string& what) {
    context.takeError();
    ProfileHandle profile(
        cmsOpenProfileFromMemTHR(context.get(), bytes.data(), cmsUInt32Number(bytes.size())));
    if (profile == nullptr)
        return Status(ErrorCode::kInvalidArgument,
                      withCause(what + ": the ICC profile cannot be opened", context));
    return profile;
}

Result<ProfileHandle> openSrgb(LcmsContext& context) {
    ProfileHandle profile(cmsCreate_sRGBProfileTHR(context.get()));
    if (profile == nullptr)
        return Status(ErrorCode::kInternal,
                      withCause("lcms2 cannot make its sRGB profile", context));
    return profile;
}

Result<std::vector<uint8_t>> readDefaultCmykProfile(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    if (!file)
        return Status(ErrorCode::kUnavailable,
                      "the default CMYK profile " + path +
                          " is missing (install the package libgs-common, or set "
                          "TESSERA_ICC_DIR to a directory that holds " +
                          kDefaultCmykProfileName + ")");
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(file)),
                               std::istreambuf_iterator<char>());
    if (file.bad() || bytes.empty())
        return Status(ErrorCode::kUnavailable, "the default CMYK profile " + path +
                                                   " cannot be read (package libgs-common)");
    return bytes;
}

Result<FloatTransform> FloatTransform::create(LcmsContext& context, cmsHPROFILE from,
                                              cmsHPROFILE to, const std::string& what) {
    FloatFormat in, out;
    const cmsColorSpaceSignature fromSpace = cmsGetColorSpace(from);
    const cmsColorSpaceSignature toSpace = cmsGetColorSpace(to);
    if (!floatFormatOf(fromSpace, in))
        return Status(ErrorCode::kInvalidArgument, what + ": the profile's color space " +
                                                       signatureName(fromSpace) +
                                                       " is not gray, RGB, CMYK or Lab");
    if (!floatFormatOf(toSpace, out) || !out.clamp)
        return Status(ErrorCode::kInvalidArgument,
                      what + ": cannot convert into " + signatureName(toSpace));
    context.takeError();
    TransformHandle handle(cmsCreateTransformTHR(context.get(), from, in.format, to, out.format,
                                                 kIntent, kTransformFlags));
    if (handle == nullptr)
        return Status(ErrorCode::kInvalidArgument,
                      withCause(what + ": lcms2 cannot build the transform", context));
    FloatTransform t;
    t.mTransform = std::move(handle);
    t.mInputs = in.channels;
    t.mOutputs = out.channels;
    t.mInputScale = in.scale;
    t.mOutputScale = 1.0f / out.scale;
    t.mClampInput = in.clamp;
    return t;
}

void FloatTransform::apply(const float* in, float* out) const {
    float src[4], dst[4];
    for (uint32_t i = 0; i < mInputs; ++i)
        src[i] = (mClampInput ? std::clamp(in[i], 0.0f, 1.0f) : in[i]) * mInputScale;
    cmsDoTransform(mTransform.get(), src, dst, 1);
    // Float transforms are unbounded: colors outside the destination gamut come back below 0
    // or above 1 (sRGB red of pure cyan is about −2.7); clip per channel.
    for (uint32_t i = 0; i < mOutputs; ++i)
        out[i] = std::clamp(dst[i] * mOutputScale, 0.0f, 1.0f);
}

void FloatTransform::applyMany(const float* in, size_t count, float* out, size_t outStride) const {
    if (count == 0) return;
    const size_t batch = std::min(count, kManyBatch);
    std::vector<float> src(batch * mInputs), dst(batch * mOutputs);
    for (size_t start = 0; start < count; start += batch) {
        const size_t n = std::min(batch, count - start);
        const float* from = in + start * mInputs;
        for (size_t i = 0; i < n * mInputs; ++i)
            src[i] = (mClampInput ? std::clamp(from[i], 0.0f, 1.0f) : from[i]) * mInputScale;
        cmsDoTransform(mTransform.get(), src.data(), dst.data(), cmsUInt32Number(n));
        float* to = out + start * outStride;
        for (size_t p = 0; p < n; ++p)
            for (uint32_t k = 0; k < mOutputs; ++k)
                to[p * outStride + k] =
                    std::clamp(dst[p * mOutputs + k] * mOutputScale, 0.0f, 1.0f);
    }
}

TransformHandle createCmykToRgb16(LcmsContext& context, cmsHPROFILE cmyk, cmsHPROFILE rgb) {
    return TransformHandle(cmsCreateTransformTHR(context.get(), cmyk, TYPE_CMYK_16, rgb,
                                                 TYPE_RGB_16, kIntent, kTransformFlags));
}

} // namespace tessera::render::detail

namespace tessera::render {

std::string defaultCmykProfilePath() {
    const char* env = std::getenv("TESSERA_ICC_DIR");
    const std::string dir = env != nullptr && *env != '\0' ? env : detail::kDefaultIccDir;
    return dir + "/" + detail::kDefaultCmykProfileName;
}

} // namespace tessera::render
