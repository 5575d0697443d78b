// The example's scenes: a small text file lists objects, their material textures and the effects the scene
// uses. Everything downstream (shader permutation, vertex layout, tangent generation, the CPU reference) is
// derived from these flags, so a scene only pays for what it declares.
//
//   # the lab's plane, rotating, normal-mapped, lit in tangent space with the lab's method 2
//   object plane
//   normal_map brick          # none | brick
//   specular on               # on | off
//   rotation on               # on | off
//   lighting tbn_in_fragment  # world_normal (method 1) | tbn_in_fragment (2) | tangent_vertex (3) | naive
#pragma once

#include <sstream>
#include <string>
#include <vector>

namespace example {

enum class Lighting { world_normal, tbn_in_fragment, tangent_vertex, naive };

struct SceneObject {
    std::string mesh = "plane";  // "plane" (the lab's quad) or an OBJ path
    bool normal_map = false;     // material has a normal map (procedural brick)
    bool specular = true;
    bool rotation = false;
    Lighting lighting = Lighting::world_normal;
};

struct Scene {
    std::vector<SceneObject> objects;
};

// The features one object's shaders are assembled with: only what the object's material and effects use.
struct Features {
    bool normal_map, specular, rotation;
    Lighting lighting;
    bool needs_tangents() const { return normal_map && lighting != Lighting::naive; }
};
inline Features features_of(const SceneObject& o) { return {o.normal_map, o.specular, o.rotation, o.lighting}; }

struct SceneResult {
    bool ok = false;
    std::string error;  // "SOURCE:LINE: what"
    Scene scene;
};

inline SceneResult parse_scene(const std::string& text, const std::string& source = "scene") {
    SceneResult r;
    std::istringstream in(text);
    std::string line;
    int line_no = 0;
    auto fail = [&](const std::string& what) {
        r.error = source + ":" + std::to_string(line_no) + ": " + what;
        return r;
    };
    auto on_off = [&](const std::string& v, bool& out) {
        if (v == "on") out = true;
        else if (v == "off") out = false;
        else return false;
        return true;
    };
    while (std::getline(in, line)) {
        ++line_no;
        const std::size_t hash = line.find('#');
        if (hash != std::string::npos) line.resize(hash);
        std::istringstream words(line);
        std::string key, value, extra;
        if (!(words >> key)) continue;
        if (!(words >> value)) return fail("'" + key + "' needs a value");
        if (words >> extra) return fail("unexpected '" + extra + "' after '" + key + " " + value + "'");
        if (key == "object") {
            r.scene.objects.push_back(SceneObject{});
            r.scene.objects.back().mesh = value;
            continue;
        }
        if (r.scene.objects.empty()) return fail("'" + key + "' before the first 'object'");
        SceneObject& o = r.scene.objects.back();
        if (key == "normal_map") {
            if (value == "brick") o.normal_map = true;
            else if (value == "none") o.normal_map = false;
            else return fail("normal_map: 'brick' or 'none', not '" + value + "'");
        } else if (key == "specular") {
            if (!on_off(value, o.specular)) return fail("specular: 'on' or 'off', not '" + value + "'");
        } else if (key == "rotation") {
            if (!on_off(value, o.rotation)) return fail("rotation: 'on' or 'off', not '" + value + "'");
        } else if (key == "lighting") {
            if (value == "world_normal") o.lighting = Lighting::world_normal;
            else if (value == "tbn_in_fragment") o.lighting = Lighting::tbn_in_fragment;
            else if (value == "tangent_vertex") o.lighting = Lighting::tangent_vertex;
            else if (value == "naive") o.lighting = Lighting::naive;
            else return fail("lighting: world_normal, tbn_in_fragment, tangent_vertex or naive, not '" + value + "'");
        } else {
            return fail("unknown key '" + key + "'");
        }
    }
    if (r.scene.objects.empty()) {
        line_no = 0;
        return fail("no objects");
    }
    r.ok = true;
    return r;
}

// The window's keys as changes to what the scene declares: N toggles every object's normal map, M moves to
// the next lighting method (the lab's 1, 2, 3, then naive, then 1 again). The scene is then prepared anew.
enum class SceneKey { toggle_normal_map, next_lighting };

inline void apply_key(Scene& scene, SceneKey key) {
    for (SceneObject& o : scene.objects) {
        if (key == SceneKey::toggle_normal_map) o.normal_map = !o.normal_map;
        if (key == SceneKey::next_lighting) o.lighting = Lighting((int(o.lighting) + 1) % 4);
    }
}

}  // namespace example
