// Validation of shadings (PDF 32000-1 §8.7.4.5): the function-based, axial and radial kinds
// and the four mesh kinds.
#include "validate_internal.h"

namespace tessera::dl::detail {
namespace {

bool isMesh(ShadingKind k) { return k >= ShadingKind::kFreeFormTriangles; }

Status validateShadingFunction(const ValidationContext& ctx, const Shading& s,
                               uint32_t components) {
    if (s.function == kNone) {
        if (!isMesh(s.kind)) return invalid("function, axial and radial shadings need a function");
        return Status::ok();
    }
    if (!inRange(s.function, ctx.data.functions.size())) return invalid("function out of range");
    const SampledFunction& f = ctx.data.functions[s.function];
    const uint32_t inputs = s.kind == ShadingKind::kFunction ? 2 : 1;
    if (f.inputs != inputs || f.outputs != components)
        return invalid("function maps " + std::to_string(f.inputs) + " → " +
                       std::to_string(f.outputs) + ", needs " + std::to_string(inputs) + " → " +
                       std::to_string(components));
    return Status::ok();
}

/// The number of mesh elements' color slots (vertices or patch corners), after checking the
/// point count fits the kind.
Status meshColorSlots(const Shading& s, uint64_t& slots) {
    const size_t n = s.meshPoints.size();
    switch (s.kind) {
    case ShadingKind::kFreeFormTriangles:
        if (n == 0 || n % 3 != 0) return invalid("free-form mesh needs 3·k > 0 points");
        slots = n;
        return Status::ok();
    case ShadingKind::kLatticeTriangles:
        if (s.verticesPerRow < 2) return invalid("verticesPerRow must be >= 2");
        if (n % s.verticesPerRow != 0 || n / s.verticesPerRow < 2)
            return invalid("lattice needs at least 2 full rows of points");
        slots = n;
        return Status::ok();
    case ShadingKind::kCoonsPatch:
    case ShadingKind::kTensorPatch: {
        const size_t perPatch = s.kind == ShadingKind::kCoonsPatch ? 12 : 16;
        if (n == 0 || n % perPatch != 0)
            return invalid("patch mesh needs " + std::to_string(perPatch) + "·k > 0 points");
        slots = n / perPatch * 4;
        return Status::ok();
    }
    default: return invalid("not a mesh");
    }
}

Status validateMesh(const ValidationContext& ctx, const Shading& s, uint32_t components) {
    if (!isMesh(s.kind)) {
        if (!s.meshPoints.empty() || !s.meshColors.empty())
            return invalid("only mesh shadings have mesh points and colors");
        if (s.verticesPerRow != 0) return invalid("verticesPerRow is for lattice meshes only");
        return Status::ok();
    }
    if (s.kind != ShadingKind::kLatticeTriangles && s.verticesPerRow != 0)
        return invalid("verticesPerRow is for lattice meshes only");
    if (s.meshPoints.size() > ctx.limits.maxMeshVertices)
        return limitExceeded("maxMeshVertices", ctx.limits.maxMeshVertices, s.meshPoints.size(),
                             "mesh points");
    uint64_t slots = 0;
    TESSERA_RETURN_IF_ERROR(meshColorSlots(s, slots));
    const uint64_t expected = slots * (s.function != kNone ? 1 : components);
    if (s.meshColors.size() != expected)
        return invalid("expected " + std::to_string(expected) + " mesh colors, got " +
                       std::to_string(s.meshColors.size()));
    for (Point p : s.meshPoints)
        if (!finite(p)) return invalid("mesh points must be finite");
    for (float c : s.meshColors)
        if (!finite(c)) return invalid("mesh colors must be finite");
    return Status::ok();
}

Status validateGeometry(const Shading& s) {
    for (float c : s.coords)
        if (!finite(c)) return invalid("coords must be finite");
    for (float v : s.domain)
        if (!finite(v)) return invalid("domain must be finite");
    if (!validBool(s.extend[0]) || !validBool(s.extend[1])) return invalid("extend flags corrupt");
    if (!s.functionMatrix.isFinite()) return invalid("functionMatrix is not finite");
    if (!finite(s.bbox)) return invalid("bbox is not finite");
    if (s.kind == ShadingKind::kRadial && (s.coords[2] < 0 || s.coords[5] < 0))
        return invalid("radii must be >= 0");
    return Status::ok();
}

Status validateShading(const ValidationContext& ctx, const Shading& s) {
    if (s.kind < ShadingKind::kFunction || s.kind > ShadingKind::kTensorPatch)
        return invalid("kind out of range");
    if (!inRange(s.space, ctx.data.colorSpaces.size())) return invalid("space out of range");
    const uint32_t components = ctx.data.colorSpaces[s.space].components;
    TESSERA_RETURN_IF_ERROR(validateGeometry(s));
    TESSERA_RETURN_IF_ERROR(validateShadingFunction(ctx, s, components));
    TESSERA_RETURN_IF_ERROR(validateMesh(ctx, s, components));
    if (!s.background.empty() && s.background.size() != components)
        return invalid("background must be empty or have " + std::to_string(components) +
                       " components");
    for (float v : s.background)
        if (!finite(v)) return invalid("background is not finite");
    return Status::ok();
}

} // namespace

Status validateShadings(const ValidationContext& ctx) {
    for (size_t i = 0; i < ctx.data.shadings.size(); ++i)
        TESSERA_RETURN_IF_ERROR(withContext(validateShading(ctx, ctx.data.shadings[i]),
                                            "shading " + std::to_string(i) + ": "));
    return Status::ok();
}

} // namespace tessera::dl::detail
