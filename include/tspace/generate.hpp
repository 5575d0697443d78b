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
#include <tspace/mesh.hpp>

namespace tspace {

inline Report generate_tangents(const MeshInput& mesh, const TangentOutput& out, const Options& options = {}) {
    switch (options.method) {
        case Method::flat: return detail::flat_frames(mesh, out);
        case Method::fast: return detail::accumulate_frames<false>(mesh, out, options.weighting);
        case Method::quality: return detail::accumulate_frames<true>(mesh, out, options.weighting);
        case Method::mikktspace: break;
    }
    return detail::fail(Status::invalid_argument);
}

}  // namespace tspace
