// The example's OpenGL 3.3 core renderer (functions from libepoxy): one program per object's feature set,
// only the vertex streams that program reads, the brick map only when a material has it. Needs a current
// context: a GLFW window, or HeadlessGl (EGL surfaceless on Mesa: no window, no X server, no GPU).
#pragma once

#include "assets.hpp"
#include "shaders.hpp"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <glm/gtc/type_ptr.hpp>

#include <memory>
#include <string>
#include <vector>

namespace example {

// An EGL surfaceless GL 3.3 core context with an RGBA8 + depth framebuffer object of the given size bound.
class HeadlessGl {
public:
    HeadlessGl(int width, int height) {
        auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
        if (!get_display) { error_ = "EGL has no eglGetPlatformDisplayEXT"; return; }
        display_ = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        EGLint major = 0, minor = 0;
        if (display_ == EGL_NO_DISPLAY || !eglInitialize(display_, &major, &minor)) { error_ = "EGL surfaceless display: eglInitialize failed"; return; }
        eglBindAPI(EGL_OPENGL_API);
        const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
        context_ = eglCreateContext(display_, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
        if (context_ == EGL_NO_CONTEXT || !eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
            error_ = "EGL: no OpenGL 3.3 core context";
            return;
        }
        if (width <= 0 || height <= 0) return;  // a context only
        glGenFramebuffers(1, &fbo_);
        glGenRenderbuffers(2, rbo_);
        glBindRenderbuffer(GL_RENDERBUFFER, rbo_[0]);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
        glBindRenderbuffer(GL_RENDERBUFFER, rbo_[1]);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rbo_[0]);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rbo_[1]);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) error_ = "GL: the offscreen framebuffer is incomplete";
    }
    ~HeadlessGl() {
        if (context_ != EGL_NO_CONTEXT) {
            if (fbo_) glDeleteFramebuffers(1, &fbo_);
            if (rbo_[0]) glDeleteRenderbuffers(2, rbo_);
            eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            eglDestroyContext(display_, context_);
        }
        if (display_ != EGL_NO_DISPLAY) eglTerminate(display_);
    }
    HeadlessGl(const HeadlessGl&) = delete;
    HeadlessGl& operator=(const HeadlessGl&) = delete;
    const std::string& error() const { return error_; }  // empty: the context is current

private:
    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
    GLuint fbo_ = 0, rbo_[2] = {0, 0};
    std::string error_;
};

// Compiles and links one permutation; on failure error holds the driver's log.
inline GLuint build_program(const Features& f, std::string& error) {
    // Appends "what: <the driver's log>" when the status query says the step failed.
    auto check = [&](GLuint object, GLenum status, auto get_iv, auto get_log, const char* what) {
        GLint ok = 0;
        get_iv(object, status, &ok);
        if (ok) return;
        char log[4096] = {};
        get_log(object, GLsizei(sizeof log), nullptr, log);
        error += std::string(what) + ": " + log;
    };
    auto stage = [&](GLenum kind, const std::string& source) {
        const GLuint s = glCreateShader(kind);
        const char* text = source.c_str();
        glShaderSource(s, 1, &text, nullptr);
        glCompileShader(s);
        check(s, GL_COMPILE_STATUS, glGetShaderiv, glGetShaderInfoLog, kind == GL_VERTEX_SHADER ? "vertex shader" : "fragment shader");
        return s;
    };
    const GLuint vs = stage(GL_VERTEX_SHADER, vertex_shader(f)), fs = stage(GL_FRAGMENT_SHADER, fragment_shader(f));
    const GLuint program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    check(program, GL_LINK_STATUS, glGetProgramiv, glGetProgramInfoLog, "link");
    if (!error.empty()) {
        glDeleteProgram(program);
        return 0;
    }
    return program;
}

// A new frame in the bound framebuffer's (0, 0, width, height): black, depth cleared and tested.
inline void begin_frame(int width, int height) {
    glViewport(0, 0, width, height);
    glEnable(GL_DEPTH_TEST);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

// One object on the GPU: its program, and a buffer per stream the program reads.
class GlObject {
public:
    GlObject(const PreparedMesh& mesh, const Features& features, std::string& error) : features_(features) {
        program_ = build_program(features, error);
        if (!program_) return;
        glGenVertexArrays(1, &vao_);
        glBindVertexArray(vao_);
        upload(0, 3, mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3));
        upload(1, 3, mesh.normals.data(), mesh.normals.size() * sizeof(glm::vec3));
        if (features.normal_map) upload(2, 2, mesh.uvs.data(), mesh.uvs.size() * sizeof(glm::vec2));
        if (features.needs_tangents()) upload(3, 4, mesh.tangents.data(), mesh.tangents.size() * sizeof(glm::vec4));
        GLuint ebo = 0;
        glGenBuffers(1, &ebo);
        buffers_.push_back(ebo);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);  // recorded in the VAO
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(mesh.indices.size() * sizeof(std::uint32_t)), mesh.indices.data(), GL_STATIC_DRAW);
        glBindVertexArray(0);
        index_count_ = GLsizei(mesh.indices.size());
    }
    ~GlObject() {
        if (!buffers_.empty()) glDeleteBuffers(GLsizei(buffers_.size()), buffers_.data());
        if (vao_) glDeleteVertexArrays(1, &vao_);
        if (program_) glDeleteProgram(program_);
    }
    GlObject(const GlObject&) = delete;
    GlObject& operator=(const GlObject&) = delete;

    std::size_t stream_count() const { return buffers_.size() - 1; }  // vertex streams uploaded

    void draw(const View& v, GLuint normal_map_texture) const {
        glUseProgram(program_);
        const glm::mat3 normal_matrix = tspace::normal_matrix(v.model);
        glUniformMatrix4fv(glGetUniformLocation(program_, "uModel"), 1, GL_FALSE, glm::value_ptr(v.model));
        glUniformMatrix4fv(glGetUniformLocation(program_, "uViewProj"), 1, GL_FALSE, glm::value_ptr(v.view_proj));
        glUniformMatrix3fv(glGetUniformLocation(program_, "uNormalMatrix"), 1, GL_FALSE, glm::value_ptr(normal_matrix));
        glUniform3fv(glGetUniformLocation(program_, "uLightPos"), 1, glm::value_ptr(v.light_pos));
        glUniform3fv(glGetUniformLocation(program_, "uViewPos"), 1, glm::value_ptr(v.view_pos));
        glUniform3fv(glGetUniformLocation(program_, "uAlbedo"), 1, glm::value_ptr(v.albedo));
        if (features_.normal_map) {
            glActiveTexture(GL_TEXTURE0);
            glBindTexture(GL_TEXTURE_2D, normal_map_texture);
            glUniform1i(glGetUniformLocation(program_, "uNormalMap"), 0);
        }
        glBindVertexArray(vao_);
        glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
        glBindVertexArray(0);
    }

private:
    void upload(GLuint location, GLint components, const void* data, std::size_t bytes) {
        GLuint vbo = 0;
        glGenBuffers(1, &vbo);
        buffers_.push_back(vbo);
        glBindBuffer(GL_ARRAY_BUFFER, vbo);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(bytes), data, GL_STATIC_DRAW);
        glVertexAttribPointer(location, components, GL_FLOAT, GL_FALSE, 0, nullptr);
        glEnableVertexAttribArray(location);
    }

    Features features_;
    GLuint program_ = 0, vao_ = 0;
    std::vector<GLuint> buffers_;
    GLsizei index_count_ = 0;
};

// The prepared scene on the GPU; the brick texture exists only if a material uses it.
class GlScene {
public:
    GlScene(const PreparedScene& scene, std::string& error) : scene_(scene) {
        for (const PreparedObject& p : scene.objects) {
            objects_.push_back(std::make_unique<GlObject>(p.mesh, features_of(p.object), error));
            if (!error.empty()) return;
        }
        if (const NormalMap* map = scene.map()) {
            // GL's first texture row is v = 0, the map's first row is v = 1: upload the rows bottom-up.
            std::vector<tspace::RGB8> rows(map->texels.size());
            for (int y = 0; y < map->size; ++y)
                std::copy_n(&map->texels[std::size_t(map->size - 1 - y) * std::size_t(map->size)], map->size, &rows[std::size_t(y) * std::size_t(map->size)]);
            glGenTextures(1, &texture_);
            glBindTexture(GL_TEXTURE_2D, texture_);
            glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
            glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, map->size, map->size, 0, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
            // Bilinear without mipmaps: what the CPU reference's NormalMap::sample computes.
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
        }
    }
    ~GlScene() {
        if (texture_) glDeleteTextures(1, &texture_);
    }
    GlScene(const GlScene&) = delete;
    GlScene& operator=(const GlScene&) = delete;

    GLuint texture() const { return texture_; }  // 0: no material has a normal map
    const GlObject& object(std::size_t i) const { return *objects_[i]; }

    // Draws the scene at a time into the bound framebuffer's (0, 0, width, height).
    void draw(float seconds, int width, int height) const {
        begin_frame(width, height);
        for (std::size_t i = 0; i < objects_.size(); ++i)
            objects_[i]->draw(object_view(scene_.objects[i].object, seconds, width, height), texture_);
    }

private:
    const PreparedScene& scene_;
    std::vector<std::unique_ptr<GlObject>> objects_;
    GLuint texture_ = 0;
};

// The bound framebuffer as an RGB8 frame with row 0 at the top (GL's row 0 is the bottom).
inline Frame read_frame(int width, int height) {
    Frame f{width, height, std::vector<std::uint8_t>(std::size_t(width) * std::size_t(height) * 3)};
    std::vector<std::uint8_t> bottom_up(f.rgb.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data());
    const std::size_t row = std::size_t(width) * 3;
    for (int y = 0; y < height; ++y) std::copy_n(&bottom_up[std::size_t(height - 1 - y) * row], row, &f.rgb[std::size_t(y) * row]);
    return f;
}

}  // namespace example
