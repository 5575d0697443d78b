// Speed of the CLI's own work around the tangents on a 1M-triangle OBJ (the 1000 x 500 torus of bench_tangents,
// written as a 100 MB OBJ in memory): loading it (load_obj: the pre-scan, tinyobjloader, the unique-vertex
// table) beside tinyobjloader's parse alone, which load_obj cannot go below; the pre-scan alone; and writing the
// `tangents` text lines, beside fprintf's "%.9g" that wrote them until session 27.
//   build-bench/bench/tspace_bench_obj
// Counters: ns_per_tri, and x_tinyobjloader (load_obj over tinyobjloader's parse in this run) where it applies.
#define DOCTEST_CONFIG_DISABLE
#include "../tests/support.hpp"

#include <tspace/obj.hpp>
#include <tspace/output_file.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace {

const test::Mesh& mesh() {
    static const test::Mesh m = test::torus(1000, 500, 0.0);
    return m;
}

std::size_t triangles() { return mesh().indices.size() / 3; }

// The torus as an OBJ: v, vt and vn per vertex (9 significant digits, as exporters write), f per triangle.
const std::string& obj_text() {
    static const std::string text = [] {
        const test::Mesh& m = mesh();
        std::string s;
        char line[160];
        for (const glm::vec3& p : m.positions) s.append(line, std::size_t(std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", p.x, p.y, p.z)));
        for (const glm::vec2& t : m.uvs) s.append(line, std::size_t(std::snprintf(line, sizeof line, "vt %.9g %.9g\n", t.x, t.y)));
        for (const glm::vec3& n : m.normals) s.append(line, std::size_t(std::snprintf(line, sizeof line, "vn %.9g %.9g %.9g\n", n.x, n.y, n.z)));
        for (std::size_t c = 0; c < m.indices.size(); c += 3) {
            const std::uint32_t a = m.indices[c] + 1, b = m.indices[c + 1] + 1, d = m.indices[c + 2] + 1;
            s.append(line, std::size_t(std::snprintf(line, sizeof line, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", a, a, a, b, b, b, d, d, d)));
        }
        return s;
    }();
    return text;
}

double g_tinyobj_ns = 0;  // tinyobjloader's parse in this process (BM_tinyobjloader_parse runs first)

double set_ns_per_tri(benchmark::State& state, std::chrono::steady_clock::time_point start) {
    const std::chrono::duration<double, std::nano> elapsed = std::chrono::steady_clock::now() - start;
    const double ns = elapsed.count() / double(state.iterations()) / double(triangles());
    state.counters["ns_per_tri"] = ns;
    return ns;
}

void BM_tinyobjloader_parse(benchmark::State& state) {
    const std::string& text = obj_text();
    const auto start = std::chrono::steady_clock::now();
    for (auto _ : state) {
        std::istringstream in(text);
        tinyobj::attrib_t attrib;
        std::vector<tinyobj::shape_t> shapes;
        std::vector<tinyobj::material_t> materials;
        std::string warn, err;
        benchmark::DoNotOptimize(tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, nullptr, true));
    }
    g_tinyobj_ns = set_ns_per_tri(state, start);
}

void BM_scan(benchmark::State& state) {
    const std::string& text = obj_text();
    const auto start = std::chrono::steady_clock::now();
    for (auto _ : state) {
        const tspace::detail::ObjScan scan = tspace::detail::scan_obj("torus.obj", text, true);
        benchmark::DoNotOptimize(scan.face_lines.data());
    }
    const double ns = set_ns_per_tri(state, start);
    if (g_tinyobj_ns > 0) state.counters["x_tinyobjloader"] = ns / g_tinyobj_ns;
}

void BM_load_obj(benchmark::State& state) {
    const std::string& text = obj_text();
    const auto start = std::chrono::steady_clock::now();
    for (auto _ : state) {
        std::istringstream in(text);
        const tspace::ObjResult r = tspace::load_obj(in, "torus.obj");
        if (!r.ok) state.SkipWithError(r.error.c_str());
        benchmark::DoNotOptimize(r.mesh.indices.data());
    }
    const double ns = set_ns_per_tri(state, start);
    if (g_tinyobj_ns > 0) state.counters["x_tinyobjloader"] = ns / g_tinyobj_ns;
}

// The 3M corner lines of the torus's frames (the same few values are no easier for either formatter than any).
std::vector<glm::vec4> corner_frames() {
    const test::Mesh& m = mesh();
    std::vector<glm::vec4> frames(m.indices.size());
    for (std::size_t c = 0; c < frames.size(); ++c) {
        const glm::vec3 n = m.normals[m.indices[c]];
        frames[c] = glm::vec4(glm::normalize(glm::vec3(-n.y, n.x, 0.0f) + glm::vec3(1e-3f)), 1.0f);
    }
    return frames;
}

// The lines of every corner frame, each written by `line` (at p; returns the end) into one buffer.
template <class Line>
void text_lines(benchmark::State& state, Line line) {
    const std::vector<glm::vec4> frames = corner_frames();
    std::vector<char> out(frames.size() * tspace::kTangentLineChars + 1);
    const auto start = std::chrono::steady_clock::now();
    for (auto _ : state) {
        char* p = out.data();
        for (const glm::vec4& t : frames) p = line(p, t);
        benchmark::DoNotOptimize(p);
    }
    set_ns_per_tri(state, start);
}

void BM_text_lines_to_chars(benchmark::State& state) {
    text_lines(state, [](char* p, const glm::vec4& t) { return tspace::append_tangent_line(p, t.x, t.y, t.z, t.w); });
}

void BM_text_lines_snprintf(benchmark::State& state) {
    text_lines(state, [](char* p, const glm::vec4& t) {
        return p + std::snprintf(p, tspace::kTangentLineChars + 1, "%.9g %.9g %.9g %.9g\n", t.x, t.y, t.z, t.w);
    });
}

}  // namespace

BENCHMARK(BM_tinyobjloader_parse)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_scan)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_load_obj)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_text_lines_to_chars)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_text_lines_snprintf)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
