// tspace: the one entry point that picks a method.
//
//   std::vector<glm::vec4> tangents(tspace::output_capacity(opt.method, mesh));
//   std::vector<std::uint32_t> remap(tangents.size()), indices(mesh.corner_count());
//   tspace::TangentOutput out;
//   out.tangents = &tangents[0].x; out.capacity = tangents.size();
//   out.remap = remap.data(); out.indices = indices.data();
//   tspace::Report r = tspace::generate_tangents(mesh, out, opt);
//   // r.vertex_count output vertices; draw with `indices`, copy other attributes through `remap`.
#pragma once

#include <tspace/accumulate.hpp>
#include <tspace/fast.hpp>
#include <tspace/flat.hpp>
#include <tspace/mesh.hpp>
#include <tspace/mikktspace.hpp>

namespace tspace {

// `workspace` (optional) keeps scratch memory between calls, so a loop over meshes allocates only when a mesh
// is larger than every one before it.
TSPACE_ENTRY_POINT Report generate_tangents(const MeshInput& mesh, const TangentOutput& out,
                                            const Options& options = {}, Workspace* workspace = nullptr);

#if TSPACE_DEFINE_ENTRY_POINTS
TSPACE_ENTRY_POINT Report generate_tangents(const MeshInput& mesh, const TangentOutput& out, const Options& options,
                                            Workspace* workspace) {
    if (!detail::empty_mesh(mesh) && !detail::output_strides_valid(out)) return detail::fail(Status::invalid_argument);
    Workspace local;
    Workspace& ws = workspace ? *workspace : local;
    switch (options.method) {
        case Method::flat: return detail::flat_frames(mesh, out);
        case Method::fast: return detail::fast_frames(mesh, out, options.weighting, ws, options.unused_vertices);
        case Method::quality: return detail::quality_frames(mesh, out, options.weighting, ws, options.unused_vertices);
        case Method::mikktspace: return detail::mikktspace_vertices(mesh, out, ws, options.unused_vertices);
    }
    return detail::fail(Status::invalid_argument);
}
#endif

}  // namespace tspace
