// The example's shader permutations compile and link on a real OpenGL 3.3 core driver: Mesa's llvmpipe
// through EGL surfaceless (no window, no X server, no GPU). Every combination of normal map, specular and
// lighting method; the inputs a permutation leaves out are really absent from the linked program.
#include <doctest/doctest.h>

#include "gl_renderer.hpp"

#include <string>

TEST_CASE("every shader permutation compiles and links on OpenGL 3.3 core (Mesa, EGL surfaceless)") {
    example::HeadlessGl gl(0, 0);
    REQUIRE_MESSAGE(gl.error().empty(), gl.error());
    const std::string version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    CAPTURE(version);
    int programs = 0;
    for (bool normal_map : {false, true})
        for (bool specular : {false, true})
            for (example::Lighting lighting : {example::Lighting::world_normal, example::Lighting::tbn_in_fragment,
                                               example::Lighting::tangent_vertex, example::Lighting::naive}) {
                const example::Features f{normal_map, specular, false, lighting};
                std::string log;
                const GLuint program = example::build_program(f, log);
                CAPTURE(log);
                GLint linked = 0;
                if (program) glGetProgramiv(program, GL_LINK_STATUS, &linked);
                CHECK(linked == GL_TRUE);
                // What the permutation declares is what the program reads.
                CHECK((glGetAttribLocation(program, "aTangent") >= 0) == f.needs_tangents());
                CHECK((glGetUniformLocation(program, "uNormalMap") >= 0) == normal_map);
                glDeleteProgram(program);
                ++programs;
            }
    CHECK(programs == 16);
}
