// SPDX-License-Identifier: Apache-2.0
// OBJ parser: a line-oriented reader that reports the file and line of every error.
#include "common/scene/obj_loader.h"

#include "common/util/excerpt.h"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

namespace caustics::scene {

namespace {

// Returns the plural of a kind of OBJ element ("vertex" -> "vertices", "normal" -> "normals").
std::string plural(std::string_view kind) {
    return kind == "vertex" ? std::string("vertices") : std::string(kind) + "s";
}

using geometry::Mesh;

// One input line split into whitespace-separated tokens.
std::vector<std::string_view> split_tokens(std::string_view line) {
    std::vector<std::string_view> tokens;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r' ||
                                   line[i] == '\f' || line[i] == '\v'))
            ++i;
        std::size_t j = i;
        while (j < line.size() &&
               !(line[j] == ' ' || line[j] == '\t' || line[j] == '\r' ||
                 line[j] == '\f' || line[j] == '\v'))
            ++j;
        if (j > i)
            tokens.push_back(line.substr(i, j - i));
        i = j;
    }
    return tokens;
}

class ObjParser {
public:
    explicit ObjParser(std::string_view display_name) : m_name(display_name) {}

    Result<Mesh> parse(std::string_view text) {
        m_mesh.name = std::string(m_name);
        std::size_t start = 0;
        while (start <= text.size()) {
            ++m_line;
            std::size_t end = text.find('\n', start);
            if (end == std::string_view::npos)
                end = text.size();
            std::string_view line = text.substr(start, end - start);
            const std::size_t hash = line.find('#');
            if (hash != std::string_view::npos)
                line = line.substr(0, hash);
            CAUSTICS_TRY(parse_line(line));
            if (end == text.size())
                break;
            start = end + 1;
        }
        if (m_mesh.triangles.empty())
            return fail(ErrorCode::invalid_argument,
                        std::string(m_name) + ": no faces (the mesh has no triangles)");
        geometry::update_degenerate_flags(m_mesh);
        geometry::finalize_normals(m_mesh, m_missing);
        m_mesh.stats.faces_without_normals = m_faces_without_normals;
        return std::move(m_mesh);
    }

private:
    tl::unexpected<Error> error(const std::string &what) const {
        return fail(ErrorCode::invalid_argument,
                    std::string(m_name) + ":" + std::to_string(m_line) + ": " + what);
    }

    Result<Real> parse_real(std::string_view token, std::string_view field) const {
        std::string_view s = token;
        if (!s.empty() && s.front() == '+')
            s.remove_prefix(1);
        Real value = 0.0;
        const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
        if (ec == std::errc::result_out_of_range)
            return error(std::string(field) + ": number \"" + excerpt(token) +
                         "\" is out of the range of a double");
        if (ec != std::errc() || ptr != s.data() + s.size() || s.empty())
            return error(std::string(field) + ": \"" + excerpt(token) +
                         "\" is not a number");
        if (!std::isfinite(value))
            return error(std::string(field) + ": non-finite value \"" +
                         excerpt(token) + "\"");
        return value;
    }

    Result<Vec3> parse_vec3(const std::vector<std::string_view> &tokens,
                            std::string_view field) const {
        Vec3 v(0.0);
        for (int k = 0; k < 3; ++k) {
            CAUSTICS_TRY_ASSIGN(
                v[k], parse_real(tokens[static_cast<std::size_t>(k) + 1], field));
        }
        return v;
    }

    // Resolves one OBJ index (1-based, or negative relative to `count` defined so far) to
    // a 0-based index.
    Result<std::uint32_t> parse_index(std::string_view text, std::size_t count,
                                      std::string_view kind,
                                      std::string_view corner) const {
        long long value = 0;
        const auto [ptr, ec] =
            std::from_chars(text.data(), text.data() + text.size(), value);
        if (text.empty() || ec != std::errc() || ptr != text.data() + text.size())
            return error("bad " + std::string(kind) + " index \"" + excerpt(text) +
                         "\" in face corner \"" + excerpt(corner) +
                         "\" (not an integer)");
        if (value == 0)
            return error("bad " + std::string(kind) + " index 0 in face corner \"" +
                         excerpt(corner) + "\" (OBJ indices start at 1)");
        const long long n = static_cast<long long>(count);
        const long long resolved = value > 0 ? value - 1 : n + value;
        if (resolved < 0 || resolved >= n)
            return error(std::string(kind) + " index " + std::to_string(value) +
                         " in face corner \"" + excerpt(corner) +
                         "\" is out of range (" + std::to_string(count) + " " +
                         plural(kind) + " defined so far)");
        return static_cast<std::uint32_t>(resolved);
    }

    struct Corner {
        std::uint32_t position = 0;
        bool has_normal = false;
        std::uint32_t normal = 0;
    };

    Result<Corner> parse_corner(std::string_view token) const {
        Corner c;
        const std::size_t s1 = token.find('/');
        const std::string_view vtext = token.substr(0, s1);
        CAUSTICS_TRY_ASSIGN(c.position,
                            parse_index(vtext, m_mesh.positions.size(), "vertex", token));
        if (s1 == std::string_view::npos)
            return c;
        const std::string_view rest = token.substr(s1 + 1);
        const std::size_t s2 = rest.find('/');
        const std::string_view ttext = rest.substr(0, s2);
        if (!ttext.empty()) {
            CAUSTICS_TRY(
                parse_index(ttext, m_texcoord_count, "texture coordinate", token));
        }
        if (s2 == std::string_view::npos)
            return c;
        const std::string_view ntext = rest.substr(s2 + 1);
        if (ntext.find('/') != std::string_view::npos)
            return error("bad face corner \"" + excerpt(token) +
                         "\" (expected a, a/b, a//c or a/b/c)");
        if (ntext.empty()) {
            if (ttext.empty())
                return error("bad face corner \"" + excerpt(token) +
                             "\" (expected a, a/b, a//c or a/b/c)");
            return c;  // "a/b/" : no normal
        }
        CAUSTICS_TRY_ASSIGN(c.normal,
                            parse_index(ntext, m_normals.size(), "normal", token));
        c.has_normal = true;
        return c;
    }

    Result<void> parse_face(const std::vector<std::string_view> &tokens) {
        if (tokens.size() < 4)
            return error("face with " + std::to_string(tokens.size() - 1) +
                         " vertices (at least 3 are needed)");
        std::vector<Corner> corners;
        corners.reserve(tokens.size() - 1);
        bool lacks_normal = false;
        for (std::size_t k = 1; k < tokens.size(); ++k) {
            CAUSTICS_TRY_ASSIGN(Corner c, parse_corner(tokens[k]));
            lacks_normal = lacks_normal || !c.has_normal;
            corners.push_back(c);
        }
        if (m_mesh.triangles.size() + (corners.size() - 2) >
            std::numeric_limits<std::uint32_t>::max())
            return error("too many triangles (triangle ids are 32-bit)");
        if (lacks_normal)
            ++m_faces_without_normals;
        // Fan triangulation: (c0, c_k, c_{k+1}) for k = 1 .. n-2 (CONTRACT.md).
        for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
            const Corner *tri[3] = {&corners[0], &corners[k], &corners[k + 1]};
            std::array<std::uint32_t, 3> indices{};
            std::array<Vec3, 3> normals{Vec3(0.0), Vec3(0.0), Vec3(0.0)};
            std::array<bool, 3> missing{false, false, false};
            for (std::size_t c = 0; c < 3; ++c) {
                indices[c] = tri[c]->position;
                if (tri[c]->has_normal)
                    normals[c] = m_normals[tri[c]->normal];
                else
                    missing[c] = true;
            }
            m_mesh.triangles.push_back(indices);
            m_mesh.corner_normals.push_back(normals);
            m_missing.push_back(missing);
        }
        return {};
    }

    Result<void> parse_line(std::string_view line) {
        const std::vector<std::string_view> tokens = split_tokens(line);
        if (tokens.empty())
            return {};
        const std::string_view keyword = tokens[0];
        if (keyword == "v") {
            // v x y z, v x y z w, or v x y z r g b (vertex colours): all must be numbers.
            if (tokens.size() < 4)
                return error("vertex with " + std::to_string(tokens.size() - 1) +
                             " coordinates (expected x y z)");
            CAUSTICS_TRY_ASSIGN(Vec3 p, parse_vec3(tokens, "vertex"));
            for (std::size_t k = 4; k < tokens.size(); ++k)
                CAUSTICS_TRY(parse_real(tokens[k], "vertex"));
            m_mesh.positions.push_back(p);
        } else if (keyword == "vn") {
            if (tokens.size() != 4)
                return error("normal with " + std::to_string(tokens.size() - 1) +
                             " coordinates (expected x y z)");
            CAUSTICS_TRY_ASSIGN(Vec3 n, parse_vec3(tokens, "normal"));
            m_normals.push_back(n);
        } else if (keyword == "vt") {
            ++m_texcoord_count;
        } else if (keyword == "f") {
            CAUSTICS_TRY(parse_face(tokens));
        }
        // Every other statement (g, o, s, mtllib, usemtl, l, p, ...) is ignored.
        return {};
    }

    std::string_view m_name;
    std::size_t m_line = 0;
    Mesh m_mesh;
    std::vector<Vec3> m_normals;
    std::vector<std::array<bool, 3>> m_missing;
    std::size_t m_texcoord_count = 0;
    std::size_t m_faces_without_normals = 0;
};

}  // namespace

Result<geometry::Mesh> parse_obj(std::string_view text, std::string_view display_name) {
    ObjParser parser(display_name);
    return parser.parse(text);
}

Result<std::string> read_text_file(const std::filesystem::path &path,
                                   std::string_view what) {
    // Paths are quoted escaped and, past k_excerpt_path_chars, cut (excerpt.h).
    const std::string quoted =
        std::string(what) + " \"" + excerpt(path.string(), k_excerpt_path_chars) + "\"";
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec && ec != std::errc::no_such_file_or_directory)  // a symlink loop, EACCES, ...
        return fail(ErrorCode::io_error, "cannot open " + quoted + ": " + ec.message());
    if (!std::filesystem::exists(status))
        return fail(ErrorCode::not_found, "cannot open " + quoted + ": no such file");
    if (std::filesystem::is_directory(status))
        return fail(ErrorCode::not_found, "cannot open " + quoted + ": it is a folder");
    if (!std::filesystem::is_regular_file(status))
        return fail(ErrorCode::not_found, "cannot open " + quoted + ": not a regular file");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return fail(ErrorCode::io_error,
                    "cannot open " + quoted + ": " + std::strerror(errno));
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad())
        return fail(ErrorCode::io_error, "error reading " + quoted);
    return buffer.str();
}

Result<geometry::Mesh> load_obj(const std::filesystem::path &path) {
    CAUSTICS_TRY_ASSIGN(const std::string text, read_text_file(path, "mesh file"));
    return parse_obj(text, path.string());
}

std::vector<std::string> mesh_warnings(const geometry::Mesh &mesh) {
    std::vector<std::string> warnings;
    const auto &s = mesh.stats;
    if (s.degenerate_triangles > 0)
        warnings.push_back(mesh.name + ": " + std::to_string(s.degenerate_triangles) +
                           " of " + std::to_string(mesh.triangle_count()) +
                           " triangles are degenerate (zero or near-zero area) and are "
                           "skipped");
    if (s.faces_without_normals > 0)
        warnings.push_back(
            mesh.name + ": " + std::to_string(s.faces_without_normals) +
            " faces have no normals (vn); using geometric normals for them");
    if (s.zero_length_normals > 0)
        warnings.push_back(mesh.name + ": " + std::to_string(s.zero_length_normals) +
                           " corner normals have zero length or are invalid; using "
                           "geometric normals for them");
    return warnings;
}

}  // namespace caustics::scene
