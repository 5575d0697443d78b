// Real GL frames of the example (Mesa llvmpipe through EGL surfaceless) against the CPU reference: the same
// scene at the same time agrees; the lab's three lighting methods agree on the GPU too; naive mapping on the
// plane turned -89 deg about X is visibly wrong while TBN lighting matches the unrotated plane; a scene
// uploads only the streams it reads; the normal_map_plane executable's headless screenshots and errors.
#include <doctest/doctest.h>

#include "frames.hpp"
#include "gl_renderer.hpp"
#include "reference_renderer.hpp"
#include "run_process.hpp"

#include <stb_image.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

using example::Features;
using example::Lighting;
using test::lit_pixels;
using test::max_channel_difference;
using test::mean_channel_difference;
using test::psnr;

namespace {

const std::string kScenes = TSPACE_SOURCE_DIR "/examples/scenes/";

example::PreparedScene load(const std::string& scene_file) {
    const example::SceneResult parsed = example::load_scene_file(kScenes + scene_file);
    REQUIRE_MESSAGE(parsed.ok, parsed.error);
    example::PreparedScene scene;
    std::string error;
    REQUIRE_MESSAGE(example::prepare_scene(parsed.scene, example::folder_of(kScenes + scene_file), scene, error), error);
    return scene;
}

example::Frame gl_frame(const example::PreparedScene& scene, float seconds, int width, int height) {
    example::HeadlessGl gl(width, height);
    REQUIRE_MESSAGE(gl.error().empty(), gl.error());
    std::string error;
    const example::GlScene gpu(scene, error);
    REQUIRE_MESSAGE(error.empty(), error);
    gpu.draw(seconds, width, height);
    return example::read_frame(width, height);
}

// One plane with the given features drawn on the GPU under an explicit view.
example::Frame gl_plane(const Features& f, const example::View& view, int width, int height) {
    example::PreparedScene scene;
    example::SceneObject o;
    o.normal_map = f.normal_map;
    o.specular = f.specular;
    o.lighting = f.lighting;
    scene.objects.push_back({o, example::prepare_plane(f, scene.stats)});
    scene.normal_map = example::brick_normal_map();
    example::HeadlessGl gl(width, height);
    REQUIRE_MESSAGE(gl.error().empty(), gl.error());
    std::string error;
    const example::GlScene gpu(scene, error);
    REQUIRE_MESSAGE(error.empty(), error);
    example::begin_frame(width, height);
    gpu.object(0).draw(view, gpu.texture());
    return example::read_frame(width, height);
}

example::Frame read_png(const std::string& path) {
    example::Frame f;
    int channels = 0;
    stbi_uc* data = stbi_load(path.c_str(), &f.width, &f.height, &channels, 3);
    REQUIRE_MESSAGE(data != nullptr, path);
    f.rgb.assign(data, data + std::size_t(f.width) * std::size_t(f.height) * 3);
    stbi_image_free(data);
    return f;
}

}  // namespace

// The bound: the rasterisers agree on coverage except where a pixel centre lies on an edge (GL's top-left
// rule vs the reference's inclusive test), and llvmpipe filters the texture with 8-bit weights while the
// reference uses float, which moves a brick edge's shade by a few levels. Those are edge pixels: 99.5 % of
// the channels must match to +-2 levels, and the frame to 40 dB PSNR (the issue asks 35; measured here
// 53-62 dB on the normal-mapped scenes, 97 dB without a normal map).
TEST_CASE("GL frame and CPU frame of the same scene at the same time agree (PSNR >= 40 dB)") {
    struct Case {
        const char* scene;
        float seconds;
    };
    for (const Case c : {Case{"lab_plane.txt", 0.0f}, Case{"lab_plane.txt", 7.5f}, Case{"lab_plane.txt", 31.0f},
                         Case{"lab_plane_matte.txt", 7.5f}, Case{"spot_brick.txt", 4.0f}, Case{"spot_plain.txt", 4.0f}}) {
        CAPTURE(c.scene);
        CAPTURE(c.seconds);
        const example::PreparedScene scene = load(c.scene);
        const example::Frame gpu = gl_frame(scene, c.seconds, 256, 192), cpu = example::render_scene_cpu(scene, c.seconds, 256, 192);
        CHECK(lit_pixels(cpu) > 5000);  // the object fills a good part of the frame: black == black proves nothing
        const double p = psnr(gpu, cpu);
        CAPTURE(p);
        CHECK(p >= 40.0);
        std::size_t within = 0;
        for (std::size_t i = 0; i < gpu.rgb.size(); ++i) within += std::abs(int(gpu.rgb[i]) - int(cpu.rgb[i])) <= 2;
        CHECK(double(within) >= 0.995 * double(gpu.rgb.size()));
    }
}

TEST_CASE("GL: the lab's three lighting methods give the same image within 1/255, unrotated and rotated") {
    for (float angle : {0.0f, 35.0f, -60.0f}) {
        CAPTURE(angle);
        example::View view;
        view.model = glm::rotate(glm::mat4(1.0f), glm::radians(angle), glm::normalize(glm::vec3(1.0f, 0.4f, 0.0f)));
        view.view_proj = example::default_view_proj(160, 120);
        const example::Frame m1 = gl_plane({true, true, true, Lighting::world_normal}, view, 160, 120);
        const example::Frame m2 = gl_plane({true, true, true, Lighting::tbn_in_fragment}, view, 160, 120);
        const example::Frame m3 = gl_plane({true, true, true, Lighting::tangent_vertex}, view, 160, 120);
        CHECK(lit_pixels(m1) > 3000);
        CHECK(max_channel_difference(m1, m2) <= 1);
        CHECK(max_channel_difference(m1, m3) <= 1);
    }
}

TEST_CASE("GL: naive mapping on the plane rotated -89 deg about X is wrong, TBN matches the unrotated plane") {
    // Rotating the plane, the light and the camera together changes nothing a correct shader can see.
    const glm::mat4 R = glm::rotate(glm::mat4(1.0f), glm::radians(-89.0f), glm::vec3(1, 0, 0));
    const glm::mat3 R3(R);
    example::View flat, rotated;
    flat.view_proj = example::default_view_proj(160, 120);
    rotated.model = R;
    rotated.light_pos = R3 * flat.light_pos;
    rotated.view_pos = R3 * flat.view_pos;
    rotated.view_proj = glm::perspective(glm::radians(45.0f), 160.0f / 120.0f, 0.1f, 10.0f) *
                        glm::lookAt(rotated.view_pos, glm::vec3(0), R3 * glm::vec3(0, 1, 0));
    for (Lighting method : {Lighting::world_normal, Lighting::tbn_in_fragment, Lighting::tangent_vertex}) {
        CAPTURE(int(method));
        const Features tbn{true, true, true, method};
        const example::Frame reference = gl_plane(tbn, flat, 160, 120), turned = gl_plane(tbn, rotated, 160, 120);
        CHECK(lit_pixels(reference) > 3000);
        CHECK(mean_channel_difference(reference, turned) < 0.05);  // only pixels on the triangles' edges may flip
        CHECK(max_channel_difference(reference, turned) <= 2);
    }
    const Features naive{true, true, true, Lighting::naive};
    const example::Frame reference = gl_plane(naive, flat, 160, 120), turned = gl_plane(naive, rotated, 160, 120);
    CHECK(mean_channel_difference(reference, turned) > 10.0);  // levels of 255, averaged over the whole frame
}

TEST_CASE("GL: a scene uploads only the streams its shaders read, the brick texture only with a normal map") {
    example::HeadlessGl gl(0, 0);
    REQUIRE_MESSAGE(gl.error().empty(), gl.error());
    struct Case {
        const char* scene;
        std::size_t streams, tangent_generations;
        bool texture;
    };
    for (const Case c : {Case{"spot_plain.txt", 2, 0, false}, Case{"spot_brick.txt", 4, 1, true}, Case{"lab_plane.txt", 4, 1, true}}) {
        CAPTURE(c.scene);
        const example::PreparedScene scene = load(c.scene);
        CHECK(scene.stats.tangent_generations == c.tangent_generations);
        std::string error;
        const example::GlScene gpu(scene, error);
        REQUIRE(error.empty());
        CHECK(gpu.object(0).stream_count() == c.streams);  // positions, normals (+ uv, tangents)
        CHECK((gpu.texture() != 0) == c.texture);
    }
    // The naive variant samples the map but has no TBN: uv, no tangents.
    example::Scene naive;
    naive.objects.push_back({"plane", true, true, false, Lighting::naive});
    example::PreparedScene prepared;
    std::string error;
    REQUIRE(example::prepare_scene(naive, "", prepared, error));
    CHECK(prepared.stats.tangent_generations == 0);
    const example::GlScene gpu(prepared, error);
    CHECK(gpu.object(0).stream_count() == 3);
}

TEST_CASE("normal_map_plane --headless: the screenshot is the GL frame, --renderer cpu the CPU reference") {
    test::TempDir dir;
    const std::string gl_png = dir / "gl.png", cpu_png = dir / "cpu.png";
    const std::string scene = "--scene '" + kScenes + "spot_brick.txt' --size 200x150 --time 3.5";
    test::Run r = test::run_process(dir, NORMAL_MAP_PLANE, "--headless " + scene + " --screenshot '" + gl_png + "'");
    CAPTURE(r.err);
    REQUIRE(r.exit_code == 0);
    r = test::run_process(dir, NORMAL_MAP_PLANE, "--headless --renderer cpu " + scene + " --screenshot '" + cpu_png + "'");
    REQUIRE(r.exit_code == 0);
    const example::PreparedScene prepared = load("spot_brick.txt");
    const example::Frame gl = read_png(gl_png), cpu = read_png(cpu_png);
    CHECK(gl.width == 200);
    CHECK(gl.height == 150);
    CHECK(gl.rgb == gl_frame(prepared, 3.5f, 200, 150).rgb);
    CHECK(cpu.rgb == example::render_scene_cpu(prepared, 3.5f, 200, 150).rgb);
    CHECK(psnr(gl, cpu) >= 35.0);
    // The default scene is the lab's plane.
    r = test::run_process(dir, NORMAL_MAP_PLANE, "--headless --size 64x48 --screenshot '" + (dir / "default.png") + "'");
    REQUIRE(r.exit_code == 0);
    CHECK(read_png(dir / "default.png").rgb == gl_frame(load("lab_plane.txt"), 0.0f, 64, 48).rgb);
}

TEST_CASE("normal_map_plane: bad arguments, scenes and meshes fail with what and where, and leave no file") {
    test::TempDir dir;
    const std::string out = dir / "out.png";
    const std::string bad_scene = dir.file("bad.txt", "object plane\nnormal_map bricks\n");
    const std::string bad_mesh = dir.file("mesh.txt", "object broken.obj\nnormal_map brick\n");
    dir.file("broken.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 9/1\n");
    struct Case {
        std::string args;
        int exit_code;
        std::string message;
    };
    for (const Case& c : std::vector<Case>{
             {"--headless --size 0x10 --screenshot '" + out + "'", 2, "--size: '0x10' is not WxH with 1..8192 each"},
             {"--headless --size 64x --screenshot '" + out + "'", 2, "--size: '64x' is not WxH"},
             {"--headless --time soon --screenshot '" + out + "'", 2, "--time: 'soon' is not a number of seconds"},
             {"--headless", 2, "--headless needs --screenshot OUT.png"},
             {"--screenshot '" + out + "'", 2, "--screenshot needs --headless or --frames"},
             {"--headless --frames 3 --screenshot '" + out + "'", 2, "--frames is for the window"},
             {"--frames 0", 2, "--frames: '0' is not a count of 1..1000000"},
             {"--headless --renderer vulkan --screenshot '" + out + "'", 2, "--renderer: gl or cpu"},
             {"--headless --glow --screenshot '" + out + "'", 2, "unknown argument '--glow'"},
             {"--headless --screenshot '" + (dir / "out.jpg") + "'", 2, "--screenshot: '" + (dir / "out.jpg") + "' is written as PNG; name it .png"},
             {"--frames 1 --screenshot '" + (dir / "out.jpg") + "'", 2, "is written as PNG; name it .png"},
             {"--headless --scene '" + (dir / "none.txt") + "' --screenshot '" + out + "'", 1, dir / "none.txt" + ": cannot open the scene file"},
             {"--headless --scene '" + bad_scene + "' --screenshot '" + out + "'", 1, bad_scene + ":2: normal_map: 'brick' or 'none', not 'bricks'"},
             {"--headless --scene '" + bad_mesh + "' --screenshot '" + out + "'", 1, (dir / "broken.obj") + ":5:"},
             {"--headless --screenshot '" + (dir / "no_such_dir/out.png") + "'", 1, "cannot write the PNG"},
         }) {
        CAPTURE(c.args);
        const test::Run r = test::run_process(dir, NORMAL_MAP_PLANE, c.args);
        CAPTURE(r.err);
        CHECK(r.exit_code == c.exit_code);
        CHECK(r.err.find(c.message) != std::string::npos);
        CHECK(dir.entries_starting("out.png") == 0);  // neither the output nor a temporary of it
    }
    CHECK_FALSE(std::filesystem::exists(dir / "out.jpg"));
    // A write that finds no room (a file-size limit, SIGXFSZ ignored so that the write fails with EFBIG): the
    // reason, and no file (stb's file writer checks no write: a PNG cut short was kept, until session 28).
    const test::Run limited = test::run_process(
        dir, "/bin/sh", "-c \"trap '' XFSZ; ulimit -f 1; exec '" NORMAL_MAP_PLANE "' --headless --renderer cpu --screenshot '" + out + "'\"");
    CHECK(limited.exit_code == 1);
    CHECK(limited.err == "normal_map_plane: " + out + ": cannot write the PNG (" + std::strerror(EFBIG) + ")\n");
    CHECK(dir.entries_starting("out.png") == 0);
    // --help is no error: the usage on stdout, exit 0, and nothing drawn.
    const test::Run help = test::run_process(dir, NORMAL_MAP_PLANE, "--help");
    CHECK(help.exit_code == 0);
    CHECK(help.out.rfind("usage: normal_map_plane", 0) == 0);
    CHECK(help.err.empty());
    // No display: the window mode says so and points to --headless instead of crashing.
    const test::Run r = test::run_process(dir, "env", "-u DISPLAY -u WAYLAND_DISPLAY '" NORMAL_MAP_PLANE "'");
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("--headless") != std::string::npos);
}

TEST_CASE("the screenshots in docs/images are what the code renders now (tools/make_screenshots.sh)") {
    struct Case {
        const char* file;
        const char* scene;
        float seconds;
        bool gl;
    };
    for (const Case c : {Case{"normal_map_plane_gl.png", "lab_plane.txt", 12.0f, true}, Case{"normal_map_plane_cpu.png", "lab_plane.txt", 12.0f, false},
                         Case{"spot_brick_gl.png", "spot_brick.txt", 0.0f, true}}) {
        CAPTURE(c.file);
        const example::Frame doc = read_png(std::string(TSPACE_SOURCE_DIR "/docs/images/") + c.file);
        REQUIRE(doc.width == 480);
        REQUIRE(doc.height == 360);
        const example::PreparedScene scene = load(c.scene);
        const example::Frame now = c.gl ? gl_frame(scene, c.seconds, 480, 360) : example::render_scene_cpu(scene, c.seconds, 480, 360);
        CHECK(psnr(doc, now) >= 50.0);  // another Mesa or compiler may round a few pixels differently
    }
}

TEST_CASE("normal_map_plane in a real window (GLFW/GLX under Xvfb): --frames draws at --time and matches the headless frame") {
    test::TempDir dir;
    const std::string window_png = dir / "window.png", headless_png = dir / "headless.png";
    const std::string common = " --scene '" + kScenes + "lab_plane.txt' --size 200x150 --time 12 --screenshot ";
    test::Run r = test::run_process(dir, "xvfb-run", "-a -s '-screen 0 640x480x24' '" NORMAL_MAP_PLANE "' --frames 3" + common + "'" + window_png + "'");
    CAPTURE(r.err);
    REQUIRE(r.exit_code == 0);
    r = test::run_process(dir, NORMAL_MAP_PLANE, "--headless" + common + "'" + headless_png + "'");
    REQUIRE(r.exit_code == 0);
    const example::Frame window = read_png(window_png), headless = read_png(headless_png);
    REQUIRE(window.width == 200);
    REQUIRE(window.height == 150);
    CHECK(lit_pixels(window) > 3000);
    CHECK(psnr(window, headless) >= 50.0);  // the same llvmpipe behind GLX and EGL
}
