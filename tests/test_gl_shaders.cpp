// The example's shader permutations compile and link on a real OpenGL 3.3 core driver: Mesa's llvmpipe
// through EGL surfaceless (no window, no X server, no GPU). Every combination of normal map, specular and
// lighting method; the inputs a permutation leaves out are really absent from the linked program.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include "shaders.hpp"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <string>

namespace {

struct Context {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    std::string error;
    Context() {
        auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
        if (!get_display) { error = "no eglGetPlatformDisplayEXT"; return; }
        display = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display, &major, &minor)) { error = "eglInitialize failed"; return; }
        eglBindAPI(EGL_OPENGL_API);
        const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
        context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
        if (context == EGL_NO_CONTEXT || !eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) error = "no GL 3.3 core context";
    }
    ~Context() {
        if (context != EGL_NO_CONTEXT) eglDestroyContext(display, context);
        if (display != EGL_NO_DISPLAY) eglTerminate(display);
    }
};

GLuint compile(GLenum stage, const std::string& source, std::string& log) {
    const GLuint s = glCreateShader(stage);
    const char* p = source.c_str();
    glShaderSource(s, 1, &p, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char buffer[4096];
        glGetShaderInfoLog(s, sizeof buffer, nullptr, buffer);
        log = buffer;
    }
    return s;
}

}  // namespace

TEST_CASE("every shader permutation compiles and links on OpenGL 3.3 core (Mesa, EGL surfaceless)") {
    Context gl;
    REQUIRE_MESSAGE(gl.error.empty(), gl.error);
    const std::string version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    CAPTURE(version);
    int programs = 0;
    for (bool normal_map : {false, true})
        for (bool specular : {false, true})
            for (example::Lighting lighting : {example::Lighting::world_normal, example::Lighting::tbn_in_fragment,
                                               example::Lighting::tangent_vertex, example::Lighting::naive}) {
                const example::Features f{normal_map, specular, false, lighting};
                std::string vlog, flog;
                const GLuint vs = compile(GL_VERTEX_SHADER, example::vertex_shader(f), vlog);
                const GLuint fs = compile(GL_FRAGMENT_SHADER, example::fragment_shader(f), flog);
                CAPTURE(vlog);
                CAPTURE(flog);
                const GLuint program = glCreateProgram();
                glAttachShader(program, vs);
                glAttachShader(program, fs);
                glLinkProgram(program);
                GLint linked = 0;
                glGetProgramiv(program, GL_LINK_STATUS, &linked);
                CHECK(linked == GL_TRUE);
                // What the permutation declares is what the program reads.
                CHECK((glGetAttribLocation(program, "aTangent") >= 0) == f.needs_tangents());
                CHECK((glGetUniformLocation(program, "uNormalMap") >= 0) == normal_map);
                glDeleteProgram(program);
                glDeleteShader(vs);
                glDeleteShader(fs);
                ++programs;
            }
    CHECK(programs == 16);
}
