// Geometry of solid shapes: closed-form distances, poses, meshes and their distance grids.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <filesystem>
#include <fstream>
#include <random>

#include "shapes/AnalyticShapes.h"
#include "shapes/MeshShape.h"
#include "shapes/TriangleMesh.h"

using namespace sph::shapes;

namespace {

const std::filesystem::path kMeshes = std::filesystem::path(SPHSIM_SOURCE_DIR) / "assets" / "meshes";

// Central-difference gradient of the distance: the normal must match it where d is smooth.
glm::vec3 numericGradient(const Shape& s, const glm::vec3& p, float eps = 1e-3f) {
    glm::vec3 g;
    for (int a = 0; a < 3; ++a) {
        glm::vec3 e(0.0f);
        e[a] = eps;
        g[a] = (s.sample(p + e).distance - s.sample(p - e).distance) / (2.0f * eps);
    }
    return g;
}

double surfaceVolume(const SurfaceMesh& m) {
    double v = 0.0;
    for (std::size_t k = 0; k < m.indices.size(); k += 3) {
        const glm::dvec3 a = m.positions[m.indices[k]], b = m.positions[m.indices[k + 1]],
                         c = m.positions[m.indices[k + 2]];
        v += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    return v;
}

// The closest-point distance to a torus of ring radius R and tube radius r in the x-z plane.
float torusDistance(const glm::vec3& p, float R, float r) {
    const float q = std::sqrt(p.x * p.x + p.z * p.z) - R;
    return std::sqrt(q * q + p.y * p.y) - r;
}

std::filesystem::path writeTemp(const std::string& name, const std::string& text) {
    const auto path = std::filesystem::temp_directory_path() / name;
    std::ofstream(path) << text;
    return path;
}

}  // namespace

TEST_CASE("analytic shapes give closed-form distances and outward normals") {
    const Sphere sphere(0.25f);
    CHECK(sphere.sample({0.3f, 0.4f, 0.0f}).distance == doctest::Approx(0.25));
    CHECK(sphere.sample({0.0f, 0.1f, 0.0f}).distance == doctest::Approx(-0.15));
    CHECK(sphere.sample({0.0f, -1.0f, 0.0f}).normal.y == doctest::Approx(-1.0));

    const Capsule capsule(0.1f, 0.5f);  // segment y in [-0.5, 0.5]
    CHECK(capsule.sample({0.3f, 0.2f, 0.0f}).distance == doctest::Approx(0.2));   // beside the segment
    CHECK(capsule.sample({0.0f, 0.9f, 0.0f}).distance == doctest::Approx(0.3));   // beyond an end
    CHECK(capsule.sample({0.0f, 0.0f, 0.05f}).distance == doctest::Approx(-0.05));
    CHECK(capsule.volume() == doctest::Approx(M_PI * 0.01 * (1.0 + 4.0 / 3.0 * 0.1)));

    const Cylinder cylinder(0.2f, 0.3f);
    CHECK(cylinder.sample({0.5f, 0.0f, 0.0f}).distance == doctest::Approx(0.3));   // side
    CHECK(cylinder.sample({0.0f, 0.5f, 0.1f}).distance == doctest::Approx(0.2));   // cap
    CHECK(cylinder.sample({0.5f, 0.7f, 0.0f}).distance == doctest::Approx(0.5));   // rim: (0.3, 0.4)
    CHECK(cylinder.sample({0.15f, 0.0f, 0.0f}).distance == doctest::Approx(-0.05)); // inside, near the side
    CHECK(cylinder.sample({0.0f, -0.28f, 0.0f}).normal.y == doctest::Approx(-1.0)); // inside, near a cap

    const Cuboid box({0.5f, 0.2f, 0.1f});
    CHECK(box.sample({1.0f, 0.0f, 0.0f}).distance == doctest::Approx(0.5));         // face
    CHECK(box.sample({0.8f, 0.6f, 0.0f}).distance == doctest::Approx(0.5));         // edge: (0.3, 0.4)
    CHECK(box.sample({0.5f + 0.1f, 0.2f + 0.2f, 0.1f + 0.2f}).distance == doctest::Approx(0.3));  // corner
    CHECK(box.sample({0.0f, 0.15f, 0.0f}).distance == doctest::Approx(-0.05));      // inside, near +y
    CHECK(box.sample({0.0f, 0.15f, 0.0f}).normal.y == doctest::Approx(1.0));
    CHECK(box.volume() == doctest::Approx(0.08));

    // The normal is the distance's gradient, of unit length, away from the creases.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.8f, 0.8f);
    const Shape* shapes[] = {&sphere, &capsule, &cylinder, &box};
    for (const Shape* s : shapes)
        for (int k = 0; k < 300; ++k) {
            const glm::vec3 p(u(rng), u(rng), u(rng));
            const ShapeSample d = s->sample(p);
            const glm::vec3 g = numericGradient(*s, p);
            if (std::abs(glm::length(g) - 1.0f) > 1e-2f) continue;  // on a crease of the distance
            CAPTURE(s->describe());
            CAPTURE(p);
            CHECK(glm::length(d.normal) == doctest::Approx(1.0).epsilon(1e-5));
            CHECK(glm::dot(d.normal, g) > 0.999f);
        }
}

TEST_CASE("analytic shapes' drawn surfaces are closed, outward and on the surface") {
    const Sphere sphere(0.25f);
    const Capsule capsule(0.1f, 0.3f);
    const Cylinder cylinder(0.2f, 0.3f);
    const Cuboid box({0.5f, 0.2f, 0.1f});
    const Shape* shapes[] = {&sphere, &capsule, &cylinder, &box};
    for (const Shape* s : shapes) {
        CAPTURE(s->describe());
        const SurfaceMesh m = s->surface();
        REQUIRE(m.positions.size() == m.normals.size());
        REQUIRE(m.indices.size() % 3 == 0);
        // Tessellation shrinks curved shapes by a little (48 segments: under 1 %).
        CHECK(surfaceVolume(m) == doctest::Approx(s->volume()).epsilon(0.01));
        for (std::size_t k = 0; k < m.positions.size(); ++k) {
            CHECK(std::abs(s->sample(m.positions[k]).distance) < 1e-5f);
            CHECK(glm::dot(m.normals[k], s->sample(m.positions[k] + 1e-3f * m.normals[k]).normal) > 0.7f);
        }
    }
}

TEST_CASE("a pose turns and moves a shape, and gives the solid's velocity at a point") {
    const Cuboid plate({0.5f, 0.05f, 0.5f});
    RigidPose pose;
    pose.position = {1.0f, 2.0f, 3.0f};
    pose.rotation = axisAngle({0.0f, 0.0f, 1.0f}, static_cast<float>(M_PI / 2));  // plate's y -> world -x
    pose.velocity = {0.0f, 1.0f, 0.0f};
    pose.angularVelocity = {0.0f, 0.0f, 2.0f};
    const Contact c = contactAt(plate, pose, {1.25f, 2.0f, 3.0f});  // 0.25 along world +x
    CHECK(c.distance == doctest::Approx(0.2));
    CHECK(c.normal.x == doctest::Approx(1.0));
    CHECK(c.normal.y == doctest::Approx(0.0).epsilon(1e-6));
    // v + w x r = (0, 1, 0) + (0, 0, 2) x (0.25, 0, 0) = (0, 1.5, 0)
    CHECK(c.velocity.y == doctest::Approx(1.5));
    CHECK(c.velocity.x == doctest::Approx(0.0));
    const Bounds b = worldBounds(plate.localBounds(), pose);
    CHECK(b.lo.x == doctest::Approx(0.95));
    CHECK(b.hi.y == doctest::Approx(2.5));

    // Angular velocity from two orientations.
    const glm::quat q0 = axisAngle({1.0f, 0.0f, 0.0f}, 0.3f);
    const glm::quat q1 = axisAngle({0.0f, 1.0f, 0.0f}, 0.01f) * q0;
    const glm::vec3 w = angularVelocityBetween(q0, q1, 0.01f);
    CHECK(w.x == doctest::Approx(0.0).epsilon(1e-4));
    CHECK(w.y == doctest::Approx(1.0).epsilon(1e-3));
    CHECK(glm::length(angularVelocityBetween(q0, -q0, 0.1f)) < 1e-4f);  // q and -q: no turn
}

TEST_CASE("the shipped meshes load closed, outward and of the expected volume") {
    const TriangleMesh box = loadObj(kMeshes / "box.obj");
    CHECK(box.signedVolume() == doctest::Approx(1.0));
    CHECK(box.vertices.size() == 6 * 16 + 2);  // 6 n^2 + 2 for n = 4, welded
    const TriangleMesh scaled = loadObj(kMeshes / "box.obj", 0.2f);
    CHECK(scaled.signedVolume() == doctest::Approx(0.008));
    const TriangleMesh star = loadObj(kMeshes / "star.obj");
    // Ten triangles of the outline, each (1/2) R r sin(36 deg), times the thickness.
    CHECK(star.signedVolume() == doctest::Approx(10 * 0.5 * 0.5 * 0.2 * std::sin(M_PI / 5) * 0.1).epsilon(1e-4));
    const TriangleMesh torus = loadObj(kMeshes / "torus.obj");
    CHECK(torus.signedVolume() == doctest::Approx(2 * M_PI * M_PI * 0.35 * 0.15 * 0.15).epsilon(0.02));
    const TriangleMesh hull = loadObj(kMeshes / "hull.obj");
    CHECK(hull.signedVolume() > 0.02);
    CHECK(hull.bounds().size().x == doctest::Approx(1.0));
    CHECK(hull.bounds().hi.y == doctest::Approx(0.0));
}

TEST_CASE("a mesh that is not a closed surface is rejected, naming the file and an edge") {
    // The unit tetrahedron without its last face.
    const std::string open = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n";
    const auto path = writeTemp("sphsim_open.obj", open);
    try {
        loadObj(path);
        FAIL("an open mesh was accepted");
    } catch (const MeshError& e) {
        const std::string what = e.what();
        CHECK(what.find(path.string()) == 0);
        CHECK(what.find("not closed: 3 edges belong to one triangle only") != std::string::npos);
    }
    // All four faces, one wound the wrong way.
    const auto flipped = writeTemp("sphsim_flipped.obj", open + "f 2 4 3\n");
    CHECK_THROWS_WITH_AS(loadObj(flipped), doctest::Contains("wind inconsistently"), MeshError);
    // Correctly closed, but the whole mesh wound inward: turned out.
    const auto inward = writeTemp("sphsim_inward.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n");
    CHECK(loadObj(inward).signedVolume() == doctest::Approx(1.0 / 6.0));
    CHECK_THROWS_WITH_AS(loadObj(kMeshes / "no_such.obj"), doctest::Contains("no such mesh file"), MeshError);
    const auto garbage = writeTemp("sphsim_empty.obj", "# nothing\n");
    CHECK_THROWS_WITH_AS(loadObj(garbage), doctest::Contains("no faces"), MeshError);
    std::filesystem::remove(path);
    std::filesystem::remove(flipped);
    std::filesystem::remove(inward);
    std::filesystem::remove(garbage);
}

TEST_CASE("a mesh's exact distance matches the analytic shape") {
    const TriangleMesh box = loadObj(kMeshes / "box.obj", 0.4f);  // the cube [-0.2, 0.2]^3
    const MeshDistance exact(box);
    const Cuboid cube(glm::vec3(0.2f));
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    for (int k = 0; k < 2000; ++k) {
        const glm::vec3 p(u(rng), u(rng), u(rng));
        CAPTURE(p);
        CHECK(exact.signedDistance(p) == doctest::Approx(cube.sample(p).distance).epsilon(1e-5));
    }
}

TEST_CASE("the distance grid of a box mesh agrees with the analytic box") {
    // h = 0.04 (a spacing of 0.02): cell h / 4 = 0.01, band h. Stated tolerance: 3/8 of a cell
    // in distance everywhere within the band, the bound of trilinear interpolation across the
    // inner ridge max(x, y, z) at a corner (7/8 at a cell's centre against 1/2); away from the
    // creases the faces are exact (1e-5) and the normals within 2 degrees of the box's.
    const float h = 0.04f, cell = h / 4;
    auto mesh = std::make_shared<const TriangleMesh>(loadObj(kMeshes / "box.obj", 0.4f));
    const MeshShape grid(mesh, cell, h);
    const Cuboid cube(glm::vec3(0.2f));
    CHECK(grid.volume() == doctest::Approx(0.064));
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-0.2f - h, 0.2f + h);
    float worst = 0.0f, worstFace = 0.0f;
    int faces = 0;
    for (int k = 0; k < 20000; ++k) {
        const glm::vec3 p(u(rng), u(rng), u(rng));
        const ShapeSample a = cube.sample(p), g = grid.sample(p);
        if (a.distance > h) continue;
        const float err = std::abs(a.distance - g.distance);
        worst = std::max(worst, err);
        // Away from the creases of the distance: outside an edge (two faces' planes within a cell)
        // and inside along the ridges where two faces are equally near (within two cells).
        glm::vec3 q = glm::abs(p) - glm::vec3(0.2f);
        std::sort(&q[0], &q[0] + 3, std::greater<float>());
        if (q[1] > -cell || q[0] - q[1] < 2 * cell) continue;
        ++faces;
        worstFace = std::max(worstFace, err);
        CHECK(glm::dot(a.normal, g.normal) > std::cos(2.0f * static_cast<float>(M_PI) / 180.0f));
    }
    MESSAGE("box mesh grid: worst distance error " << worst << " (" << worst / cell << " cells), "
                                                   << worstFace << " away from edges over " << faces << " points");
    CHECK(faces > 3000);
    CHECK(worst < 0.375f * cell);
    CHECK(worstFace < 1e-5f);
    // Beyond the grid the distance keeps growing.
    CHECK(grid.sample({1.0f, 0.0f, 0.0f}).distance == doctest::Approx(0.8).epsilon(0.01));
    CHECK(grid.sample({1.0f, 0.0f, 0.0f}).normal.x == doctest::Approx(1.0).epsilon(0.01));
}

TEST_CASE("the distance grid of a curved mesh and a thin plate") {
    const float cell = 0.01f;
    auto torus = std::make_shared<const TriangleMesh>(loadObj(kMeshes / "torus.obj"));
    const MeshShape grid(torus, cell, 0.04f);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-0.55f, 0.55f);
    int checked = 0;
    for (int k = 0; k < 5000; ++k) {
        const glm::vec3 p(u(rng), 0.5f * u(rng), u(rng));
        const float exact = torusDistance(p, 0.35f, 0.15f);
        if (std::abs(exact) > 0.04f) continue;
        ++checked;
        // 48 x 24 facets cut into the tube by up to r (1 - cos(pi / 24)) = 0.0013 m; the grid adds
        // little: within 0.004 m (0.4 cell).
        CHECK(std::abs(grid.sample(p).distance - exact) < 0.004f);
    }
    CHECK(checked > 300);

    // A plate one particle spacing thick (2 cells): its mid-plane reads inside everywhere.
    TriangleMesh plateMesh = loadObj(kMeshes / "box.obj");
    for (glm::vec3& v : plateMesh.vertices) v *= glm::vec3(0.4f, 0.02f, 0.4f);
    const MeshShape plate(std::make_shared<const TriangleMesh>(plateMesh), cell, 0.04f);
    for (float x = -0.15f; x <= 0.15f; x += 0.0037f) {
        CHECK(plate.sample({x, 0.0f, 0.3f * x}).distance < -0.005f);
        CHECK(plate.sample({x, 0.0f, 0.3f * x}).distance > -0.0101f);
    }

    // A grid too fine for the mesh is refused with a way out.
    CHECK_THROWS_WITH_AS(MeshShape(torus, 1e-4f, 0.0f), doctest::Contains("give a coarser cell"), MeshError);
}

TEST_CASE("analytic shapes report the mean curvature of their nearest surface") {
    using namespace sph::shapes;
    const Sphere ball(0.2f);
    CHECK(ball.sample({0.5f, 0.0f, 0.0f}).curvature == doctest::Approx(5.0f));
    const Capsule capsule(0.1f, 0.3f);
    CHECK(capsule.sample({0.3f, 0.0f, 0.0f}).curvature == doctest::Approx(5.0f));   // the side: 1 / (2 r)
    CHECK(capsule.sample({0.0f, 0.6f, 0.0f}).curvature == doctest::Approx(10.0f));  // a cap: 1 / r
    const Cylinder cylinder(0.1f, 0.3f);
    CHECK(cylinder.sample({0.2f, 0.0f, 0.0f}).curvature == doctest::Approx(5.0f));
    CHECK(cylinder.sample({0.0f, 0.5f, 0.0f}).curvature == 0.0f);  // flat cap
    CHECK(cylinder.sample({0.2f, 0.5f, 0.0f}).curvature == 0.0f);  // the rim, an edge: flat
    const Cuboid box(glm::vec3(0.1f));
    CHECK(box.sample({0.3f, 0.0f, 0.0f}).curvature == 0.0f);
}
