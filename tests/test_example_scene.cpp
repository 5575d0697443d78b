// The example's scenes declare their effects and nothing else runs: no tangents and no tangent input without
// a normal map, no specular term in the shader or the CPU reference when specular is off; the lab's three
// lighting methods give the same CPU image; naive mapping on the rotated plane is visibly wrong.
#include "support.hpp"

#include "frames.hpp"
#include "reference_renderer.hpp"
#include "scene.hpp"
#include "shaders.hpp"

#include <glm/gtc/matrix_transform.hpp>

using example::Features;
using example::Lighting;

using test::lit_pixels;
using test::max_channel_difference;

TEST_CASE("scene files: objects with their material and effects, errors name the line") {
    const example::SceneResult r = example::parse_scene(
        "# the lab's plane\nobject plane\nnormal_map brick\nspecular off\nrotation on\nlighting tangent_vertex\n\nobject data/spot.obj\n");
    REQUIRE(r.ok);
    REQUIRE(r.scene.objects.size() == 2);
    const example::SceneObject& p = r.scene.objects[0];
    CHECK(p.mesh == "plane");
    CHECK(p.normal_map);
    CHECK_FALSE(p.specular);
    CHECK(p.rotation);
    CHECK(p.lighting == Lighting::tangent_vertex);
    CHECK_FALSE(r.scene.objects[1].normal_map);  // defaults: no normal map, specular on, no rotation
    CHECK(r.scene.objects[1].specular);
    CHECK(example::parse_scene("object plane\nspecular maybe\n", "s.txt").error == "s.txt:2: specular: 'on' or 'off', not 'maybe'");
    CHECK(example::parse_scene("normal_map brick\n", "s.txt").error == "s.txt:1: 'normal_map' before the first 'object'");
    CHECK(example::parse_scene("object plane\nglow on\n", "s.txt").error == "s.txt:2: unknown key 'glow'");
    CHECK(example::parse_scene("object plane\nlighting\n", "s.txt").error == "s.txt:2: 'lighting' needs a value");
    CHECK(example::parse_scene("# empty\n", "s.txt").error == "s.txt:0: no objects");
}

TEST_CASE("the bundled scene files parse and their meshes load") {
    for (const char* name : {"lab_plane.txt", "lab_plane_matte.txt", "spot_plain.txt", "spot_brick.txt"}) {
        CAPTURE(name);
        const std::string path = std::string(TSPACE_SOURCE_DIR "/examples/scenes/") + name;
        const example::SceneResult r = example::load_scene_file(path);
        CAPTURE(r.error);
        REQUIRE(r.ok);
        example::PreparedScene scene;
        std::string error;
        REQUIRE(example::prepare_scene(r.scene, example::folder_of(path), scene, error));
        const example::PreparedMesh& m = scene.objects.at(0).mesh;
        const bool mapped = r.scene.objects[0].normal_map;
        CHECK(scene.stats.tangent_generations == (mapped ? 1u : 0u));
        CHECK(m.tangents.size() == (mapped ? m.positions.size() : 0u));
        CHECK(m.uvs.size() == (mapped ? m.positions.size() : 0u));
        CHECK((scene.map() != nullptr) == mapped);
        CHECK(m.normals.size() == m.positions.size());
        float radius = 0;  // OBJ meshes are fitted to the unit sphere around their box centre
        for (const glm::vec3& p : m.positions) radius = std::max(radius, glm::length(p));
        CHECK(radius == doctest::Approx(r.scene.objects[0].mesh == "plane" ? std::sqrt(2.0f) : 1.0f).epsilon(1e-5));
        for (const glm::vec4& t : m.tangents) {
            CHECK(std::abs(glm::length(glm::vec3(t)) - 1.0f) < 1e-5f);
            CHECK(std::abs(t.w) == 1.0f);
        }
    }
    CHECK(example::load_scene_file("/no/such/scene.txt").error == "/no/such/scene.txt: cannot open the scene file");
}

TEST_CASE("prepare_mesh duplicates positions, normals and uvs through tspace's remap where a mirror seam splits") {
    // Two quads sharing the edge x = 1, the right one mirrored in u: vertices 1 and 4 are split.
    const std::vector<glm::vec3> positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
    const std::vector<glm::vec2> uvs = {{0, 0}, {1, 0}, {0, 0}, {0, 1}, {1, 1}, {0, 1}};
    const std::vector<std::uint32_t> indices = {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4};
    example::PrepareStats stats;
    const Features f{true, true, false, Lighting::world_normal};
    const example::PreparedMesh m = example::prepare_mesh(positions, std::vector<glm::vec3>(6, glm::vec3(0, 0, 1)), uvs, indices, f, stats);
    REQUIRE(m.positions.size() == 8);
    REQUIRE(m.indices.size() == indices.size());
    for (std::size_t c = 0; c < indices.size(); ++c) {
        CHECK(m.positions[m.indices[c]] == positions[indices[c]]);
        CHECK(m.uvs[m.indices[c]] == uvs[indices[c]]);
        CHECK(m.normals[m.indices[c]] == glm::vec3(0, 0, 1));
        CHECK(m.tangents[m.indices[c]] == (c < 6 ? glm::vec4(1, 0, 0, 1) : glm::vec4(-1, 0, 0, -1)));
    }
}

TEST_CASE("the window's keys change the declared effects: N the normal map, M the lab's methods in turn") {
    example::Scene scene = example::parse_scene("object plane\nnormal_map brick\nlighting world_normal\n").scene;
    example::apply_key(scene, example::SceneKey::next_lighting);
    CHECK(scene.objects[0].lighting == Lighting::tbn_in_fragment);
    example::apply_key(scene, example::SceneKey::next_lighting);
    CHECK(scene.objects[0].lighting == Lighting::tangent_vertex);
    example::apply_key(scene, example::SceneKey::next_lighting);
    CHECK(scene.objects[0].lighting == Lighting::naive);
    example::apply_key(scene, example::SceneKey::next_lighting);
    CHECK(scene.objects[0].lighting == Lighting::world_normal);
    // Normal map off: preparing the scene again computes no tangents and builds no brick map.
    example::apply_key(scene, example::SceneKey::toggle_normal_map);
    CHECK_FALSE(scene.objects[0].normal_map);
    example::PreparedScene prepared;
    std::string error;
    REQUIRE(example::prepare_scene(scene, "", prepared, error));
    CHECK(prepared.stats.tangent_generations == 0);
    CHECK(prepared.map() == nullptr);
    example::apply_key(scene, example::SceneKey::toggle_normal_map);
    REQUIRE(example::prepare_scene(scene, "", prepared, error));
    CHECK(prepared.stats.tangent_generations == 1);
    CHECK(prepared.map() != nullptr);
}

TEST_CASE("no normal map: no tangents computed, no UV or tangent stream, and the shaders have no tangent input") {
    const Features f{false, true, false, Lighting::world_normal};
    example::PrepareStats stats;
    const example::PreparedMesh m = example::prepare_plane(f, stats);
    CHECK(stats.tangent_generations == 0);
    CHECK(m.tangents.empty());
    CHECK(m.uvs.empty());
    const std::string vs = example::vertex_shader(f), fs = example::fragment_shader(f);
    CHECK(vs.find("aTangent") == std::string::npos);
    CHECK(vs.find("aUV") == std::string::npos);
    CHECK(fs.find("uNormalMap") == std::string::npos);
    CHECK(fs.find("vTangent") == std::string::npos);

    // With a normal map: one tangent generation, the lab's T = (1,0,0) w = +1, and the tangent input appears.
    const Features g{true, true, false, Lighting::world_normal};
    const example::PreparedMesh n = example::prepare_plane(g, stats);
    CHECK(stats.tangent_generations == 1);
    REQUIRE(n.tangents.size() == 4);
    for (const glm::vec4& t : n.tangents) CHECK(t == glm::vec4(1, 0, 0, 1));
    CHECK(example::vertex_shader(g).find("layout(location = 3) in vec4 aTangent;") != std::string::npos);
    // The naive variant maps without TBN: it needs no tangents either.
    const Features naive{true, true, false, Lighting::naive};
    example::prepare_plane(naive, stats);
    CHECK(stats.tangent_generations == 1);
    CHECK(example::vertex_shader(naive).find("aTangent") == std::string::npos);
}

TEST_CASE("specular off removes the term from the shader and from the CPU reference") {
    const example::NormalMap map = example::brick_normal_map(64);
    for (Lighting lighting : {Lighting::world_normal, Lighting::tbn_in_fragment, Lighting::tangent_vertex}) {
        const Features on{true, true, false, lighting}, off{true, false, false, lighting};
        CHECK(example::fragment_shader(on).find("pow(") != std::string::npos);
        CHECK(example::fragment_shader(off).find("pow(") == std::string::npos);
        CHECK(example::fragment_shader(off).find("SPECULAR") == std::string::npos);
        // The eye position serves only the highlight: without specular no shader declares or computes it.
        for (const std::string& src : {example::vertex_shader(off), example::fragment_shader(off)}) {
            CHECK(src.find("ViewPos") == std::string::npos);
            CHECK(src.find("vec3 v =") == std::string::npos);
        }
        CHECK(example::fragment_shader(on).find("vec3 v =") != std::string::npos);
        // Method 3 lights with tangent-space positions only: no world position or normal reaches its fragments.
        CHECK((example::fragment_shader(on).find("in vec3 vNormal") == std::string::npos) == (lighting == Lighting::tangent_vertex));
        CHECK((example::vertex_shader(on).find("out vec3 vFragPos") == std::string::npos) == (lighting == Lighting::tangent_vertex));
        example::PrepareStats stats;
        const example::PreparedMesh m = example::prepare_plane(on, stats);
        example::View view;
        view.view_proj = example::default_view_proj(96, 72);
        view.view_pos = glm::vec3(0.3f, 0.2f, 3.0f);
        const example::Frame a = example::render_cpu(m, on, &map, view, 96, 72), b = example::render_cpu(m, off, &map, view, 96, 72);
        std::size_t brighter = 0, darker = 0;
        for (std::size_t i = 0; i < a.rgb.size(); ++i) {
            brighter += a.rgb[i] > b.rgb[i];
            darker += a.rgb[i] < b.rgb[i];
        }
        CHECK(brighter > 100);  // the highlight is gone ...
        CHECK(darker == 0);     // ... and nothing else changed but what specular adds
        // Term by term: with specular off the CPU shade is ambient + diffuse exactly.
        const glm::vec3 frag(0.1f, 0.2f, 0.0f), n(0, 0, 1), T(1, 0, 0), B(0, 1, 0);
        const glm::vec3 texel = map.sample({0.3f, 0.4f});
        const glm::vec3 l = glm::normalize(view.light_pos - frag);
        const glm::vec3 expect = 0.1f * view.albedo + std::max(glm::dot(texel, l), 0.0f) * 0.8f * view.albedo;
        CHECK(glm::length(example::shade(off, &map, view, frag, n, {0.3f, 0.4f}, T, B) - expect) < 1e-5f);
    }
}

TEST_CASE("the lab's three lighting methods give the same CPU image within 1/255, unrotated and rotated") {
    const example::NormalMap map = example::brick_normal_map(64);
    for (float angle : {0.0f, 35.0f, -60.0f}) {
        CAPTURE(angle);
        example::View view;
        view.model = glm::rotate(glm::mat4(1.0f), glm::radians(angle), glm::normalize(glm::vec3(1.0f, 0.4f, 0.0f)));
        view.view_proj = example::default_view_proj(120, 90);
        example::PrepareStats stats;
        std::vector<example::Frame> frames;
        for (Lighting lighting : {Lighting::world_normal, Lighting::tbn_in_fragment, Lighting::tangent_vertex}) {
            const Features f{true, true, true, lighting};
            frames.push_back(example::render_cpu(example::prepare_plane(f, stats), f, &map, view, 120, 90));
        }
        CHECK(lit_pixels(frames[0]) > 2000);
        CHECK(max_channel_difference(frames[0], frames[1]) <= 1);
        CHECK(max_channel_difference(frames[0], frames[2]) <= 1);
    }
}

TEST_CASE("naive mapping on the plane rotated -89 deg about X is wrong, TBN matches the unrotated plane under the co-rotated light") {
    const example::NormalMap map = example::brick_normal_map(64);
    const glm::mat4 R = glm::rotate(glm::mat4(1.0f), glm::radians(-89.0f), glm::vec3(1, 0, 0));
    const glm::mat3 R3(R);
    example::View flat, rotated;
    rotated.model = R;
    rotated.light_pos = R3 * flat.light_pos;
    rotated.view_pos = R3 * flat.view_pos;
    example::PrepareStats stats;
    const Features tbn{true, true, true, Lighting::world_normal}, naive{true, true, true, Lighting::naive};
    const example::PreparedMesh plane = example::prepare_plane(tbn, stats);
    double worst_tbn = 0, worst_naive = 0;
    for (float u = 0.05f; u < 1.0f; u += 0.1f)
        for (float v = 0.05f; v < 1.0f; v += 0.1f) {
            // The same surface point, shaded before and after the rotation (lights and eye rotated with it).
            const glm::vec3 p(2 * u - 1, 2 * v - 1, 0.0f);
            const glm::vec3 ref = example::shade(tbn, &map, flat, p, {0, 0, 1}, {u, v}, glm::vec3(plane.tangents[0]), {0, 1, 0});
            const glm::vec3 rn = R3 * glm::vec3(0, 0, 1), rt = R3 * glm::vec3(plane.tangents[0]), rb = glm::cross(rn, rt);
            const glm::vec3 got = example::shade(tbn, &map, rotated, R3 * p, rn, {u, v}, rt, rb);
            const glm::vec3 bad = example::shade(naive, &map, rotated, R3 * p, rn, {u, v}, rt, rb);
            worst_tbn = std::max(worst_tbn, double(glm::length(got - ref)));
            worst_naive = std::max(worst_naive, double(glm::length(bad - ref)));
        }
    CHECK(worst_tbn < 1e-4);
    CHECK(worst_naive > 0.1);
}
