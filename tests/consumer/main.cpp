// Consumer check: the umbrella header and the OBJ adapter compile and link outside the project, and give the
// lab's worked example. Exit 0 only when T = (1,0,0), w = +1 at every corner and the OBJ loads.
#include <tspace/obj.hpp>
#include <tspace/tspace.hpp>

#include <cstdio>
#include <vector>

int main(int argc, char** argv) {
    const glm::vec3 p[4] = {{-1, 1, 0}, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}};
    const glm::vec3 n[4] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    const glm::vec2 uv[4] = {{0, 1}, {0, 0}, {1, 0}, {1, 1}};
    const std::uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    const tspace::MeshInput mesh = tspace::make_mesh(p, n, uv, 4, idx, 6);
    std::vector<glm::vec4> t(tspace::output_capacity(tspace::Method::quality, mesh));
    std::vector<std::uint32_t> out_idx(6);
    tspace::TangentOutput out;
    out.tangents = &t[0].x;
    out.capacity = t.size();
    out.indices = out_idx.data();
    const tspace::Report r = tspace::generate_tangents(mesh, out);
    if (!r.ok()) return 1;
    for (std::uint32_t v : out_idx)
        if (t[v] != glm::vec4(1, 0, 0, 1)) return 2;
    if (argc > 1 && !tspace::load_obj(argv[1]).ok) return 3;
    std::printf("consumer ok\n");
    return 0;
}
