// What accuracy costs in time: every tspace method and weighting, and Assimp's aiProcess_CalcTangentSpace,
// on parametric surfaces (sphere, torus, jittered torus with slivers; ~10K, 100K, 1M triangles) and real
// meshes, timed with Google Benchmark beside a memcpy of the same bytes, with the angular error against the
// analytic tangent (mean, 99th percentile, max) and the agreement with MikkTSpace (max |d|, sign mismatches).
// The JavaScript peers (npm mikktspace, meshoptimizer, three.js) are timed by tools/oracle/peers.mjs on the
// meshes this program dumps; their tangents are scored here with the same metrics.
//
//   accuracy_vs_time --dump DIR [--quick]                  write the meshes for the node peers
//   accuracy_vs_time --results DIR/results.csv [--peers DIR] [--quick] [google benchmark flags]
// tools/accuracy_vs_time.sh runs the whole pipeline and writes docs/accuracy-vs-time.md and the SVG plot.
#define DOCTEST_CONFIG_DISABLE
#include "../tests/support.hpp"

#include <tspace/obj.hpp>

#include <benchmark/benchmark.h>

#ifdef TSPACE_HAVE_ASSIMP
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#endif

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace {

struct NamedMesh {
    std::string name, kind;  // kind: parametric | real
    test::Mesh mesh;
    std::vector<glm::vec4> mikk;  // per corner, the reference (tspace's mikktspace mode is bit-identical)
};

std::vector<NamedMesh> g_meshes;

void build_meshes(bool quick) {
    struct Size { const char* label; int su, sv; };
    std::vector<Size> sizes = {{"10K", 100, 50}, {"100K", 316, 158}, {"1M", 1000, 500}};
    if (quick) sizes.resize(1);
    for (const Size& s : sizes) {
        g_meshes.push_back({std::string("sphere ") + s.label, "parametric", test::sphere(s.su, s.sv), {}});
        g_meshes.push_back({std::string("torus ") + s.label, "parametric", test::torus(s.su, s.sv), {}});
        g_meshes.push_back({std::string("jittered torus ") + s.label, "parametric", test::torus(s.su, s.sv, 0.3), {}});
    }
    for (const char* path : {TSPACE_SOURCE_DIR "/data/spot.obj", TSPACE_SOURCE_DIR "/tests/data/bob.obj",
                             TSPACE_SOURCE_DIR "/tests/data/NormalTangentTest.obj"}) {
        const tspace::ObjResult r = tspace::load_obj(path);
        if (!r.ok) { std::fprintf(stderr, "%s\n", r.error.c_str()); std::exit(1); }
        test::Mesh m;
        m.positions = r.mesh.positions;
        m.normals = r.mesh.normals;
        m.uvs = r.mesh.uvs;
        m.indices = r.mesh.indices;
        std::string name = path;
        name = name.substr(name.rfind('/') + 1);
        g_meshes.push_back({name.substr(0, name.size() - 4), "real", m, {}});
        if (quick) break;
    }
    for (NamedMesh& nm : g_meshes) {
        nm.mikk.resize(nm.mesh.corner_count());
        tspace::generate_mikktspace_corners(nm.mesh.view(), nm.mikk.data());
    }
}

// Unindexed corners for the node peers: uint32 n, float positions[3n], normals[3n], uvs[2n], uint32 indices
// count m, indices[m] (the indexed form too, for peers that take it).
void dump(const std::string& dir) {
    std::ofstream list(dir + "/meshes.txt");
    for (std::size_t i = 0; i < g_meshes.size(); ++i) {
        const test::Mesh& m = g_meshes[i].mesh;
        const std::string file = dir + "/mesh" + std::to_string(i) + ".bin";
        std::ofstream f(file, std::ios::binary);
        const std::uint32_t nv = std::uint32_t(m.positions.size()), ni = std::uint32_t(m.indices.size());
        f.write(reinterpret_cast<const char*>(&nv), 4);
        f.write(reinterpret_cast<const char*>(m.positions.data()), 12 * nv);
        f.write(reinterpret_cast<const char*>(m.normals.data()), 12 * nv);
        f.write(reinterpret_cast<const char*>(m.uvs.data()), 8 * nv);
        f.write(reinterpret_cast<const char*>(&ni), 4);
        f.write(reinterpret_cast<const char*>(m.indices.data()), 4 * ni);
        list << "mesh" << i << "\t" << g_meshes[i].name << "\t" << m.indices.size() / 3 << "\n";
    }
}

struct Accuracy {
    double mean = -1, p99 = -1, max = -1;  // degrees against the analytic tangent (parametric meshes only)
    double mikk_max_abs = 0;
    std::size_t sign_mismatches = 0;
};

Accuracy score(const NamedMesh& nm, const std::vector<glm::vec4>& corners) {
    Accuracy a;
    const test::Mesh& m = nm.mesh;
    std::vector<double> errors;
    for (std::size_t c = 0; c < m.corner_count(); ++c) {
        for (int k = 0; k < 3; ++k) a.mikk_max_abs = std::max(a.mikk_max_abs, double(std::abs(corners[c][k] - nm.mikk[c][k])));
        a.sign_mismatches += (corners[c].w < 0) != (nm.mikk[c].w < 0);
        const std::uint32_t v = m.corner_vertex(c);
        if (nm.kind == "parametric" && m.has_analytic[v]) {
            const glm::dvec3 t{glm::vec3(corners[c])}, e{m.analytic_tangents[v]};
            const double l = glm::length(t);
            errors.push_back(l > 0 ? std::atan2(glm::length(glm::cross(t, e)), glm::dot(t, e)) * 180.0 / test::kPi : 180.0);
        }
    }
    if (!errors.empty()) {
        std::sort(errors.begin(), errors.end());
        double sum = 0;
        for (double e : errors) sum += e;
        a.mean = sum / double(errors.size());
        a.p99 = errors[std::min(errors.size() - 1, std::size_t(0.99 * double(errors.size())))];
        a.max = errors.back();
    }
    return a;
}

struct Row {
    std::string mesh, method, runtime;
    std::size_t triangles = 0;
    double ns_per_tri = 0, x_memcpy = 0, scratch = -1;
    Accuracy acc;
};
std::vector<Row> g_rows;

std::size_t io_bytes(const test::Mesh& m) { return m.positions.size() * (12 + 12 + 8 + 16) + m.indices.size() * 8; }

struct Method {
    std::string name;
    tspace::Options options;
};

// One call of a tspace method, what the benchmarks time: mikktspace per corner, the others per vertex.
tspace::Report generate(const tspace::MeshInput& in, const tspace::Options& o, const tspace::TangentOutput& out, glm::vec4* corners,
                        tspace::Workspace& ws) {
    return o.method == tspace::Method::mikktspace ? tspace::generate_mikktspace_corners(in, corners, {}, &ws)
                                                  : tspace::generate_tangents(in, out, o, &ws);
}

std::vector<glm::vec4> run_tspace(const test::Mesh& m, const tspace::Options& o, tspace::Workspace& ws, std::vector<glm::vec4>& tangents,
                                  std::vector<std::uint32_t>& indices) {
    const tspace::MeshInput in = m.view();
    std::vector<glm::vec4> corners(in.corner_count());
    tspace::TangentOutput out;
    out.tangents = &tangents[0].x;
    out.capacity = tangents.size();
    out.indices = indices.data();
    generate(in, o, out, corners.data(), ws);
    if (o.method != tspace::Method::mikktspace)
        for (std::size_t c = 0; c < corners.size(); ++c) corners[c] = tangents[indices[c]];
    return corners;
}

#ifdef TSPACE_HAVE_ASSIMP
// Assimp gets the mesh as its OBJ importer would build it (one vertex per corner, in face order); only
// aiProcess_CalcTangentSpace is timed. Its bitangent stream gives the handedness.
std::string as_obj(const test::Mesh& m) {
    std::string s;
    char line[160];
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\nvn %.9g %.9g %.9g\nvt %.9g %.9g\n", m.positions[v].x, m.positions[v].y, m.positions[v].z,
                      m.normals[v].x, m.normals[v].y, m.normals[v].z, m.uvs[v].x, m.uvs[v].y);
        s += line;
    }
    for (std::size_t c = 0; c < m.corner_count(); c += 3) {
        const unsigned a = m.corner_vertex(c) + 1, b = m.corner_vertex(c + 1) + 1, d = m.corner_vertex(c + 2) + 1;
        std::snprintf(line, sizeof line, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", a, a, a, b, b, b, d, d, d);
        s += line;
    }
    return s;
}

std::vector<glm::vec4> assimp_corners(const aiScene* scene, std::size_t corners) {
    std::vector<glm::vec4> out(corners, glm::vec4(0.0f));
    const aiMesh* mesh = scene->mMeshes[0];
    if (!mesh->mTangents || mesh->mNumVertices != corners) return {};
    for (std::size_t c = 0; c < corners; ++c) {
        const aiVector3D t = mesh->mTangents[c], b = mesh->mBitangents[c], n = mesh->mNormals[c];
        const glm::vec3 T(t.x, t.y, t.z), B(b.x, b.y, b.z), N(n.x, n.y, n.z);
        out[c] = glm::vec4(T, glm::dot(glm::cross(N, T), B) < 0 ? -1.0f : 1.0f);
    }
    return out;
}
#endif

std::vector<glm::vec4> read_peer(const std::string& path, std::size_t corners) {
    std::vector<glm::vec4> t(corners);
    std::ifstream f(path, std::ios::binary);
    if (!f.read(reinterpret_cast<char*>(t.data()), std::streamsize(corners * sizeof(glm::vec4)))) t.clear();
    return t;
}

void write_results(const std::string& path) {
    std::ofstream f(path);
    f << "mesh\ttriangles\tmethod\truntime\tns_per_tri\tx_memcpy\tscratch_B_per_tri\tmean_deg\tp99_deg\tmax_deg\tmikk_max_abs\tsign_mismatches\n";
    for (const Row& r : g_rows)
        f << r.mesh << "\t" << r.triangles << "\t" << r.method << "\t" << r.runtime << "\t" << r.ns_per_tri << "\t" << r.x_memcpy << "\t"
          << r.scratch << "\t" << r.acc.mean << "\t" << r.acc.p99 << "\t" << r.acc.max << "\t" << r.acc.mikk_max_abs << "\t" << r.acc.sign_mismatches << "\n";
}

}  // namespace

// Collects every repetition's time per benchmark; the row gets the median.
struct Capture : benchmark::ConsoleReporter {
    std::map<std::string, std::size_t> slot;
    std::map<std::size_t, std::vector<double>> ms;
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& run : runs) {
            if (run.run_type != Run::RT_Iteration) continue;
            auto it = slot.find(run.run_name.function_name);
            if (it != slot.end()) ms[it->second].push_back(run.GetAdjustedRealTime());
        }
        ConsoleReporter::ReportRuns(runs);
    }
    void finish() {
        for (auto& [index, t] : ms) {
            std::sort(t.begin(), t.end());
            g_rows[index].ns_per_tri = t[t.size() / 2] * 1e6 / double(g_rows[index].triangles);  // ms -> ns per triangle
        }
    }
};

int main(int argc, char** argv) {
    std::string dump_dir, results, peers;
    bool quick = false;
    std::vector<char*> rest{argv[0]};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--dump" && i + 1 < argc) dump_dir = argv[++i];
        else if (a == "--results" && i + 1 < argc) results = argv[++i];
        else if (a == "--peers" && i + 1 < argc) peers = argv[++i];
        else if (a == "--quick") quick = true;
        else rest.push_back(argv[i]);
    }
    build_meshes(quick);
    if (!dump_dir.empty()) {
        dump(dump_dir);
        return 0;
    }
    const std::vector<Method> methods = {
        {"flat", {tspace::Method::flat, tspace::Weighting::automatic}},
        {"fast (area)", {tspace::Method::fast, tspace::Weighting::area}},
        {"fast (none)", {tspace::Method::fast, tspace::Weighting::none}},
        {"fast (angle)", {tspace::Method::fast, tspace::Weighting::angle}},
        {"fast (angle x area)", {tspace::Method::fast, tspace::Weighting::angle_area}},
        {"quality (angle)", {tspace::Method::quality, tspace::Weighting::angle}},
        {"quality (area)", {tspace::Method::quality, tspace::Weighting::area}},
        {"quality (none)", {tspace::Method::quality, tspace::Weighting::none}},
        {"mikktspace", {tspace::Method::mikktspace, tspace::Weighting::automatic}},
    };
    Capture capture;
    const int reps = quick ? 1 : 3;
    for (NamedMesh& nm : g_meshes) {
        const std::size_t tris = nm.mesh.indices.size() / 3;
        for (const Method& method : methods) {
            Row row{nm.name, "tspace " + method.name, "C++ (g++ -O3), in process", tris, 0, 0, -1, {}};
            tspace::Workspace ws;
            std::vector<glm::vec4> tangents(tspace::output_capacity(method.options.method, nm.mesh.view()));
            std::vector<std::uint32_t> indices(nm.mesh.corner_count());
            row.acc = score(nm, run_tspace(nm.mesh, method.options, ws, tangents, indices));
            row.scratch = double(ws.bytes()) / double(tris);
            g_rows.push_back(row);
            const std::string bench = nm.name + " / " + row.method;
            capture.slot[bench] = g_rows.size() - 1;
            const tspace::Options options = method.options;
            const test::Mesh* mesh = &nm.mesh;
            benchmark::RegisterBenchmark(bench.c_str(), [mesh, options](benchmark::State& state) {
                tspace::Workspace w;
                std::vector<glm::vec4> t(tspace::output_capacity(options.method, mesh->view()));
                std::vector<std::uint32_t> idx(mesh->corner_count());
                std::vector<glm::vec4> corners(mesh->corner_count());
                const tspace::MeshInput in = mesh->view();
                tspace::TangentOutput out;
                out.tangents = &t[0].x;
                out.capacity = t.size();
                out.indices = idx.data();
                generate(in, options, out, corners.data(), w);  // warm: the workspace has its size, its pages are mapped
                for (auto _ : state) {
                    const tspace::Report r = generate(in, options, out, corners.data(), w);
                    benchmark::DoNotOptimize(r);
                }
            })->Unit(benchmark::kMillisecond)->Repetitions(reps)->ReportAggregatesOnly(false);
        }
#ifdef TSPACE_HAVE_ASSIMP
        {
            const std::string obj = as_obj(nm.mesh);
            Row row{nm.name, "Assimp CalcTangentSpace", "C++ (Debian libassimp 5.2.5), in process", tris, 0, 0, -1, {}};
            Assimp::Importer importer;
            const aiScene* scene = importer.ReadFileFromMemory(obj.data(), obj.size(), 0, "obj");
            if (scene && importer.ApplyPostProcessing(aiProcess_CalcTangentSpace)) {
                const std::vector<glm::vec4> c = assimp_corners(importer.GetScene(), nm.mesh.corner_count());
                if (!c.empty()) row.acc = score(nm, c);
            }
            g_rows.push_back(row);
            const std::string bench = nm.name + " / " + row.method;
            capture.slot[bench] = g_rows.size() - 1;
            benchmark::RegisterBenchmark(bench.c_str(), [obj](benchmark::State& state) {
                for (auto _ : state) {
                    state.PauseTiming();
                    Assimp::Importer imp;
                    imp.ReadFileFromMemory(obj.data(), obj.size(), 0, "obj");
                    state.ResumeTiming();
                    benchmark::DoNotOptimize(imp.ApplyPostProcessing(aiProcess_CalcTangentSpace));
                }
            })->Unit(benchmark::kMillisecond)->Repetitions(reps)->Iterations(1);
        }
#endif
        {   // A memcpy of the same bytes, in the same run: the physical floor.
            Row row{nm.name, "memcpy of the input and output bytes", "C++, in process", tris, 0, 0, 0, {}};
            row.acc.mean = row.acc.p99 = row.acc.max = -1;
            row.acc.mikk_max_abs = -1;
            g_rows.push_back(row);
            const std::string bench = nm.name + " / memcpy";
            capture.slot[bench] = g_rows.size() - 1;
            const std::size_t n = io_bytes(nm.mesh);
            benchmark::RegisterBenchmark(bench.c_str(), [n](benchmark::State& state) {
                std::vector<char> a(n, 1), b(n);
                for (auto _ : state) {
                    std::memcpy(b.data(), a.data(), n);
                    benchmark::DoNotOptimize(b.data());
                    benchmark::ClobberMemory();
                }
            })->Unit(benchmark::kMillisecond)->Repetitions(reps);
        }
        if (!peers.empty()) {
            // JavaScript peers, timed by tools/oracle/peers.mjs: PEERS/meshI.NAME.bin (per-corner vec4) and
            // PEERS/meshI.NAME.txt ("ns_per_tri runtime").
            const std::size_t index = std::size_t(&nm - g_meshes.data());
            for (const char* peer : {"mikktspace-wasm", "meshopt", "meshopt-compatible", "three"}) {
                const std::string base = peers + "/mesh" + std::to_string(index) + "." + peer;
                std::ifstream info(base + ".txt");
                double ns = 0;
                std::string runtime;
                if (!(info >> ns) || !std::getline(info >> std::ws, runtime)) continue;
                const std::vector<glm::vec4> c = read_peer(base + ".bin", nm.mesh.corner_count());
                if (c.empty()) continue;
                Row row{nm.name, std::string("npm ") + peer, runtime, tris, ns, 0, -1, score(nm, c)};
                g_rows.push_back(row);
            }
        }
    }
    int bargc = int(rest.size());
    benchmark::Initialize(&bargc, rest.data());
    benchmark::RunSpecifiedBenchmarks(&capture);
    capture.finish();
    // Every time as a multiple of the memcpy measured in the same run on the same mesh.
    std::map<std::string, double> floor;
    for (const Row& r : g_rows)
        if (r.method.rfind("memcpy", 0) == 0) floor[r.mesh] = r.ns_per_tri;
    for (Row& r : g_rows)
        if (floor[r.mesh] > 0) r.x_memcpy = r.ns_per_tri / floor[r.mesh];
    if (!results.empty()) write_results(results);
    return 0;
}
