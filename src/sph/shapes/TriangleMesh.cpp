#include "TriangleMesh.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <cstdlib>
#include <cerrno>
#include <sstream>
#include <fstream>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <unordered_map>

namespace sph::shapes {

namespace {

std::string point(const glm::vec3& p) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%g, %g, %g)", p.x, p.y, p.z);
    return buf;
}

std::uint64_t edgeKey(std::uint32_t a, std::uint32_t b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

}  // namespace

Bounds TriangleMesh::bounds() const {
    Bounds b{glm::vec3(INFINITY), glm::vec3(-INFINITY)};
    for (const glm::vec3& v : vertices) {
        b.lo = glm::min(b.lo, v);
        b.hi = glm::max(b.hi, v);
    }
    return b;
}

double TriangleMesh::signedVolume() const {
    double v = 0.0;
    for (const glm::uvec3& t : triangles) {
        const glm::dvec3 a = vertices[t.x], b = vertices[t.y], c = vertices[t.z];
        v += glm::dot(a, glm::cross(b, c));
    }
    return v / 6.0;
}

void weld(TriangleMesh& mesh, float tolerance) {
    // Snap to a grid of the tolerance and merge vertices in the same or a neighbouring cell.
    const float inv = tolerance > 0.0f ? 1.0f / tolerance : 0.0f;
    std::map<std::array<long long, 3>, std::vector<std::uint32_t>> cells;
    std::vector<glm::vec3> kept;
    std::vector<std::uint32_t> remap(mesh.vertices.size());
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
        const glm::vec3 v = mesh.vertices[i];
        const std::array<long long, 3> c{std::llround(v.x * inv), std::llround(v.y * inv), std::llround(v.z * inv)};
        std::uint32_t found = std::numeric_limits<std::uint32_t>::max();
        for (long long dx = -1; dx <= 1 && found == std::numeric_limits<std::uint32_t>::max(); ++dx)
            for (long long dy = -1; dy <= 1; ++dy)
                for (long long dz = -1; dz <= 1; ++dz) {
                    auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
                    if (it == cells.end()) continue;
                    for (std::uint32_t k : it->second)
                        if (glm::length(kept[k] - v) <= tolerance) { found = k; break; }
                }
        if (found == std::numeric_limits<std::uint32_t>::max()) {
            found = static_cast<std::uint32_t>(kept.size());
            kept.push_back(v);
            cells[c].push_back(found);
        }
        remap[i] = found;
    }
    std::vector<glm::uvec3> tris;
    tris.reserve(mesh.triangles.size());
    for (const glm::uvec3& t : mesh.triangles) {
        const glm::uvec3 r(remap[t.x], remap[t.y], remap[t.z]);
        if (r.x == r.y || r.y == r.z || r.z == r.x) continue;
        tris.push_back(r);
    }
    mesh.vertices = std::move(kept);
    mesh.triangles = std::move(tris);
}

std::optional<std::string> closedError(const TriangleMesh& mesh) {
    if (mesh.triangles.empty()) return std::string("the mesh has no triangles");
    // Each undirected edge: how many triangles use it in each direction (low->high, high->low).
    struct Use { int forward = 0, backward = 0; };
    std::unordered_map<std::uint64_t, Use> edges;
    edges.reserve(mesh.triangles.size() * 2);
    for (const glm::uvec3& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = t[k], b = t[(k + 1) % 3];
            Use& u = edges[edgeKey(a, b)];
            (a < b ? u.forward : u.backward)++;
        }
    std::size_t open = 0, shared = 0, flipped = 0;
    std::uint64_t firstOpen = 0, firstShared = 0, firstFlipped = 0;
    for (const auto& [key, u] : edges) {
        const int total = u.forward + u.backward;
        if (total == 1) { if (!open++ || key < firstOpen) firstOpen = key; }
        else if (total > 2) { if (!shared++ || key < firstShared) firstShared = key; }
        else if (u.forward != 1) { if (!flipped++ || key < firstFlipped) firstFlipped = key; }
    }
    auto edge = [&](std::uint64_t key) {
        return point(mesh.vertices[key >> 32]) + "-" + point(mesh.vertices[key & 0xffffffffu]);
    };
    if (open)
        return "the mesh is not closed: " + std::to_string(open) + " edge" + (open > 1 ? "s belong" : " belongs") +
               " to one triangle only (a hole), e.g. " + edge(firstOpen) +
               "; an obstacle must be a closed surface (a solid), not a sheet";
    if (shared)
        return "the mesh is not a surface: " + std::to_string(shared) + " edge" + (shared > 1 ? "s are" : " is") +
               " shared by more than two triangles, e.g. " + edge(firstShared);
    if (flipped)
        return "the mesh's triangles wind inconsistently: " + std::to_string(flipped) + " edge" +
               (flipped > 1 ? "s join" : " joins") + " triangles facing opposite ways, e.g. " + edge(firstFlipped);
    return std::nullopt;
}

namespace {

// tinyobjloader reads a coordinate it cannot parse ("nan", "abc") as 0, silently: each vertex
// line's x, y and z must be whole, finite numbers. Returns the first bad one.
std::optional<std::string> badVertexCoordinate(const std::filesystem::path& file) {
    std::ifstream in(file);
    std::string line;
    for (long n = 1; std::getline(in, line); ++n) {
        std::istringstream words(line);
        std::string tag;
        if (!(words >> tag) || tag != "v") continue;
        for (int k = 0; k < 3; ++k) {
            std::string word;
            if (!(words >> word)) return "line " + std::to_string(n) + ": a vertex needs 3 coordinates";
            char* end = nullptr;
            errno = 0;
            const double v = std::strtod(word.c_str(), &end);
            if (end != word.c_str() + word.size() || !std::isfinite(v) || std::fabs(v) > 3.4e38)
                return "line " + std::to_string(n) + ": the vertex coordinate '" + word + "' is not a finite number";
        }
    }
    return std::nullopt;
}

}  // namespace

TriangleMesh loadObj(const std::filesystem::path& file, float scale) {
    const std::string name = file.string();
    if (!(scale > 0.0f) || !std::isfinite(scale)) throw MeshError(name + ": the scale must be > 0");
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    config.mtl_search_path = "";  // materials are not used
    tinyobj::ObjReader reader;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) throw MeshError(name + ": no such mesh file");
    if (auto bad = badVertexCoordinate(file)) throw MeshError(name + ":" + bad->substr(5));
    if (!reader.ParseFromFile(name, config)) {
        std::string err = reader.Error();
        while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
        throw MeshError(name + ": cannot read the OBJ file: " + (err.empty() ? "unknown error" : err));
    }
    const auto& attrib = reader.GetAttrib();
    TriangleMesh mesh;
    const std::size_t nv = attrib.vertices.size() / 3;
    mesh.vertices.reserve(nv);
    for (std::size_t i = 0; i < nv; ++i) {
        const glm::vec3 v(attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]);
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
            throw MeshError(name + ": vertex " + std::to_string(i + 1) + " is not a finite number");
        mesh.vertices.push_back(v * scale);
    }
    for (const auto& shape : reader.GetShapes()) {
        const auto& m = shape.mesh;
        std::size_t offset = 0;
        for (std::size_t f = 0; f < m.num_face_vertices.size(); ++f) {
            const std::size_t n = m.num_face_vertices[f];
            if (n != 3) throw MeshError(name + ": face " + std::to_string(f + 1) + " of '" + shape.name +
                                        "' has " + std::to_string(n) + " corners after triangulation");
            glm::uvec3 t;
            for (std::size_t k = 0; k < 3; ++k) {
                const int idx = m.indices[offset + k].vertex_index;
                if (idx < 0 || static_cast<std::size_t>(idx) >= nv)
                    throw MeshError(name + ": face " + std::to_string(f + 1) + " refers to a missing vertex");
                t[static_cast<int>(k)] = static_cast<std::uint32_t>(idx);
            }
            mesh.triangles.push_back(t);
            offset += n;
        }
    }
    if (mesh.triangles.empty()) throw MeshError(name + ": the file has no faces");
    const Bounds b = mesh.bounds();
    const float extent = std::max({b.size().x, b.size().y, b.size().z});
    if (!(extent > 0.0f)) throw MeshError(name + ": the mesh has no extent");
    weld(mesh, 1e-6f * extent);
    if (auto err = closedError(mesh)) throw MeshError(name + ": " + *err);
    const double volume = mesh.signedVolume();
    if (volume < 0.0)
        for (glm::uvec3& t : mesh.triangles) std::swap(t.y, t.z);  // faces inward: turn it out
    if (!(std::abs(volume) > 1e-9 * double(extent) * extent * extent))
        throw MeshError(name + ": the mesh encloses no volume");
    return mesh;
}

// --- exact distance --------------------------------------------------------------------------

struct MeshDistance::Impl {
    struct Tri {
        glm::dvec3 a, b, c;
        glm::dvec3 faceNormal;
        std::array<glm::dvec3, 3> vertexNormal;  // at a, b, c
        std::array<glm::dvec3, 3> edgeNormal;    // ab, bc, ca
    };
    struct Node {
        glm::dvec3 lo, hi;
        std::uint32_t first = 0, count = 0;  // leaf: triangles [first, first + count)
        std::uint32_t left = 0, right = 0;   // inner
    };
    std::vector<Tri> tris;
    std::vector<Node> nodes;

    static double boxDistance2(const Node& n, const glm::dvec3& p) {
        const glm::dvec3 d = glm::max(glm::max(n.lo - p, p - n.hi), glm::dvec3(0.0));
        return glm::dot(d, d);
    }

    std::uint32_t build(std::uint32_t first, std::uint32_t count, std::vector<glm::dvec3>& centroids) {
        Node n;
        n.lo = glm::dvec3(INFINITY);
        n.hi = glm::dvec3(-INFINITY);
        for (std::uint32_t k = first; k < first + count; ++k)
            for (const glm::dvec3& v : {tris[k].a, tris[k].b, tris[k].c}) {
                n.lo = glm::min(n.lo, v);
                n.hi = glm::max(n.hi, v);
            }
        const auto index = static_cast<std::uint32_t>(nodes.size());
        nodes.push_back(n);
        if (count <= 4) {
            nodes[index].first = first;
            nodes[index].count = count;
            return index;
        }
        const glm::dvec3 size = n.hi - n.lo;
        const int axis = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
        const std::uint32_t mid = first + count / 2;
        std::vector<std::uint32_t> order(count);
        std::iota(order.begin(), order.end(), first);
        std::nth_element(order.begin(), order.begin() + (mid - first), order.end(),
                         [&](std::uint32_t x, std::uint32_t y) { return centroids[x][axis] < centroids[y][axis]; });
        std::vector<Tri> t2(count);
        std::vector<glm::dvec3> c2(count);
        for (std::uint32_t k = 0; k < count; ++k) { t2[k] = tris[order[k]]; c2[k] = centroids[order[k]]; }
        std::copy(t2.begin(), t2.end(), tris.begin() + first);
        std::copy(c2.begin(), c2.end(), centroids.begin() + first);
        const std::uint32_t left = build(first, mid - first, centroids);
        const std::uint32_t right = build(mid, first + count - mid, centroids);
        nodes[index].left = left;
        nodes[index].right = right;
        return index;
    }

    // Closest point on triangle t to p (Ericson, Real-Time Collision Detection 5.1.5), with the
    // pseudo normal of the feature it lies on.
    static void closest(const Tri& t, const glm::dvec3& p, glm::dvec3& q, glm::dvec3& n) {
        const glm::dvec3 ab = t.b - t.a, ac = t.c - t.a, ap = p - t.a;
        const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
        if (d1 <= 0.0 && d2 <= 0.0) { q = t.a; n = t.vertexNormal[0]; return; }
        const glm::dvec3 bp = p - t.b;
        const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
        if (d3 >= 0.0 && d4 <= d3) { q = t.b; n = t.vertexNormal[1]; return; }
        const double vc = d1 * d4 - d3 * d2;
        if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
            q = t.a + d1 / (d1 - d3) * ab; n = t.edgeNormal[0]; return;
        }
        const glm::dvec3 cp = p - t.c;
        const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
        if (d6 >= 0.0 && d5 <= d6) { q = t.c; n = t.vertexNormal[2]; return; }
        const double vb = d5 * d2 - d1 * d6;
        if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
            q = t.a + d2 / (d2 - d6) * ac; n = t.edgeNormal[2]; return;
        }
        const double va = d3 * d6 - d5 * d4;
        if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
            q = t.b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (t.c - t.b); n = t.edgeNormal[1]; return;
        }
        const double denom = 1.0 / (va + vb + vc);
        q = t.a + ab * (vb * denom) + ac * (vc * denom);
        n = t.faceNormal;
    }
};

MeshDistance::MeshDistance(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    const std::size_t nt = mesh.triangles.size();
    std::vector<glm::dvec3> vertexNormal(mesh.vertices.size(), glm::dvec3(0.0));
    std::unordered_map<std::uint64_t, glm::dvec3> edgeNormal;
    std::vector<glm::dvec3> faceNormal(nt);
    for (std::size_t f = 0; f < nt; ++f) {
        const glm::uvec3 t = mesh.triangles[f];
        const glm::dvec3 p[3] = {mesh.vertices[t.x], mesh.vertices[t.y], mesh.vertices[t.z]};
        const glm::dvec3 cr = glm::cross(p[1] - p[0], p[2] - p[0]);
        const double len = glm::length(cr);
        const glm::dvec3 n = len > 0.0 ? cr / len : glm::dvec3(0.0);
        faceNormal[f] = n;
        for (int k = 0; k < 3; ++k) {
            // Angle-weighted vertex normals; the edge normal is the sum of its two faces'.
            const glm::dvec3 e1 = p[(k + 1) % 3] - p[k], e2 = p[(k + 2) % 3] - p[k];
            const double l1 = glm::length(e1), l2 = glm::length(e2);
            if (l1 > 0.0 && l2 > 0.0)
                vertexNormal[t[k]] += std::acos(std::clamp(glm::dot(e1, e2) / (l1 * l2), -1.0, 1.0)) * n;
            edgeNormal[edgeKey(t[k], t[(k + 1) % 3])] += n;
        }
    }
    m.tris.resize(nt);
    std::vector<glm::dvec3> centroids(nt);
    for (std::size_t f = 0; f < nt; ++f) {
        const glm::uvec3 t = mesh.triangles[f];
        Impl::Tri& tri = m.tris[f];
        tri.a = mesh.vertices[t.x];
        tri.b = mesh.vertices[t.y];
        tri.c = mesh.vertices[t.z];
        tri.faceNormal = faceNormal[f];
        for (int k = 0; k < 3; ++k) {
            tri.vertexNormal[k] = vertexNormal[t[k]];
            tri.edgeNormal[k] = edgeNormal[edgeKey(t[k], t[(k + 1) % 3])];
        }
        centroids[f] = (tri.a + tri.b + tri.c) / 3.0;
    }
    m.nodes.reserve(2 * nt);
    m.build(0, static_cast<std::uint32_t>(nt), centroids);
}

MeshDistance::~MeshDistance() = default;
MeshDistance::MeshDistance(MeshDistance&&) noexcept = default;

double MeshDistance::signedDistance(const glm::dvec3& p) const {
    const Impl& m = *impl_;
    double best2 = std::numeric_limits<double>::infinity();
    glm::dvec3 bestQ(0.0), bestN(0.0, 1.0, 0.0);
    std::uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Impl::Node& n = m.nodes[stack[--top]];
        if (Impl::boxDistance2(n, p) >= best2) continue;
        if (n.count > 0) {
            for (std::uint32_t k = n.first; k < n.first + n.count; ++k) {
                glm::dvec3 q, pn;
                Impl::closest(m.tris[k], p, q, pn);
                const glm::dvec3 d = p - q;
                const double d2 = glm::dot(d, d);
                if (d2 < best2) { best2 = d2; bestQ = q; bestN = pn; }
            }
            continue;
        }
        // Nearer child last, so it is visited first.
        const double dl = Impl::boxDistance2(m.nodes[n.left], p), dr = Impl::boxDistance2(m.nodes[n.right], p);
        if (top + 2 > 128) continue;  // cannot happen for a median-split tree under 2^60 triangles
        if (dl < dr) { stack[top++] = n.right; stack[top++] = n.left; }
        else { stack[top++] = n.left; stack[top++] = n.right; }
    }
    const double dist = std::sqrt(best2);
    return glm::dot(p - bestQ, bestN) < 0.0 ? -dist : dist;
}

}  // namespace sph::shapes
