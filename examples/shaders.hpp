// GLSL 3.30 core shaders assembled from a scene object's features: a permutation per feature set, with only
// the inputs and terms that set uses. The tangent attribute exists only with a normal map (and not for the
// naive, TBN-less variant); the specular term only with specular on. The lab's three lighting methods:
//   world_normal     (1) TBN to the fragment shader, the sampled normal brought to world space;
//   tbn_in_fragment  (2) transpose(TBN) in the fragment shader, light and view brought to tangent space;
//   tangent_vertex   (3) TangentLightPos / TangentViewPos / TangentFragPos computed per vertex.
#pragma once

#include "scene.hpp"

#include <string>

namespace example {

inline std::string shader_defines(const Features& f) {
    std::string d = "#version 330 core\n";
    if (f.normal_map) d += "#define NORMAL_MAP 1\n";
    if (f.needs_tangents()) d += "#define HAS_TANGENT 1\n";
    if (f.specular) d += "#define SPECULAR 1\n";
    switch (f.lighting) {
        case Lighting::world_normal: d += "#define METHOD 1\n"; break;
        case Lighting::tbn_in_fragment: d += "#define METHOD 2\n"; break;
        case Lighting::tangent_vertex: d += "#define METHOD 3\n"; break;
        case Lighting::naive: d += "#define METHOD 0\n"; break;
    }
    return d;
}

// The permutation is resolved here (not by the driver's preprocessor) so that a test can read exactly what
// the GPU compiles: a feature that is off leaves no trace in the source.
inline std::string vertex_shader(const Features& f) {
    const bool tangent_vertex = f.needs_tangents() && f.lighting == Lighting::tangent_vertex;
    std::string s = shader_defines(f);
    s += "layout(location = 0) in vec3 aPos;\nlayout(location = 1) in vec3 aNormal;\n";
    if (f.normal_map) s += "layout(location = 2) in vec2 aUV;\nout vec2 vUV;\n";
    if (f.needs_tangents()) s += "layout(location = 3) in vec4 aTangent;\n";
    s += "uniform mat4 uModel, uViewProj;\nuniform mat3 uNormalMatrix;\nuniform vec3 uLightPos;\n";
    if (f.specular && tangent_vertex) s += "uniform vec3 uViewPos;\n";  // the eye only serves the highlight
    // Method 3 hands the fragment shader tangent-space positions only: position and normal stay local here.
    if (!tangent_vertex) s += "out vec3 vFragPos;\nout vec3 vNormal;\n";
    if (f.needs_tangents() && f.lighting != Lighting::tangent_vertex) s += "out vec3 vTangent;\nout vec3 vBitangent;\n";
    if (tangent_vertex) s += std::string("out vec3 vTangentLightPos, vTangentFragPos;\n") + (f.specular ? "out vec3 vTangentViewPos;\n" : "");
    const char* local = tangent_vertex ? "vec3 " : "";
    s += std::string("void main() {\n  ") + local + "vFragPos = vec3(uModel * vec4(aPos, 1.0));\n  " + local +
         "vNormal = normalize(uNormalMatrix * aNormal);\n";
    if (f.normal_map) s += "  vUV = aUV;\n";
    if (f.needs_tangents()) {
        // The lab's "better result": T by the model matrix, re-orthogonalised against N, B = w cross(N, T).
        s += "  vec3 T = normalize(mat3(uModel) * aTangent.xyz);\n  T = normalize(T - dot(T, vNormal) * vNormal);\n";
        s += "  vec3 B = aTangent.w * cross(vNormal, T);\n";
        if (f.lighting == Lighting::tangent_vertex) {
            s += "  mat3 TBNt = transpose(mat3(T, B, vNormal));\n";
            s += "  vTangentLightPos = TBNt * uLightPos;\n  vTangentFragPos = TBNt * vFragPos;\n";
            if (f.specular) s += "  vTangentViewPos = TBNt * uViewPos;\n";
        } else {
            s += "  vTangent = T;\n  vBitangent = B;\n";
        }
    }
    s += "  gl_Position = uViewProj * vec4(vFragPos, 1.0);\n}\n";
    return s;
}

inline std::string fragment_shader(const Features& f) {
    const bool tangent_vertex = f.needs_tangents() && f.lighting == Lighting::tangent_vertex;
    std::string s = shader_defines(f);
    if (!tangent_vertex) s += "in vec3 vFragPos;\nin vec3 vNormal;\n";
    if (f.normal_map) s += "in vec2 vUV;\nuniform sampler2D uNormalMap;\n";
    if (f.needs_tangents() && f.lighting != Lighting::tangent_vertex) s += "in vec3 vTangent;\nin vec3 vBitangent;\n";
    if (tangent_vertex) s += std::string("in vec3 vTangentLightPos, vTangentFragPos;\n") + (f.specular ? "in vec3 vTangentViewPos;\n" : "");
    s += "uniform vec3 uLightPos, uAlbedo;\n";
    if (f.specular && !tangent_vertex) s += "uniform vec3 uViewPos;\n";
    s += "out vec4 FragColor;\n";
    // The view vector v exists only for the specular term.
    const std::string view = f.specular ? "  vec3 v = normalize(uViewPos - vFragPos);\n" : "";
    s += std::string("void main() {\n  vec3 n, l;\n");
    if (!f.normal_map) {
        s += "  n = normalize(vNormal);\n  l = normalize(uLightPos - vFragPos);\n" + view;
    } else {
        s += "  vec3 texel = normalize(texture(uNormalMap, vUV).rgb * 2.0 - 1.0);\n";
        switch (f.lighting) {
            case Lighting::naive:  // the texel used as a world normal: wrong as soon as the plane turns
                s += "  n = texel;\n  l = normalize(uLightPos - vFragPos);\n" + view;
                break;
            case Lighting::world_normal:
                s += "  mat3 TBN = mat3(normalize(vTangent), normalize(vBitangent), normalize(vNormal));\n";
                s += "  n = normalize(TBN * texel);\n  l = normalize(uLightPos - vFragPos);\n" + view;
                break;
            case Lighting::tbn_in_fragment:
                s += "  mat3 TBNt = transpose(mat3(normalize(vTangent), normalize(vBitangent), normalize(vNormal)));\n";
                s += "  n = texel;\n  l = TBNt * normalize(uLightPos - vFragPos);\n";
                if (f.specular) s += "  vec3 v = TBNt * normalize(uViewPos - vFragPos);\n";
                break;
            case Lighting::tangent_vertex:
                s += "  n = texel;\n  l = normalize(vTangentLightPos - vTangentFragPos);\n";
                if (f.specular) s += "  vec3 v = normalize(vTangentViewPos - vTangentFragPos);\n";
                break;
        }
    }
    s += "  vec3 color = 0.1 * uAlbedo + max(dot(n, l), 0.0) * 0.8 * uAlbedo;\n";
    if (f.specular) s += "  vec3 h = normalize(l + v);\n  color += pow(max(dot(n, h), 0.0), 32.0) * vec3(0.5);\n";
    s += "  FragColor = vec4(color, 1.0);\n}\n";
    return s;
}

}  // namespace example
