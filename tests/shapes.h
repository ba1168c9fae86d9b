#pragma once
// Procedural meshes for the tests: every shape is generated, none is read from disk.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>

#include "asperity/core/mesh.h"

namespace asperity::shapes {

/// Geodesic sphere: the icosahedron with every face split into n^2 triangles, projected
/// onto the sphere of radius r centred at the origin. 10 n^2 + 2 vertices.
TriMesh geodesic_sphere(int n, double r = 1.0);

/// Open cylinder of radius r along z from 0 to height, `around` vertices per ring and
/// `rings` rings, with alternating diagonals (a regular, non-symmetric triangulation).
TriMesh cylinder(double r, double height, int around, int rings);

/// A flat fan: vertex 0 at the origin, n ring vertices on the unit circle, n faces closing
/// the disc (vertex 0 has valence n: the high-valence case of issue 21).
TriMesh fan(int n);

/// Flat grid on [0, size]^2 in the plane z = 0 with (n+1)^2 vertices; diagonals alternate.
TriMesh grid(int n, double size = 1.0);

/// Closed axis-aligned cube [-s/2, s/2]^3, each face an n by n grid (6 n^2 + 2 vertices).
TriMesh cube(int n, double s = 1.0);

/// A smooth pseudo-random field on R^3: the mean of `waves` plane waves of wavelength
/// `wavelength` with seeded directions and phases; values in [-1, 1]. It does not depend
/// on any triangulation, so two resolutions of a shape get the same bumps.
std::function<double(const Eigen::Vector3d&)> bump_field(double wavelength, uint32_t seed,
                                                         int waves = 8);

/// Moves each vertex with mask(p) true by amplitude * field(p) along `direction(p)`.
void displace(TriMesh& mesh, double amplitude,
              const std::function<double(const Eigen::Vector3d&)>& field,
              const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& direction,
              const std::function<bool(const Eigen::Vector3d&)>& mask);

/// Adds seeded uniform noise in [-amplitude, amplitude] to every coordinate.
void jitter(TriMesh& mesh, double amplitude, uint32_t seed);

/// Applies p -> s R p + t with R a rotation about `axis` by `angle` radians.
TriMesh transformed(const TriMesh& mesh, const Eigen::Vector3d& axis, double angle,
                    const Eigen::Vector3d& t, double s = 1.0);

/// Mean edge length of the mesh.
double mean_edge(const TriMesh& mesh);

/// A face as its vertex triple rotated so that the smallest index comes first (orientation
/// kept): face lists compared up to the order of faces and of their first corner.
inline std::array<int32_t, 3> canonical_face(int32_t a, int32_t b, int32_t c) {
  if (b < a && b < c) return {b, c, a};
  if (c < a && c < b) return {c, a, b};
  return {a, b, c};
}

}  // namespace asperity::shapes
