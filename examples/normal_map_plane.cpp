// normal_map_plane: the lab's normal-mapped plane rotating over time, lit with Blinn-Phong in tangent space.
//
//   normal_map_plane [--scene FILE] [--size WxH] [--time T]             a window (GLFW); keys below
//   normal_map_plane --headless --time T --screenshot OUT.png [--size WxH] [--scene FILE] [--renderer gl|cpu]
//   normal_map_plane --frames N [--time T] [--screenshot OUT.png] ...   a window drawing N frames at time T
//
// Keys: N normal mapping on/off, M the next lighting method (the lab's 1, 2, 3, then naive), Space pause, Esc.
// Headless renders one frame through EGL surfaceless (Mesa llvmpipe: no X server, no GPU), or with the CPU
// reference (--renderer cpu), and writes it as PNG; a failed run leaves no file. --frames N opens the
// window, draws N frames with time standing at T, writes the last one if asked, and closes (smoke tests).
#include "gl_renderer.hpp"
#include "reference_renderer.hpp"

#include <tspace/output_file.hpp>

#define GLFW_INCLUDE_NONE  // GL comes from libepoxy
#include <GLFW/glfw3.h>
#include <stb_image_write.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

namespace {

struct Args {
    bool headless = false;
    float time = 0;
    std::string screenshot, scene = TSPACE_EXAMPLE_SCENES "/lab_plane.txt", renderer = "gl";
    int width = 800, height = 600;
    long frames = 0;  // window: 0 = until Esc, else N frames at --time and close
};

const char* const kUsage =
    "usage: normal_map_plane [--scene FILE] [--size WxH]\n"
    "       normal_map_plane --headless --time T --screenshot OUT.png [--size WxH] [--scene FILE] [--renderer gl|cpu]\n"
    "       normal_map_plane --frames N [--time T] [--screenshot OUT.png] [--size WxH] [--scene FILE]\n";

// Returns an empty string or what is wrong with the command line.
std::string parse(int argc, char** argv, Args& a) {
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&](std::string& out) {
            if (i + 1 >= argc) return false;
            out = argv[++i];
            return true;
        };
        std::string v;
        if (arg == "--headless") {
            a.headless = true;
        } else if (arg == "--time") {
            if (!value(v)) return "--time needs seconds";
            char* end = nullptr;
            a.time = std::strtof(v.c_str(), &end);
            if (v.empty() || *end || !std::isfinite(a.time)) return "--time: '" + v + "' is not a number of seconds";
        } else if (arg == "--size") {
            if (!value(v)) return "--size needs WxH";
            int w = 0, h = 0;
            char x = 0, rest = 0;
            if (std::sscanf(v.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < 1 || h < 1 || w > 8192 || h > 8192)
                return "--size: '" + v + "' is not WxH with 1..8192 each";
            a.width = w;
            a.height = h;
        } else if (arg == "--frames") {
            if (!value(v)) return "--frames needs a count";
            char* end = nullptr;
            a.frames = std::strtol(v.c_str(), &end, 10);
            if (v.empty() || *end || a.frames < 1 || a.frames > 1000000) return "--frames: '" + v + "' is not a count of 1..1000000";
        } else if (arg == "--screenshot") {
            if (!value(a.screenshot)) return "--screenshot needs a file";
        } else if (arg == "--scene") {
            if (!value(a.scene)) return "--scene needs a file";
        } else if (arg == "--renderer") {
            if (!value(a.renderer) || (a.renderer != "gl" && a.renderer != "cpu")) return "--renderer: gl or cpu";
        } else {
            return "unknown argument '" + arg + "'";
        }
    }
    if (a.headless && a.screenshot.empty()) return "--headless needs --screenshot OUT.png";
    // stb writes PNG bytes whatever the name; a .jpg holding them would mislead the next tool.
    if (!a.screenshot.empty() && !tspace::has_extension(a.screenshot, ".png")) return "--screenshot: '" + a.screenshot + "' is written as PNG; name it .png";
    if (!a.headless && !a.screenshot.empty() && !a.frames) return "--screenshot needs --headless or --frames";
    if (a.headless && a.frames) return "--frames is for the window; --headless draws one frame";
    if (!a.headless && a.renderer != "gl") return "--renderer needs --headless";
    return {};
}

// PNG to a temporary beside path, then renamed: nothing half-written survives a failure (stb encodes into a
// CheckedFile: its own file writer checks no write, and a full disk left a short PNG).
bool write_png(const std::string& path, const example::Frame& f) {
    const tspace::FileWriteResult written = tspace::write_file_whole(path, [&](tspace::CheckedFile& file) {
        return stbi_write_png_to_func(tspace::CheckedFile::write_callback, &file, f.width, f.height, 3, f.rgb.data(), f.width * 3) != 0;
    });
    if (written.ok()) return true;
    std::cerr << "normal_map_plane: " << path << ": cannot write the PNG (" << written.reason << ")\n";
    return false;
}

bool prepare(const example::Scene& scene, const std::string& scene_path, example::PreparedScene& out) {
    std::string error;
    if (example::prepare_scene(scene, example::folder_of(scene_path), out, error)) return true;
    std::cerr << "normal_map_plane: " << error << "\n";
    return false;
}

int run_headless(const Args& a, const example::PreparedScene& scene) {
    example::Frame frame;
    if (a.renderer == "cpu") {
        frame = example::render_scene_cpu(scene, a.time, a.width, a.height);
    } else {
        example::HeadlessGl gl(a.width, a.height);
        std::string error = gl.error();
        if (error.empty()) {
            example::GlScene gpu(scene, error);
            if (error.empty()) {
                gpu.draw(a.time, a.width, a.height);
                frame = example::read_frame(a.width, a.height);
            }
        }
        if (!error.empty()) {
            std::cerr << "normal_map_plane: " << error << "\n";
            return 1;
        }
    }
    return write_png(a.screenshot, frame) ? 0 : 1;
}

const char* lighting_name(example::Lighting l) {
    switch (l) {
        case example::Lighting::world_normal: return "method 1: normal to world space";
        case example::Lighting::tbn_in_fragment: return "method 2: transpose(TBN) per fragment";
        case example::Lighting::tangent_vertex: return "method 3: tangent-space positions per vertex";
        case example::Lighting::naive: return "naive: texel as world normal (wrong when rotated)";
    }
    return "";
}

int run_window(const Args& a, example::Scene scene) {
    if (!glfwInit()) {
        std::cerr << "normal_map_plane: cannot open a window (no display?); render offscreen with --headless\n";
        return 1;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    GLFWwindow* window = glfwCreateWindow(a.width, a.height, "normal_map_plane", nullptr, nullptr);
    if (!window) {
        glfwTerminate();
        std::cerr << "normal_map_plane: no OpenGL 3.3 core window; render offscreen with --headless\n";
        return 1;
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(1);

    // The keys change the scene's declared effects; the scene is then prepared again, so a method or a normal
    // map that is switched off costs nothing while it is off.
    struct Keys {
        bool toggle_map = false, next_method = false, pause = false;
    } keys;
    glfwSetWindowUserPointer(window, &keys);
    glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int) {
        if (action != GLFW_PRESS) return;
        Keys& k = *static_cast<Keys*>(glfwGetWindowUserPointer(w));
        if (key == GLFW_KEY_N) k.toggle_map = true;
        if (key == GLFW_KEY_M) k.next_method = true;
        if (key == GLFW_KEY_SPACE) k.pause = !k.pause;
        if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(w, GLFW_TRUE);
    });

    int status = 0;
    double seconds = a.time, last = glfwGetTime();
    bool rebuild = true;
    example::PreparedScene prepared;
    std::unique_ptr<example::GlScene> gpu;
    for (long frame = 1; !glfwWindowShouldClose(window); ++frame) {
        if (keys.toggle_map) example::apply_key(scene, example::SceneKey::toggle_normal_map);
        if (keys.next_method) example::apply_key(scene, example::SceneKey::next_lighting);
        rebuild = rebuild || keys.toggle_map || keys.next_method;
        keys.toggle_map = keys.next_method = false;
        if (rebuild) {
            gpu.reset();
            if (!prepare(scene, a.scene, prepared)) { status = 1; break; }
            std::string error;
            gpu = std::make_unique<example::GlScene>(prepared, error);
            if (!error.empty()) {
                std::cerr << "normal_map_plane: " << error << "\n";
                status = 1;
                break;
            }
            const example::SceneObject& o = scene.objects.front();
            const std::string title = std::string("normal_map_plane: ") + (o.normal_map ? "normal map, " : "no normal map, ") +
                                      lighting_name(o.lighting) + "  (N, M, Space, Esc)";
            glfwSetWindowTitle(window, title.c_str());
            rebuild = false;
        }
        const double now = glfwGetTime();
        if (!keys.pause && !a.frames) seconds += now - last;  // --frames: time stands at --time
        last = now;
        int width = 0, height = 0;
        glfwGetFramebufferSize(window, &width, &height);
        if (width > 0 && height > 0) gpu->draw(float(seconds), width, height);
        if (a.frames && frame == a.frames) {
            if (!a.screenshot.empty()) {
                glReadBuffer(GL_BACK);
                if (!write_png(a.screenshot, example::read_frame(width, height))) status = 1;
            }
            break;
        }
        glfwSwapBuffers(window);
        glfwPollEvents();
    }
    gpu.reset();
    glfwDestroyWindow(window);
    glfwTerminate();
    return status;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
        std::cout << kUsage;
        return 0;
    }
    Args a;
    const std::string usage_error = parse(argc, argv, a);
    if (!usage_error.empty()) {
        std::cerr << "normal_map_plane: " << usage_error << "\n" << kUsage;
        return 2;
    }
    const example::SceneResult parsed = example::load_scene_file(a.scene);
    if (!parsed.ok) {
        std::cerr << "normal_map_plane: " << parsed.error << "\n";
        return 1;
    }
    if (!a.headless) return run_window(a, parsed.scene);
    example::PreparedScene prepared;
    if (!prepare(parsed.scene, a.scene, prepared)) return 1;
    return run_headless(a, prepared);
}
