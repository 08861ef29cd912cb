// Transparency groups, knockout, soft masks and group alpha (PDF 32000-1 §11.4, §11.6.5; paper §6).
#include "gpu_renderer_impl.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tessera::gpu::detail {

void GpuRendererImpl::alphaPass(const Program& p, FramebufferInstance& alpha, bool replace,
                                bool resetStencil) {
    const GlApi& gl = mContext->gl();
    gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
    if (replace) {
        gl.Disable(GL_BLEND);
    } else {
        gl.Enable(GL_BLEND);
        gl.BlendEquation(GL_FUNC_ADD);
        gl.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA); // α ∪ αg = α + (1 − α)·αg
    }
    gl.StencilOp(GL_KEEP, GL_KEEP, resetStencil ? GL_ZERO : GL_KEEP);
    gl.Uniform1i(p[U::kFirstLayer], 0);
    gl.Uniform1i(p[U::kLayerCount], 1);
    bindInstance(alpha, 0);
    gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
}

Result<FramebufferInstance*> GpuRendererImpl::renderSoftMask(uint32_t index) {
    const GlApi& gl = mContext->gl();
    const scene::PreparedSoftMask& mask = mGeometry->softMask(index);
    if (mask.rgbContent)
        return Status(ErrorCode::kUnsupported,
                      "a luminosity soft mask whose group is RGB or gray in NChannel output (the "
                      "cpu backend composites it in RGB) is not drawn by the gpu backend yet");
    auto made = mPool.acquire(mKey);
    if (!made) return made.status();
    FramebufferInstance* layer = *made;
    // The mask's group is drawn like a page of its own (§11.6.5.2): the clip levels in force
    // are set aside and every sample starts at level 0, inside no clip.
    if (Status saved = saveDepthStencil(/*forMask=*/true); !saved.isOk()) {
        mPool.release(layer);
        return saved;
    }
    mStack.push_back(layer); // released with the stack if drawing fails
    bindInstance(*layer, 0);
    gl.StencilMask(0xFF);
    gl.DepthMask(GL_TRUE);
    gl.ClearBufferfi(GL_DEPTH_STENCIL, 0, 0.0f, 0);
    gl.DepthMask(GL_FALSE);
    mClipDepth = 0;
    // An alpha mask starts transparent, a luminosity mask as its opaque backdrop color BC.
    clearLayers(*layer, mask.kind == dl::SoftMaskKind::kAlpha ? nullptr : mask.backdrop.data());
    // Nor does the group the mask belongs to, or any around it, reach into its content: the
    // content's root is an isolated surface of its own (no group alpha, shape or knockout).
    mGroups.push_back(OpenGroup{});
    const size_t groups = mGroups.size();
    for (uint32_t i = mask.first; i < mask.first + mask.count; ++i)
        if (!mGeometry->command(i).elided) TESSERA_RETURN_IF_ERROR(drawCommand(i));
    if (mStack.back() != layer || mClipDepth != 0 || mGroups.size() != groups)
        return Status(ErrorCode::kInternal, "a soft mask's content left a group or clip open");
    mGroups.pop_back();
    mStack.pop_back();
    restoreClipLevels();
    return layer;
}

Status GpuRendererImpl::beginGroup(uint32_t index, const IntRect& r) {
    // A non-trivial group (trivial ones are elided from the bins): a layer of its own, sharing
    // the tile's stencil. An isolated group starts transparent. A non-isolated one starts as a
    // copy of its backdrop and keeps its own alpha beside (§11.4.8); the planner marks it so
    // only when something in it blends with that backdrop (GroupPlanner: otherwise the two
    // agree). A knockout group's elements composite with its initial backdrop (§11.4.6).
    // Inside a knockout group every element, a nested group too, starts from the knockout
    // group's initial backdrop (§11.4.6): its copy, or transparent; and keeps its shape.
    const scene::PreparedCommand& c = mGeometry->command(index);
    if (c.rgbGroup != dl::kNone)
        return Status(ErrorCode::kUnsupported,
                      "a group whose blending space is gray or RGB in NChannel output (the cpu "
                      "backend composites it in RGB) is not drawn by the gpu backend yet");
    const OpenGroup* enclosing = mGroups.empty() ? nullptr : &mGroups.back();
    const FramebufferInstance* backdrop =
        enclosing != nullptr && enclosing->knockout ? enclosing->initial : mStack.back();
    auto layer = mPool.acquire(mKey);
    if (!layer) return layer.status();
    mStack.push_back(*layer); // released with the stack if what follows fails
    OpenGroup open{float(c.opacity) / 255.0f, c.blend, c.softMask, c.knockout};
    auto startFrom = [&](FramebufferInstance& target) {
        if (backdrop != nullptr)
            copyLayers(*backdrop, target, r);
        else
            clearToTransparent(target);
    };
    auto release = [&] {
        for (FramebufferInstance* held : {open.alpha, open.initial, open.shape})
            if (held != nullptr) mPool.release(held);
    };
    if (c.nonIsolated) {
        startFrom(**layer);
        auto alpha = clearedInstance(alphaKey());
        if (!alpha) return alpha.status();
        open.alpha = *alpha;
        if (c.knockout) {
            auto initial = mPool.acquire(mKey);
            if (!initial) {
                release();
                return initial.status();
            }
            open.initial = *initial;
            startFrom(*open.initial);
        }
    } else {
        clearToTransparent(**layer);
    }
    if (c.keepsShape) {
        auto shape = clearedInstance(alphaKey());
        if (!shape) {
            release();
            return shape.status();
        }
        open.shape = *shape;
    }
    mGroups.push_back(open);
    return Status::ok();
}

void GpuRendererImpl::setComposite(const Program& p, const IntRect& r, const OpenGroup& open,
                                   const FramebufferInstance& group,
                                   const FramebufferInstance* mask, bool knockoutShape) {
    const GlApi& gl = mContext->gl();
    const render::PixelLayout& layout = mGeometry->layout();
    const bool nchannel = render::isNChannel(layout.format);
    gl.UseProgram(p.id);
    setRect(p, r);
    bindLayers(p, U::kLayers, 0, group);
    // Samplers without a texture of their own still name one of their type (unread).
    bindLayers(p, U::kMask, 1, mask != nullptr ? *mask : group);
    bindLayers(p, U::kGroupAlpha, 3, open.alpha != nullptr ? *open.alpha : group);
    bindLayers(p, U::kGroupShape, 4, open.shape != nullptr ? *open.shape : group);
    gl.Uniform1i(p[U::kNonIsolated], open.alpha != nullptr ? GL_TRUE : GL_FALSE);
    gl.Uniform1i(p[U::kKnockoutShape], knockoutShape ? GL_TRUE : GL_FALSE);
    gl.Uniform1i(p[U::kShapeOnly], GL_FALSE);
    gl.Uniform1i(p[U::kClearBackdrop], GL_FALSE);
    gl.Uniform1f(p[U::kOpacity], open.opacity);
    gl.Uniform1i(p[U::kComplemented], nchannel ? GL_TRUE : GL_FALSE);
    gl.Uniform1i(p[U::kBlend], GLint(open.blend));
    gl.Uniform1i(p[U::kInks], GLint(nchannel ? 4 + uint32_t(layout.spots.size()) : 3u));
    gl.Uniform2ui(p[U::kKeepInks], 0, 0);
    const scene::PreparedSoftMask* soft =
        mask != nullptr ? &mGeometry->softMask(open.softMask) : nullptr;
    gl.Uniform1i(p[U::kMaskKind], soft ? GLint(soft->kind) + 1 : 0);
    const bool transfer = soft != nullptr && soft->transfer.size() == 256;
    gl.Uniform1i(p[U::kHasTransfer], transfer ? GL_TRUE : GL_FALSE);
    if (transfer) gl.Uniform1fv(p[U::kTransfer], 256, soft->transfer.data());
}

Status GpuRendererImpl::endGroup(const IntRect& r) {
    if (mStack.size() < 2 || mGroups.empty())
        return {ErrorCode::kInternal, "a group end without a begin on the gpu"};
    const GlApi& gl = mContext->gl();
    FramebufferInstance* group = mStack.back();
    const OpenGroup open = mGroups.back();
    mGroups.pop_back();
    FramebufferInstance* mask = nullptr;
    FramebufferInstance* backdrop = nullptr;
    auto done = [&](Status status) {
        for (FramebufferInstance* held :
             {group, mask, backdrop, open.alpha, open.initial, open.shape})
            if (held != nullptr) mPool.release(held);
        return status;
    };
    // What the group's result is scaled by (§11.6.5.2) is drawn while its layer is held.
    if (open.softMask != dl::kNone && !r.isEmpty()) {
        auto made = renderSoftMask(open.softMask);
        if (!made) {
            // The group's and the mask's layers are released with the stack.
            for (FramebufferInstance* held : {open.alpha, open.initial, open.shape})
                if (held != nullptr) mPool.release(held);
            return made.status();
        }
        mask = *made;
    }
    mStack.pop_back();
    if (r.isEmpty()) return done(Status::ok());
    const FramebufferInstance& parent = *mStack.back();
    const OpenGroup* enclosing = mGroups.empty() ? nullptr : &mGroups.back();
    // The group as an element of a knockout group (§11.4.6) composites with that group's
    // initial backdrop (its copy, or transparent) where its shape is, replacing what is there.
    // Otherwise a group blend mode reads the parent under the group, and a non-isolated group
    // removes it (P0, unchanged since the group began): copied aside, as for a paint.
    const bool intoKnockout = enclosing != nullptr && enclosing->knockout;
    const FramebufferInstance* under = intoKnockout ? enclosing->initial : nullptr;
    if (!intoKnockout && (open.blend != dl::BlendMode::kNormal || open.alpha != nullptr)) {
        auto copy = mPool.acquire(mKey);
        if (!copy) return done(copy.status());
        backdrop = *copy;
        copyLayers(parent, *backdrop, r);
        under = backdrop;
    }
    const bool composes = intoKnockout || under != nullptr;
    const bool multisample = group->key.samples > 1;
    const Program& plain = multisample ? mPrograms.compositeMs : mPrograms.composite;
    const Program& p = !composes     ? plain
                       : multisample ? mPrograms.compositeBlendMs
                                     : mPrograms.compositeBlend;
    gl.Disable(GL_STENCIL_TEST); // the contents were clipped when drawn
    gl.DepthFunc(GL_ALWAYS);
    gl.DepthMask(GL_FALSE);
    // The parent's own group alpha (a non-isolated parent's, or the paper's) takes the alpha
    // of this group's result: united, or in a knockout group replaced where its shape is.
    if (FramebufferInstance* parentAlpha = topAlpha()) {
        setComposite(plain, r, open, *group, mask, intoKnockout);
        alphaPass(plain, *parentAlpha, /*replace=*/intoKnockout, /*resetStencil=*/false);
    }
    // A parent that keeps its shape (deeper inside a knockout group) unites this one's.
    if (enclosing != nullptr && enclosing->shape != nullptr && open.shape != nullptr) {
        setComposite(plain, r, open, *group, mask, false);
        gl.Uniform1i(plain[U::kShapeOnly], GL_TRUE);
        alphaPass(plain, *enclosing->shape, /*replace=*/false, /*resetStencil=*/false);
    }
    setComposite(p, r, open, *group, mask, intoKnockout);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    if (composes) {
        gl.Disable(GL_BLEND);
        if (under != nullptr) bindLayers(p, U::kBackdrop, 2, *under);
        gl.Uniform1i(p[U::kBackdrop], 2);
        gl.Uniform1i(p[U::kClearBackdrop], under == nullptr ? GL_TRUE : GL_FALSE);
    } else {
        gl.Enable(GL_BLEND);
        gl.BlendEquation(GL_FUNC_ADD);
        gl.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    }
    for (uint32_t f = 0; f < parent.fbos.size(); ++f) {
        gl.Uniform1i(p[U::kFirstLayer], GLint(f * parent.layersPerFbo));
        gl.Uniform1i(p[U::kLayerCount], GLint(parent.layersOf(f)));
        bindInstance(parent, f);
        gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    }
    for (GLint unit : {0, 1, 3, 4})
        unbindLayers(unit, *group);
    if (under != nullptr) unbindLayers(2, *under);
    gl.Enable(GL_STENCIL_TEST);
    return done(Status::ok());
}

} // namespace tessera::gpu::detail
