// The lab: its worked example through every method, its exercise (the plane under model matrices, the
// rotated plane), and its three ways of lighting in tangent space agreeing with world-space lighting.
#include "support.hpp"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

using tspace::Method;

namespace {

glm::vec3 blinn_phong(const glm::vec3& n, const glm::vec3& l, const glm::vec3& v) {
    const glm::vec3 h = glm::normalize(l + v);
    const float diffuse = std::max(glm::dot(n, l), 0.0f);
    const float specular = std::pow(std::max(glm::dot(n, h), 0.0f), 32.0f);
    return glm::vec3(0.1f) + diffuse * glm::vec3(0.8f, 0.6f, 0.4f) + specular * glm::vec3(0.5f);
}

// A normal-map texel in tangent space: tilted towards +u and -v.
const glm::vec3 kTexel = glm::normalize(glm::vec3(0.35f, -0.2f, 0.9f));

struct Scene {
    glm::vec3 frag_pos, light_pos, view_pos;
};

// Method 1: TBN to the fragment shader, the sampled normal brought to world space.
glm::vec3 light_method1(const glm::mat3& tbn, const Scene& s) {
    const glm::vec3 n = glm::normalize(tspace::tangent_to_world(tbn, kTexel));
    return blinn_phong(n, glm::normalize(s.light_pos - s.frag_pos), glm::normalize(s.view_pos - s.frag_pos));
}
// Method 2: transpose(TBN) in the fragment shader, light and view directions brought to tangent space.
glm::vec3 light_method2(const glm::mat3& tbn, const Scene& s) {
    const glm::vec3 l = tspace::world_to_tangent(tbn, glm::normalize(s.light_pos - s.frag_pos));
    const glm::vec3 v = tspace::world_to_tangent(tbn, glm::normalize(s.view_pos - s.frag_pos));
    return blinn_phong(kTexel, l, v);
}
// Method 3: TangentLightPos, TangentViewPos, TangentFragPos computed per vertex.
glm::vec3 light_method3(const glm::mat3& tbn, const Scene& s) {
    const glm::mat3 inv = glm::transpose(tbn);
    const glm::vec3 tl = inv * s.light_pos, tv = inv * s.view_pos, tf = inv * s.frag_pos;
    return blinn_phong(kTexel, glm::normalize(tl - tf), glm::normalize(tv - tf));
}

float max_diff(const glm::vec3& a, const glm::vec3& b) {
    const glm::vec3 d = glm::abs(a - b);
    return std::max({d.x, d.y, d.z});
}

glm::vec4 quad_tangent(const test::Mesh& m, Method method) {
    const test::Result r = test::run(m, {method});
    REQUIRE(r.report.ok());
    for (std::size_t c = 1; c < m.indices.size(); ++c) {
        REQUIRE(glm::length(glm::vec3(r.corner_tangent(m, c) - r.corner_tangent(m, 0))) < 1e-6f);
        REQUIRE(r.corner_tangent(m, c).w == r.corner_tangent(m, 0).w);
    }
    return r.corner_tangent(m, 0);
}

}  // namespace

TEST_CASE("lab worked example through every method: T = (1,0,0), B = (0,1,0), w = +1") {
    const test::Mesh q = test::lab_quad();
    for (Method method : {Method::flat, Method::fast, Method::quality}) {
        CAPTURE(tspace::method_name(method));
        const glm::vec4 t = quad_tangent(q, method);
        CHECK(t == glm::vec4(1, 0, 0, 1));
        CHECK(tspace::bitangent(q.normals[0], t) == glm::vec3(0, 1, 0));
    }
}

TEST_CASE("lab exercise: the plane under model matrices gives the transformed frame") {
    const test::Mesh q = test::lab_quad();
    const glm::mat4 I(1.0f);
    const std::vector<std::pair<const char*, glm::mat4>> models = {
        {"seed: -89 deg about X", glm::rotate(I, glm::radians(-89.0f), glm::vec3(1, 0, 0))},
        {"rotation about (1,2,3)", glm::rotate(I, 1.234f, glm::normalize(glm::vec3(1, 2, 3)))},
        {"non-uniform scale + rotation", glm::rotate(I, 0.7f, glm::vec3(0, 1, 0)) * glm::scale(I, glm::vec3(3.0f, 0.5f, 2.0f))},
        {"shear", glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0.6f, 1, 0, 0), glm::vec4(0, 0.3f, 1, 0), glm::vec4(0, 0, 0, 1))},
        {"mirror in X", glm::scale(I, glm::vec3(-1.0f, 1.0f, 1.0f))},
        {"mirror + rotate + translate", glm::translate(I, glm::vec3(4, -2, 1)) * glm::rotate(I, 2.0f, glm::vec3(0, 0, 1)) * glm::scale(I, glm::vec3(1, -2, 1))},
    };
    for (const auto& [label, M] : models) {
        const std::string name = label;
        CAPTURE(name);
        // Transform the mesh itself (positions by M, normals by the normal matrix) and recompute ...
        test::Mesh moved = q;
        const glm::mat3 nm = tspace::normal_matrix(M);
        for (auto& p : moved.positions) p = glm::vec3(M * glm::vec4(p, 1.0f));
        for (auto& n : moved.normals) n = glm::normalize(nm * n);
        const bool mirror = glm::determinant(glm::mat3(M)) < 0;
        if (mirror)  // a mirror reverses the winding; keep the triangles facing their normal
            for (std::size_t t = 0; t < moved.indices.size(); t += 3) std::swap(moved.indices[t + 1], moved.indices[t + 2]);
        for (Method method : {Method::flat, Method::fast, Method::quality}) {
            const std::string method_label = tspace::method_name(method);
            CAPTURE(method_label);
            const glm::vec4 direct = quad_tangent(moved, method);
            // ... and compare with moving the frame by transform_frame.
            const tspace::Frame f = tspace::transform_frame(M, {q.normals[0], quad_tangent(q, method)});
            CHECK(glm::length(glm::vec3(direct) - glm::vec3(f.tangent)) < 1e-5f);
            CHECK(direct.w == f.tangent.w);
            CHECK(f.tangent.w == (mirror ? -1.0f : 1.0f));
            CHECK(glm::length(f.normal - moved.normals[0]) < 1e-6f);
            // The transformed bitangent is M * B, reconstructed from the moved frame.
            const glm::vec3 mb = glm::normalize(glm::mat3(M) * glm::vec3(0, 1, 0));
            const glm::vec3 b = tspace::bitangent(f.normal, f.tangent);
            CHECK(glm::dot(b, mb) > 0.0f);
        }
    }
}

TEST_CASE("lab lighting: tangent-space lighting equals world-space lighting, the three methods agree") {
    const test::Mesh q = test::lab_quad();
    const glm::vec4 t = quad_tangent(q, Method::quality);
    const glm::mat4 I(1.0f);
    for (float angle : {0.0f, -89.0f, 30.0f, 135.0f, 270.0f}) {  // the exercise: the plane rotating over time
        CAPTURE(angle);
        const glm::mat4 M = glm::rotate(I, glm::radians(angle), glm::normalize(glm::vec3(1, 0.3f, 0)));
        const tspace::Frame f = tspace::transform_frame(M, {q.normals[0], t});
        const glm::mat3 tbn = tspace::tbn_matrix(f.normal, f.tangent);
        const Scene s{glm::vec3(M * glm::vec4(0.2f, -0.4f, 0.0f, 1.0f)), glm::vec3(1.0f, 2.0f, 3.0f), glm::vec3(0.0f, 0.5f, 4.0f)};
        // World-space reference: the texel's normal in world space is T*x + B*y + N*z of the moved frame.
        const glm::vec3 world_n = glm::normalize(kTexel.x * glm::vec3(f.tangent) + kTexel.y * tspace::bitangent(f.normal, f.tangent) + kTexel.z * f.normal);
        const glm::vec3 ref = blinn_phong(world_n, glm::normalize(s.light_pos - s.frag_pos), glm::normalize(s.view_pos - s.frag_pos));
        CHECK(max_diff(light_method1(tbn, s), ref) < 1e-5f);
        CHECK(max_diff(light_method2(tbn, s), ref) < 1e-5f);
        CHECK(max_diff(light_method3(tbn, s), ref) < 1e-5f);
    }
}

TEST_CASE("lab: the plane rotated -89 deg about X lit with TBN matches the unrotated plane under the co-rotated light, naive mapping does not") {
    const test::Mesh q = test::lab_quad();
    const glm::vec4 t = quad_tangent(q, Method::fast);
    const glm::mat4 R = glm::rotate(glm::mat4(1.0f), glm::radians(-89.0f), glm::vec3(1, 0, 0));
    const Scene flat{glm::vec3(0.2f, -0.4f, 0.0f), glm::vec3(0.5f, 1.0f, 2.0f), glm::vec3(0.0f, 0.0f, 3.0f)};
    const Scene rotated{glm::vec3(R * glm::vec4(flat.frag_pos, 1)), glm::vec3(R * glm::vec4(flat.light_pos, 1)), glm::vec3(R * glm::vec4(flat.view_pos, 1))};
    const glm::vec3 unrotated = light_method1(tspace::tbn_matrix(q.normals[0], t), flat);
    const tspace::Frame f = tspace::transform_frame(R, {q.normals[0], t});
    const glm::vec3 with_tbn = light_method1(tspace::tbn_matrix(f.normal, f.tangent), rotated);
    CHECK(max_diff(with_tbn, unrotated) < 1e-5f);
    // Naive: the texel used as a world-space normal ignores the rotation.
    const glm::vec3 naive = blinn_phong(kTexel, glm::normalize(rotated.light_pos - rotated.frag_pos), glm::normalize(rotated.view_pos - rotated.frag_pos));
    CHECK(max_diff(naive, unrotated) > 0.1f);
}
