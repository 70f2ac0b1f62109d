// SPDX-License-Identifier: Apache-2.0
// Scene parser: "caustics-scene/1" JSON -> Scene, with field-path error messages.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "common/bounds/bound_params.h"
#include "common/scene/coordinate_limit.h"
#include "common/scene/obj_loader.h"
#include "common/scene/scene.h"
#include "common/util/excerpt.h"

namespace caustics::scene {

namespace {

using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

std::string join(const std::string& path, std::string_view key) {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
}
std::string index(const std::string& path, std::size_t i) {
    return path + "[" + std::to_string(i) + "]";
}

const char* type_name(const Json& j) {
    switch (j.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::object: return "an object";
    case Json::value_t::array: return "an array";
    case Json::value_t::string: return "a string";
    case Json::value_t::boolean: return "a boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float: return "a number";
    default: return "an unsupported value";
    }
}

std::string list(std::initializer_list<std::string_view> names) {
    std::string s;
    for (std::string_view n : names) {
        if (!s.empty())
            s += ", ";
        s += n;
    }
    return s;
}

// Records the first duplicate key of any object while parsing (nlohmann keeps one
// silently), with the field path of the object that holds it.
class DuplicateKeyDetector {
public:
    bool on_event(nlohmann::json::parse_event_t event, const Json& parsed) {
        using E = nlohmann::json::parse_event_t;
        switch (event) {
        case E::object_start:
        case E::array_start:
            count_element();
            m_frames.push_back(Frame{event == E::array_start, 0, {}, {}});
            break;
        case E::object_end:
        case E::array_end:
            if (!m_frames.empty())
                m_frames.pop_back();
            break;
        case E::key: {
            if (m_frames.empty())
                break;
            const std::string key = parsed.is_string() ? parsed.get<std::string>() : "";
            Frame& top = m_frames.back();
            if (!top.keys.insert(key).second && m_duplicate.empty())
                m_duplicate = join(path_to_top(), excerpt(key));
            top.last_key = excerpt(key);  // for field paths in messages
            break;
        }
        case E::value: count_element(); break;
        }
        return true;
    }
    const std::string& duplicate() const { return m_duplicate; }

    // Returns the field path of the value being parsed (where a parse error happened).
    std::string current_path() const {
        if (m_frames.empty())
            return "";
        const Frame& top = m_frames.back();
        const std::string path = path_to_top();
        return top.array ? index(path, top.elements) : join(path, top.last_key);
    }

private:
    struct Frame {
        bool array = false;
        std::size_t elements = 0;
        std::set<std::string> keys;
        std::string last_key;
    };
    void count_element() {
        if (!m_frames.empty() && m_frames.back().array)
            ++m_frames.back().elements;
    }
    std::string path_to_top() const {
        std::string path;
        for (std::size_t k = 0; k + 1 < m_frames.size(); ++k) {
            const Frame& f = m_frames[k];
            path = f.array ? index(path, f.elements - 1) : join(path, f.last_key);
        }
        return path;
    }
    std::vector<Frame> m_frames;
    std::string m_duplicate;
};

class SceneParser {
public:
    SceneParser(const fs::path& base_dir, std::string_view display_name)
        : m_file(display_name) {
        m_scene.display_name = std::string(display_name);
        m_scene.base_dir = base_dir;
    }

    Result<Scene> parse(std::string_view text) {
        CAUSTICS_TRY_ASSIGN(const Json root, parse_json(text));
        CAUSTICS_TRY(parse_root(root));
        return std::move(m_scene);
    }

private:
    // ---- messages -------------------------------------------------------------------
    tl::unexpected<Error> error(const std::string& path, const std::string& what,
                                ErrorCode code = ErrorCode::invalid_argument) const {
        return fail(code, m_file + ": " + (path.empty() ? "" : path + ": ") + what);
    }
    void warn(const std::string& path, const std::string& what) {
        m_scene.warnings.push_back(m_file + ": " + (path.empty() ? "" : path + ": ") +
                                   what);
    }

    Result<Json> parse_json(std::string_view text) const {
        DuplicateKeyDetector detector;
        Json root;
        try {
            root = Json::parse(
                text.begin(), text.end(),
                [&detector](int, nlohmann::json::parse_event_t event, Json& parsed) {
                    return detector.on_event(event, parsed);
                });
        } catch (const nlohmann::json::parse_error& e) {
            // Report line:column computed from the byte offset, and nlohmann's reason.
            std::size_t line = 1, column = 1;
            const std::size_t end =
                std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
            for (std::size_t k = 0; k < end; ++k) {
                if (text[k] == '\n') {
                    ++line;
                    column = 1;
                } else {
                    ++column;
                }
            }
            std::string reason = e.what();
            const std::size_t col = reason.find("column ");
            const std::size_t colon =
                reason.find(": ", col == std::string::npos ? 0 : col);
            if (colon != std::string::npos)
                reason = reason.substr(colon + 2);
            // nlohmann quotes the whole token read so far (a 50 MB string, raw bytes).
            static constexpr std::string_view k_last_read = "last read: '";
            if (const std::size_t at = reason.find(k_last_read); at != std::string::npos) {
                std::string token = reason.substr(at + k_last_read.size());
                if (!token.empty() && token.back() == '\'')
                    token.pop_back();
                reason = reason.substr(0, at + k_last_read.size()) + excerpt(token) + "'";
            } else {
                reason = excerpt(reason, 4 * k_excerpt_chars);
            }
            const std::string at = detector.current_path();
            return fail(ErrorCode::invalid_argument,
                        m_file + ":" + std::to_string(line) + ":" +
                            std::to_string(column) + ": malformed JSON" +
                            (at.empty() ? "" : " at " + at) + ": " + reason);
        } catch (const nlohmann::json::out_of_range& e) {
            // A number that overflows a double (e.g. 1e999): nlohmann reports no
            // position, the tracker knows the field.
            std::string token = e.what();
            const std::size_t quote = token.find('\'');
            token = quote == std::string::npos ? "" : token.substr(quote);
            return error(detector.current_path(),
                         "non-finite number (overflows a double: " + excerpt(token) + ")");
        } catch (const nlohmann::json::exception& e) {
            return fail(ErrorCode::invalid_argument,
                        m_file + ": malformed JSON: " + excerpt(e.what(), 4 * k_excerpt_chars));
        }
        if (!detector.duplicate().empty())
            return error(detector.duplicate(), "duplicate key");
        return root;
    }

    // ---- typed accessors ------------------------------------------------------------
    Result<void> expect_object(const Json& j, const std::string& path) const {
        if (!j.is_object())
            return error(path.empty() ? "top level" : path,
                         std::string("expected an object, got ") + type_name(j));
        return {};
    }

    // Fails on the first key of `j` not in `allowed`.
    Result<void> check_keys(const Json& j, const std::string& path,
                            std::initializer_list<std::string_view> allowed) const {
        for (const auto &[key, value] : j.items()) {
            bool known = false;
            for (std::string_view a : allowed)
                known = known || key == a;
            if (!known)
                return error(join(path, excerpt(key)),
                             "unknown key \"" + excerpt(key) + "\" in " +
                                 (path.empty() ? "the top level" : path) +
                                 " (allowed: " + list(allowed) + ")");
        }
        return {};
    }

    Result<const Json*> require(const Json& j, const std::string& path,
                                 std::string_view key) const {
        const auto it = j.find(std::string(key));
        if (it == j.end())
            return error(join(path, key), "missing required field");
        return &*it;
    }
    static const Json* optional(const Json& j, std::string_view key) {
        const auto it = j.find(std::string(key));
        return it == j.end() ? nullptr : &*it;
    }

    Result<Real> number(const Json& j, const std::string& path) const {
        if (!j.is_number())
            return error(path, std::string("expected a number, got ") + type_name(j));
        const Real v = j.get<Real>();
        if (!std::isfinite(v))
            return error(path,
                         "non-finite number (NaN or infinity; e.g. 1e999 overflows)");
        return v;
    }
    Result<Real> number_at_least(const Json& j, const std::string& path, Real lower,
                                 bool strict) const {
        CAUSTICS_TRY_ASSIGN(const Real v, number(j, path));
        if (strict ? !(v > lower) : !(v >= lower))
            return error(path, "must be " + std::string(strict ? "> " : ">= ") +
                                   format_real(lower) + " (got " + format_real(v) + ")");
        return v;
    }
    static std::string format_real(Real v) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.17g", v);
        return buf;
    }
    // Integers may be written as 512 or 512.0; the range is [lower, upper].
    Result<std::int64_t> integer(const Json& j, const std::string& path,
                                 std::int64_t lower, std::int64_t upper) const {
        CAUSTICS_TRY_ASSIGN(const Real v, number(j, path));
        std::int64_t value = 0;
        if (j.is_number_integer() && !j.is_number_unsigned()) {
            value = j.get<std::int64_t>();
        } else if (j.is_number_unsigned()) {
            const std::uint64_t u = j.get<std::uint64_t>();
            if (u > static_cast<std::uint64_t>(upper))
                return error(path, "must be an integer in [" + std::to_string(lower) +
                                       ", " + std::to_string(upper) + "] (got " +
                                       std::to_string(u) + ")");
            value = static_cast<std::int64_t>(u);
        } else {
            if (std::floor(v) != v)
                return error(path, "expected an integer, got " + format_real(v));
            if (std::abs(v) > 9.0e15)  // beyond the exact doubles: said as the range
                return error(path, "must be an integer in [" + std::to_string(lower) +
                                       ", " + std::to_string(upper) + "] (got " +
                                       format_real(v) + ")");
            value = static_cast<std::int64_t>(v);
        }
        if (value < lower || value > upper)  // a negative value is said to be one
            return error(path, "must be an integer in [" + std::to_string(lower) + ", " +
                                   std::to_string(upper) + "] (got " +
                                   std::to_string(value) +
                                   (value < 0 && lower >= 0 ? ", negative" : "") + ")");
        return value;
    }
    Result<Vec3> vec3(const Json& j, const std::string& path) const {
        if (!j.is_array() || j.size() != 3)
            return error(path,
                         std::string("expected an array of 3 numbers, got ") +
                             (j.is_array() ? "an array of " + std::to_string(j.size())
                                           : std::string(type_name(j))));
        Vec3 v(0.0);
        for (std::size_t k = 0; k < 3; ++k) {
            CAUSTICS_TRY_ASSIGN(v[static_cast<int>(k)], number(j[k], index(path, k)));
        }
        return v;
    }
    Result<Vec3> vec3_at_least(const Json& j, const std::string& path, Real lower,
                               bool strict) const {
        CAUSTICS_TRY_ASSIGN(const Vec3 v, vec3(j, path));
        for (std::size_t k = 0; k < 3; ++k) {
            CAUSTICS_TRY(number_at_least(j[k], index(path, k), lower, strict));
        }
        return v;
    }
    Result<std::string> string(const Json& j, const std::string& path) const {
        if (!j.is_string())
            return error(path, std::string("expected a string, got ") + type_name(j));
        return j.get<std::string>();
    }
    Result<bool> boolean(const Json& j, const std::string& path) const {
        if (!j.is_boolean())
            return error(path,
                         std::string("expected true or false, got ") + type_name(j));
        return j.get<bool>();
    }

    // ---- sections -------------------------------------------------------------------
    Result<void> parse_root(const Json& root) {
        CAUSTICS_TRY(expect_object(root, ""));
        CAUSTICS_TRY(check_keys(root, "",
                                {"format", "camera", "lights", "materials", "objects",
                                 "caustics", "render"}));
        CAUSTICS_TRY_ASSIGN(const Json* format, require(root, "", "format"));
        CAUSTICS_TRY_ASSIGN(const std::string f, string(*format, "format"));
        if (f != k_scene_format)
            return error("format", "unsupported format \"" + excerpt(f) + "\" (expected \"" +
                                       std::string(k_scene_format) + "\")");
        if (const Json* camera = optional(root, "camera"))
            CAUSTICS_TRY(parse_camera(*camera));
        CAUSTICS_TRY_ASSIGN(const Json* lights, require(root, "", "lights"));
        CAUSTICS_TRY(parse_lights(*lights));
        CAUSTICS_TRY_ASSIGN(const Json* materials, require(root, "", "materials"));
        CAUSTICS_TRY(parse_materials(*materials));
        CAUSTICS_TRY_ASSIGN(const Json* objects, require(root, "", "objects"));
        if (const Json* caustics = optional(root, "caustics"))
            CAUSTICS_TRY(parse_caustics(*caustics));
        if (const Json* render = optional(root, "render"))
            CAUSTICS_TRY(parse_render(*render));
        CAUSTICS_TRY(parse_objects(*objects));
        finish();
        return {};
    }

    Result<void> parse_camera(const Json& j) {
        const std::string p = "camera";
        CAUSTICS_TRY(expect_object(j, p));
        CAUSTICS_TRY(check_keys(
            j, p, {"eye", "target", "up", "fov_deg", "fov_axis", "width", "height"}));
        Camera& c = m_scene.camera;
        c.specified = true;
        if (const Json* v = optional(j, "eye")) {
            CAUSTICS_TRY_ASSIGN(c.eye, vec3(*v, join(p, "eye")));
        }
        if (const Json* v = optional(j, "target")) {
            CAUSTICS_TRY_ASSIGN(c.target, vec3(*v, join(p, "target")));
        }
        if (const Json* v = optional(j, "up")) {
            CAUSTICS_TRY_ASSIGN(c.up, vec3(*v, join(p, "up")));
        }
        if (const Json* v = optional(j, "fov_deg")) {
            CAUSTICS_TRY_ASSIGN(c.fov_deg,
                                number_at_least(*v, join(p, "fov_deg"), 0.0, true));
            if (!(c.fov_deg < 180.0))
                return error(join(p, "fov_deg"),
                             "must be < 180 (got " + format_real(c.fov_deg) + ")");
        }
        if (const Json* v = optional(j, "fov_axis")) {
            CAUSTICS_TRY_ASSIGN(const std::string axis, string(*v, join(p, "fov_axis")));
            if (axis == "x")
                c.fov_axis = FovAxis::x;
            else if (axis == "y")
                c.fov_axis = FovAxis::y;
            else
                return error(join(p, "fov_axis"),
                             "expected \"x\" or \"y\", got \"" + excerpt(axis) + "\"");
        }
        if (const Json* v = optional(j, "width")) {
            CAUSTICS_TRY_ASSIGN(const auto w, integer(*v, join(p, "width"), 1, 1 << 16));
            c.width = static_cast<int>(w);
        }
        if (const Json* v = optional(j, "height")) {
            CAUSTICS_TRY_ASSIGN(const auto h, integer(*v, join(p, "height"), 1, 1 << 16));
            c.height = static_cast<int>(h);
        }
        if (std::int64_t{c.width} * c.height > k_max_image_pixels)
            return error(p, "width x height = " + std::to_string(c.width) + " x " +
                                std::to_string(c.height) + " = " +
                                std::to_string(std::int64_t{c.width} * c.height) +
                                " pixels exceeds the limit of " +
                                std::to_string(k_max_image_pixels) +
                                " (2^25, about 5 GiB of render memory; docs/SCENE.md)");
        const Vec3 view = c.target - c.eye;
        if (!(glm::length(view) > 0.0))
            return error(p, "eye and target coincide");
        if (!(glm::length(glm::cross(view, c.up)) >
              1e-12 * glm::length(view) * glm::length(c.up)))
            return error(join(p, "up"), "up is zero or parallel to the view direction");
        return {};
    }

    Result<void> parse_lights(const Json& j) {
        if (!j.is_array())
            return error("lights", std::string("expected an array, got ") + type_name(j));
        if (j.empty())
            return error("lights", "no lights (at least one light is required)");
        for (std::size_t i = 0; i < j.size(); ++i) {
            const std::string p = index("lights", i);
            const Json& l = j[i];
            CAUSTICS_TRY(expect_object(l, p));
            CAUSTICS_TRY_ASSIGN(const Json* type, require(l, p, "type"));
            CAUSTICS_TRY_ASSIGN(const std::string t, string(*type, join(p, "type")));
            if (t == "quad" || t == "sphere") {
                CAUSTICS_TRY(parse_area_light(l, p, t == "quad"));
                continue;
            }
            if (t != "point")
                return error(join(p, "type"), "unsupported light type \"" + excerpt(t) +
                                                  "\" (\"point\", \"quad\" or \"sphere\")");
            CAUSTICS_TRY(check_keys(l, p, {"type", "position", "intensity"}));
            PointLight light;
            CAUSTICS_TRY_ASSIGN(const Json* pos, require(l, p, "position"));
            CAUSTICS_TRY_ASSIGN(light.position, vec3(*pos, join(p, "position")));
            if (!within_coordinate_limit(light.position))
                return error(join(p, "position"), coordinate_limit_message());
            CAUSTICS_TRY_ASSIGN(const Json* intensity, require(l, p, "intensity"));
            CAUSTICS_TRY_ASSIGN(
                light.intensity,
                vec3_at_least(*intensity, join(p, "intensity"), 0.0, false));
            if (light.intensity == Vec3(0.0))
                warn(join(p, "intensity"), "light has zero intensity");
            m_scene.lights.push_back(light);
        }
        return {};
    }

    // {"type": "quad", "origin", "edge_u", "edge_v", "radiance"} or {"type": "sphere",
    // "center", "radius", "radiance"} (scene.h AreaLight).
    Result<void> parse_area_light(const Json& l, const std::string& p, bool is_quad) {
        AreaLight light;
        if (is_quad) {
            CAUSTICS_TRY(check_keys(l, p, {"type", "origin", "edge_u", "edge_v", "radiance"}));
            light.shape = AreaLightShape::quad;
            CAUSTICS_TRY_ASSIGN(const Json* origin, require(l, p, "origin"));
            CAUSTICS_TRY_ASSIGN(light.quad.origin, vec3(*origin, join(p, "origin")));
            CAUSTICS_TRY_ASSIGN(const Json* eu, require(l, p, "edge_u"));
            CAUSTICS_TRY_ASSIGN(light.quad.edge_u, vec3(*eu, join(p, "edge_u")));
            CAUSTICS_TRY_ASSIGN(const Json* ev, require(l, p, "edge_v"));
            CAUSTICS_TRY_ASSIGN(light.quad.edge_v, vec3(*ev, join(p, "edge_v")));
            if (!within_coordinate_limit(light.quad.origin) ||
                !within_coordinate_limit(light.quad.edge_u) ||
                !within_coordinate_limit(light.quad.edge_v))
                return error(p, "origin or edge is " + coordinate_limit_message());
            if (light.quad.is_degenerate())
                return error(p, "zero-area quad light (edge_u x edge_v is zero or nearly so)");
        } else {
            CAUSTICS_TRY(check_keys(l, p, {"type", "center", "radius", "radiance"}));
            light.shape = AreaLightShape::sphere;
            CAUSTICS_TRY_ASSIGN(const Json* center, require(l, p, "center"));
            CAUSTICS_TRY_ASSIGN(light.center, vec3(*center, join(p, "center")));
            if (!within_coordinate_limit(light.center))
                return error(join(p, "center"), coordinate_limit_message());
            CAUSTICS_TRY_ASSIGN(const Json* radius, require(l, p, "radius"));
            CAUSTICS_TRY_ASSIGN(light.radius,
                                number_at_least(*radius, join(p, "radius"), 0.0, true));
            if (!within_coordinate_limit(Vec3(light.radius)) ||
                !(light.radius > 1e-12 * std::max(1.0, glm::length(light.center))))
                return error(join(p, "radius"),
                             "must be > 1e-12 x max(1, |center|) and within the coordinate "
                             "limit (got " + format_real(light.radius) + ")");
        }
        CAUSTICS_TRY_ASSIGN(const Json* radiance, require(l, p, "radiance"));
        CAUSTICS_TRY_ASSIGN(light.radiance,
                            vec3_at_least(*radiance, join(p, "radiance"), 0.0, false));
        if (light.radiance == Vec3(0.0))
            warn(join(p, "radiance"), "light has zero radiance");
        m_scene.area_lights.push_back(light);
        return {};
    }

    Result<void> parse_materials(const Json& j) {
        if (!j.is_object())
            return error("materials",
                         std::string("expected an object, got ") + type_name(j));
        for (const auto &[name, m] : j.items()) {
            const std::string p = join("materials", excerpt(name));
            if (name.empty())
                return error("materials", "empty material name");
            CAUSTICS_TRY(expect_object(m, p));
            CAUSTICS_TRY_ASSIGN(const Json* type, require(m, p, "type"));
            CAUSTICS_TRY_ASSIGN(const std::string t, string(*type, join(p, "type")));
            Material mat;
            mat.name = name;
            if (t == "diffuse") {
                mat.type = MaterialType::diffuse;
                CAUSTICS_TRY(check_keys(m, p, {"type", "albedo"}));
                CAUSTICS_TRY_ASSIGN(const Json* albedo, require(m, p, "albedo"));
                CAUSTICS_TRY_ASSIGN(
                    mat.albedo, vec3_at_least(*albedo, join(p, "albedo"), 0.0, false));
                for (int k = 0; k < 3; ++k)
                    if (mat.albedo[k] > 1.0)
                        return error(
                            index(join(p, "albedo"), static_cast<std::size_t>(k)),
                            "must be <= 1 (got " + format_real(mat.albedo[k]) + ")");
            } else if (t == "conductor") {
                mat.type = MaterialType::conductor;
                CAUSTICS_TRY(check_keys(m, p, {"type", "eta", "k"}));
                CAUSTICS_TRY_ASSIGN(const Json* eta, require(m, p, "eta"));
                CAUSTICS_TRY_ASSIGN(mat.eta,
                                    vec3_at_least(*eta, join(p, "eta"), 0.0, true));
                CAUSTICS_TRY_ASSIGN(const Json* k, require(m, p, "k"));
                CAUSTICS_TRY_ASSIGN(mat.k, vec3_at_least(*k, join(p, "k"), 0.0, false));
            } else if (t == "dielectric") {
                mat.type = MaterialType::dielectric;
                CAUSTICS_TRY(check_keys(m, p, {"type", "ior"}));
                CAUSTICS_TRY_ASSIGN(const Json* ior, require(m, p, "ior"));
                CAUSTICS_TRY_ASSIGN(mat.ior,
                                    number_at_least(*ior, join(p, "ior"), 0.0, true));
            } else {
                return error(join(p, "type"),
                             "unknown material type \"" + excerpt(t) +
                                 "\" (expected diffuse, conductor or dielectric)");
            }
            m_scene.materials.push_back(mat);
        }
        return {};
    }

    Result<void> parse_caustics(const Json& j) {
        const std::string p = "caustics";
        CAUSTICS_TRY(expect_object(j, p));
        CAUSTICS_TRY(check_keys(
            j, p,
            {"effects", "grid_resolution", "alpha", "sigma", "min_box", "tolerance"}));
        CausticsParams& c = m_scene.caustics;
        if (const Json* e = optional(j, "effects")) {
            const std::string ep = join(p, "effects");
            if (e->is_string()) {
                if (e->get<std::string>() != "auto")
                    return error(ep,
                                 "expected \"auto\" or a list of chain names, got \"" +
                                     excerpt(e->get<std::string>()) + "\"");
                c.effects_auto = true;
            } else if (e->is_array()) {
                c.effects_auto = false;
                for (std::size_t i = 0; i < e->size(); ++i) {
                    CAUSTICS_TRY_ASSIGN(const std::string name,
                                        string((*e)[i], index(ep, i)));
                    const std::optional<Chain> chain = parse_chain(name);
                    if (!chain)
                        return error(index(ep, i),
                                     "unknown chain \"" + excerpt(name) +
                                         "\" (expected R, T, RR, RT, TR or TT)");
                    for (Chain seen : c.explicit_effects)
                        if (seen == *chain)
                            return error(index(ep, i),
                                         "duplicate chain \"" + name + "\"");
                    c.explicit_effects.push_back(*chain);
                }
            } else {
                return error(ep,
                             std::string("expected \"auto\" or a list of chain names, "
                                         "got ") +
                                 type_name(*e));
            }
        }
        if (const Json* v = optional(j, "grid_resolution")) {
            CAUSTICS_TRY_ASSIGN(const auto res,
                                integer(*v, join(p, "grid_resolution"), 1, 16384));
            c.grid_resolution = static_cast<int>(res);
        }
        // The scene-settable bound parameters (bounds::for_each_bound_param's scene_field)
        // follow the service's rules (bounds::check_bound_params).
        Result<void> read;
        const bounds::BoundParams defaults;
        bounds::for_each_bound_param(defaults, [&](const bounds::BoundParamInfo& info,
                                                   const auto &) {
            if (!read || !info.scene_field)
                return;
            if (const Json* v = optional(j, info.name)) {
                auto value = number(*v, join(p, info.name));
                if (!value)
                    read = tl::unexpected(value.error());
                else
                    c.*info.scene_field = *value;
            }
        });
        CAUSTICS_TRY(read);
        if (const auto problem = bounds::check_bound_params(bounds::bound_params_of(m_scene))) {
            Real got = 0.0;
            bounds::for_each_bound_param(defaults, [&](const bounds::BoundParamInfo& info,
                                                       const auto &) {
                if (info.scene_field && problem->field == info.name)
                    got = c.*info.scene_field;
            });
            return error(join(p, problem->field),
                         problem->rule + " (got " + format_real(got) + ")");
        }
        return {};
    }

    Result<void> parse_render(const Json& j) {
        const std::string p = "render";
        CAUSTICS_TRY(expect_object(j, p));
        CAUSTICS_TRY(check_keys(j, p, {"mode", "spp", "gamma", "seed"}));
        RenderParams& r = m_scene.render;
        if (const Json* v = optional(j, "mode")) {
            const std::string mp = join(p, "mode");
            CAUSTICS_TRY_ASSIGN(r.mode, string(*v, mp));
            if (r.mode != "auto" && r.mode != "bounded" && r.mode != "enumerate" &&
                r.mode != "lighttrace")
                return error(mp, "expected \"auto\", \"bounded\", \"enumerate\" or "
                                 "\"lighttrace\", got \"" + excerpt(r.mode) + "\"");
        }
        if (const Json* v = optional(j, "spp")) {
            CAUSTICS_TRY_ASSIGN(const auto spp, integer(*v, join(p, "spp"), 1, 1 << 24));
            r.spp = static_cast<int>(spp);
        }
        if (const Json* v = optional(j, "gamma")) {
            CAUSTICS_TRY_ASSIGN(r.gamma,
                                number_at_least(*v, join(p, "gamma"), 0.0, true));
        }
        if (const Json* v = optional(j, "seed")) {
            // Any 64-bit unsigned value; written with a fraction or exponent (3.0, 1e3)
            // only up to 2^53, where doubles are exact.
            const std::string sp = join(p, "seed");
            const std::string range = "must be an integer in [0, 18446744073709551615]";
            if (v->is_number_unsigned()) {
                r.seed = v->get<std::uint64_t>();
            } else if (v->is_number_integer()) {  // negative (nlohmann: signed)
                return error(sp, range + " (got " + std::to_string(v->get<std::int64_t>()) +
                                     ", negative)");
            } else {
                CAUSTICS_TRY_ASSIGN(const Real x, number(*v, sp));
                if (!(x >= 0.0) || std::floor(x) != x || x > 9007199254740992.0)
                    return error(sp, range + " (got " + format_real(x) +
                                         (x < 0.0 ? ", negative" : "") +
                                         "; above 2^53 write the digits without a "
                                         "fraction or exponent)");
                r.seed = static_cast<std::uint64_t>(x);
            }
        }
        return {};
    }

    // Largest magnitude of a scale factor or a linear matrix entry (and 1 / it the
    // smallest scale): (1e100)^3 stays finite, so the invertibility test cannot overflow.
    static constexpr Real k_max_linear = 1e100;

    // "transform": {"matrix": [16]} | {"scale", "rotate_deg", "translate"} (S, then R,
    // then T).
    Result<geometry::Transform> parse_transform(const Json& j, const std::string& p) {
        CAUSTICS_TRY(expect_object(j, p));
        CAUSTICS_TRY(check_keys(j, p, {"translate", "scale", "rotate_deg", "matrix"}));
        geometry::Transform t;
        if (const Json* m = optional(j, "matrix")) {
            const std::string mp = join(p, "matrix");
            if (j.size() != 1)
                return error(mp, "\"matrix\" cannot be combined with translate, scale or "
                                 "rotate_deg");
            if (!m->is_array() || m->size() != 16)
                return error(mp, "expected an array of 16 numbers (4x4, row-major)");
            Real rows[4][4];
            for (std::size_t k = 0; k < 16; ++k) {
                CAUSTICS_TRY_ASSIGN(rows[k / 4][k % 4], number((*m)[k], index(mp, k)));
                if (k < 12 && k % 4 != 3 && std::abs(rows[k / 4][k % 4]) > k_max_linear)
                    return error(index(mp, k), "a linear entry must have a magnitude <= " +
                                                   format_real(k_max_linear) + " (got " +
                                                   format_real(rows[k / 4][k % 4]) + ")");
            }
            if (rows[3][0] != 0.0 || rows[3][1] != 0.0 || rows[3][2] != 0.0 ||
                rows[3][3] != 1.0)
                return error(mp, "not affine: the last row must be 0 0 0 1");
            t = geometry::Transform::from_rows(rows);
        } else {
            geometry::Transform s, r, tr;
            if (const Json* v = optional(j, "scale")) {
                const std::string sp = join(p, "scale");
                Vec3 scale(1.0);
                if (v->is_number()) {
                    CAUSTICS_TRY_ASSIGN(const Real k, number(*v, sp));
                    scale = Vec3(k);
                } else {
                    CAUSTICS_TRY_ASSIGN(scale, vec3(*v, sp));
                }
                if (scale.x == 0.0 || scale.y == 0.0 || scale.z == 0.0)
                    return error(sp, "scale factors must be non-zero");
                for (int k = 0; k < 3; ++k)
                    if (!(std::abs(scale[k]) >= 1.0 / k_max_linear &&
                          std::abs(scale[k]) <= k_max_linear))
                        return error(sp, "scale factors must have a magnitude in [" +
                                             format_real(1.0 / k_max_linear) + ", " +
                                             format_real(k_max_linear) + "] (got " +
                                             format_real(scale[k]) + ")");
                s = geometry::Transform::scale(scale);
            }
            if (const Json* v = optional(j, "rotate_deg")) {
                const std::string rp = join(p, "rotate_deg");
                CAUSTICS_TRY(expect_object(*v, rp));
                CAUSTICS_TRY(check_keys(*v, rp, {"axis", "angle"}));
                CAUSTICS_TRY_ASSIGN(const Json* axis_j, require(*v, rp, "axis"));
                CAUSTICS_TRY_ASSIGN(const Vec3 axis, vec3(*axis_j, join(rp, "axis")));
                if (!(glm::length(axis) > 0.0))
                    return error(join(rp, "axis"), "rotation axis is zero");
                CAUSTICS_TRY_ASSIGN(const Json* angle_j, require(*v, rp, "angle"));
                CAUSTICS_TRY_ASSIGN(const Real angle,
                                    number(*angle_j, join(rp, "angle")));
                r = geometry::Transform::rotate_deg(axis, angle);
            }
            if (const Json* v = optional(j, "translate")) {
                CAUSTICS_TRY_ASSIGN(const Vec3 offset, vec3(*v, join(p, "translate")));
                tr = geometry::Transform::translate(offset);
            }
            t = tr * r * s;
        }
        if (!t.is_invertible())
            return error(p, "singular transform (the 3x3 part is not invertible)");
        if (t.determinant() < 0.0)
            warn(p, "transform mirrors (negative determinant): triangle winding is "
                    "reversed relative to the shading normals");
        return t;
    }

    Result<geometry::Mesh> load_mesh(const std::string& source, const std::string& p,
                                     fs::path& resolved) {
        fs::path path(source);
        resolved =
            (path.is_absolute() ? path : m_scene.base_dir / path).lexically_normal();
        const std::string key = resolved.string();
        const auto cached = m_mesh_cache.find(key);
        if (cached != m_mesh_cache.end())
            return cached->second;
        auto text = read_text_file(resolved, "mesh file");
        if (!text)
            return error(p, text.error().message, text.error().code);
        auto mesh = parse_obj(*text, key);
        if (!mesh)
            return error(p, mesh.error().message, mesh.error().code);
        m_mesh_cache.emplace(key, *mesh);
        return std::move(*mesh);
    }

    Result<void> parse_objects(const Json& j) {
        if (!j.is_array())
            return error("objects",
                         std::string("expected an array, got ") + type_name(j));
        if (j.empty())
            return error("objects", "scene has no objects");
        for (std::size_t i = 0; i < j.size(); ++i)
            CAUSTICS_TRY(parse_object(j[i], i));
        return {};
    }

    static geometry::Mesh quad_mesh(const geometry::Receiver& q, std::string name) {
        geometry::Mesh m;
        m.name = std::move(name);
        m.positions = {q.origin, q.origin + q.edge_u, q.origin + q.edge_u + q.edge_v,
                       q.origin + q.edge_v};
        m.triangles = {{0, 1, 2}, {0, 2, 3}};
        const Vec3 n = q.normal();
        m.corner_normals = {{n, n, n}, {n, n, n}};
        geometry::update_degenerate_flags(m);
        return m;
    }

    Result<void> parse_object(const Json& o, std::size_t i) {
        const std::string p = index("objects", i);
        CAUSTICS_TRY(expect_object(o, p));
        CAUSTICS_TRY(check_keys(
            o, p, {"mesh", "quad", "material", "receiver", "two_sided", "transform"}));
        Object obj;
        const Json* mesh_j = optional(o, "mesh");
        const Json* quad_j = optional(o, "quad");
        if ((mesh_j != nullptr) == (quad_j != nullptr))
            return error(p, "an object needs exactly one of \"mesh\" or \"quad\"");

        CAUSTICS_TRY_ASSIGN(const Json* material_j, require(o, p, "material"));
        CAUSTICS_TRY_ASSIGN(const std::string material,
                            string(*material_j, join(p, "material")));
        bool found = false;
        for (std::size_t m = 0; m < m_scene.materials.size(); ++m)
            if (m_scene.materials[m].name == material) {
                obj.material = m;
                found = true;
            }
        if (!found) {
            std::string known;
            for (const Material& m : m_scene.materials)
                known += (known.empty() ? "" : ", ") + excerpt(m.name);
            return error(join(p, "material"),
                         "unknown material \"" + excerpt(material) +
                             "\" (defined: " + (known.empty() ? "none" : known) + ")");
        }
        m_used_materials.insert(obj.material);
        if (const Json* v = optional(o, "receiver")) {
            CAUSTICS_TRY_ASSIGN(obj.receiver, boolean(*v, join(p, "receiver")));
        }
        if (const Json* v = optional(o, "two_sided")) {
            CAUSTICS_TRY_ASSIGN(obj.two_sided, boolean(*v, join(p, "two_sided")));
        }
        if (const Json* v = optional(o, "transform")) {
            CAUSTICS_TRY_ASSIGN(obj.transform, parse_transform(*v, join(p, "transform")));
        }

        geometry::Mesh mesh;
        if (mesh_j) {
            obj.kind = ObjectKind::mesh;
            CAUSTICS_TRY_ASSIGN(obj.mesh_source, string(*mesh_j, join(p, "mesh")));
            if (obj.mesh_source.empty())
                return error(join(p, "mesh"), "empty mesh path");
            if (obj.receiver)
                return error(join(p, "receiver"),
                             "only quads can be receivers (this object is a mesh)");
            CAUSTICS_TRY_ASSIGN(
                mesh, load_mesh(obj.mesh_source, join(p, "mesh"), obj.mesh_path));
            geometry::apply_transform(mesh, obj.transform);
            for (std::size_t v = 0; v < mesh.positions.size(); ++v)
                if (!within_coordinate_limit(mesh.positions[v]))
                    return error(join(p, "mesh"), "vertex " + std::to_string(v + 1) +
                                                      " (after the transform) is " +
                                                      coordinate_limit_message());
            for (const std::string& w : mesh_warnings(mesh))
                warn(join(p, "mesh"), w);
        } else {
            obj.kind = ObjectKind::quad;
            const std::string qp = join(p, "quad");
            CAUSTICS_TRY(expect_object(*quad_j, qp));
            CAUSTICS_TRY(check_keys(*quad_j, qp, {"origin", "edge_u", "edge_v"}));
            geometry::Receiver q;
            CAUSTICS_TRY_ASSIGN(const Json* origin, require(*quad_j, qp, "origin"));
            CAUSTICS_TRY_ASSIGN(q.origin, vec3(*origin, join(qp, "origin")));
            CAUSTICS_TRY_ASSIGN(const Json* eu, require(*quad_j, qp, "edge_u"));
            CAUSTICS_TRY_ASSIGN(q.edge_u, vec3(*eu, join(qp, "edge_u")));
            CAUSTICS_TRY_ASSIGN(const Json* ev, require(*quad_j, qp, "edge_v"));
            CAUSTICS_TRY_ASSIGN(q.edge_v, vec3(*ev, join(qp, "edge_v")));
            q.origin = obj.transform.apply_point(q.origin);
            q.edge_u = obj.transform.apply_vector(q.edge_u);
            q.edge_v = obj.transform.apply_vector(q.edge_v);
            if (!within_coordinate_limit(q.origin) || !within_coordinate_limit(q.edge_u) ||
                !within_coordinate_limit(q.edge_v))
                return error(qp, "origin or edge (after the transform) is " +
                                     coordinate_limit_message());
            if (q.is_degenerate())
                return error(qp, "zero-area quad (edge_u x edge_v is zero or nearly so)");
            obj.quad = q;
            mesh = quad_mesh(q, m_file + " " + qp);
            if (obj.receiver) {
                const Material& mat = m_scene.materials[obj.material];
                if (mat.type != MaterialType::diffuse)
                    return error(join(p, "material"), "receiver material \"" + excerpt(mat.name) +
                                                          "\" must be diffuse");
                obj.receiver_index = static_cast<int>(m_scene.receivers.size());
                m_scene.receivers.push_back(
                    SceneReceiver{i, q, obj.material, obj.two_sided});
            }
        }
        m_scene.counters.degenerate_triangles += mesh.stats.degenerate_triangles;
        m_scene.counters.faces_without_normals += mesh.stats.faces_without_normals;
        m_scene.counters.zero_length_normals += mesh.stats.zero_length_normals;
        if (mesh.usable_triangle_count() == 0)
            warn(p, "every triangle of this object is degenerate; it is ignored");
        obj.mesh_index = m_scene.meshes.size();
        m_scene.meshes.push_back(std::move(mesh));
        m_scene.objects.push_back(std::move(obj));
        return {};
    }

    void finish() {
        for (std::size_t m = 0; m < m_scene.materials.size(); ++m)
            if (!m_used_materials.contains(m))
                warn(join("materials", excerpt(m_scene.materials[m].name)),
                     "material is not used by any object");
        if (m_scene.receivers.empty())
            warn("objects", "no receiver (\"receiver\": true): no caustics are computed");
        m_scene.effects =
            m_scene.caustics.effects_auto
                ? analyze_effects(m_scene)
                : explicit_effects(m_scene, m_scene.caustics.explicit_effects);
        for (const std::string& note : m_scene.effects.notes)
            if (!m_scene.caustics.effects_auto)
                warn("caustics.effects", note);
    }

    std::string m_file;
    Scene m_scene;
    std::map<std::string, geometry::Mesh> m_mesh_cache;  // parsed, untransformed
    std::set<std::size_t> m_used_materials;
};

}  // namespace

Result<Scene> parse_scene(std::string_view json_text,
                          const std::filesystem::path& base_dir,
                          std::string_view display_name) {
    SceneParser parser(base_dir, display_name);
    return parser.parse(json_text);
}

Result<Scene> load_scene(const std::filesystem::path& path) {
    auto text = read_text_file(path, "scene file");
    if (!text)
        return tl::unexpected(text.error());
    const fs::path base = path.has_parent_path() ? path.parent_path() : fs::path(".");
    return parse_scene(*text, base, path.string());
}

}  // namespace caustics::scene
