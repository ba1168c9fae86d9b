#include "shapes.h"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <tuple>
#include <vector>

namespace asperity::shapes {
namespace {

// Vertices shared between generated patches are identified by an integer key, so shared
// points are created once and the mesh is watertight without any tolerance.
template <class Key>
struct Builder {
  std::map<Key, int32_t> index;
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<int32_t, 3>> faces;
  int32_t vertex(const Key& key, const Eigen::Vector3d& p) {
    auto [it, inserted] = index.try_emplace(key, static_cast<int32_t>(points.size()));
    if (inserted) points.push_back(p);
    return it->second;
  }
  TriMesh mesh() const {
    TriMesh m;
    m.V.resize(static_cast<Eigen::Index>(points.size()), 3);
    for (size_t i = 0; i < points.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = points[i];
    m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (size_t i = 0; i < faces.size(); ++i)
      m.F.row(static_cast<Eigen::Index>(i)) << faces[i][0], faces[i][1], faces[i][2];
    return m;
  }
};

}  // namespace

TriMesh geodesic_sphere(int n, double r) {
  const double phi = (1 + std::sqrt(5.0)) / 2;
  const std::array<Eigen::Vector3d, 12> ico = {Eigen::Vector3d(-1, phi, 0),
                                               {1, phi, 0},
                                               {-1, -phi, 0},
                                               {1, -phi, 0},
                                               {0, -1, phi},
                                               {0, 1, phi},
                                               {0, -1, -phi},
                                               {0, 1, -phi},
                                               {phi, 0, -1},
                                               {phi, 0, 1},
                                               {-phi, 0, -1},
                                               {-phi, 0, 1}};
  const std::array<std::array<int, 3>, 20> tri = {
      {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
       {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
       {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}}};
  // A lattice point is sum_c w_c ico[c] with integer weights summing to n; keying it by the
  // sorted (corner, weight) pairs makes points on shared edges and corners coincide.
  using Key = std::array<int, 6>;
  Builder<Key> b;
  auto point = [&](const std::array<int, 3>& t, int i, int j) {
    std::array<std::pair<int, int>, 3> w = {{{t[0], n - i - j}, {t[1], i}, {t[2], j}}};
    for (auto& [c, k] : w)
      if (k == 0) c = -1;
    std::sort(w.begin(), w.end());
    Key key = {w[0].first, w[0].second, w[1].first, w[1].second, w[2].first, w[2].second};
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (const auto& [c, k] : w)
      if (c >= 0) p += static_cast<double>(k) * ico[c];
    return b.vertex(key, r * p.normalized());
  };
  for (const auto& t : tri)
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        const int32_t a = point(t, i, j), c = point(t, i + 1, j), d = point(t, i, j + 1);
        b.faces.push_back({a, c, d});
        if (i + j + 1 < n) {
          const int32_t e = point(t, i + 1, j + 1);
          b.faces.push_back({c, e, d});
        }
      }
  return b.mesh();
}

TriMesh cylinder(double r, double height, int around, int rings) {
  Builder<std::pair<int, int>> b;
  for (int k = 0; k < rings; ++k)
    for (int i = 0; i < around; ++i) {
      const double a = 2 * std::numbers::pi * (i + 0.5 * (k % 2)) / around;
      b.vertex({k, i}, {r * std::cos(a), r * std::sin(a), height * k / (rings - 1)});
    }
  auto id = [&](int k, int i) { return b.index.at({k, (i + around) % around}); };
  for (int k = 0; k + 1 < rings; ++k)
    for (int i = 0; i < around; ++i) {
      // Rings are staggered by half a step: ring k+1 is rotated forward when k is even.
      if (k % 2 == 0) {
        b.faces.push_back({id(k, i), id(k, i + 1), id(k + 1, i)});
        b.faces.push_back({id(k + 1, i), id(k, i + 1), id(k + 1, i + 1)});
      } else {
        b.faces.push_back({id(k, i), id(k + 1, i + 1), id(k + 1, i)});
        b.faces.push_back({id(k, i), id(k, i + 1), id(k + 1, i + 1)});
      }
    }
  return b.mesh();
}

TriMesh fan(int n) {
  TriMesh m;
  m.V.resize(n + 1, 3);
  m.F.resize(n, 3);
  m.V.row(0) << 0, 0, 0;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    m.V.row(1 + i) << std::cos(a), std::sin(a), 0;
    m.F.row(i) << 0, 1 + i, 1 + (i + 1) % n;
  }
  return m;
}

TriMesh grid(int n, double size) {
  Builder<std::pair<int, int>> b;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) b.vertex({i, j}, {size * i / n, size * j / n, 0.0});
  auto id = [&](int i, int j) { return b.index.at({i, j}); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if ((i + j) % 2 == 0) {
        b.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        b.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        b.faces.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        b.faces.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  return b.mesh();
}

TriMesh cube(int n, double s) {
  // Lattice coordinates in [0, n]^3 identify shared vertices along the cube's edges.
  Builder<std::array<int, 3>> b;
  auto vertex = [&](std::array<int, 3> q) {
    const Eigen::Vector3d p(s * (q[0] / double(n) - 0.5), s * (q[1] / double(n) - 0.5),
                            s * (q[2] / double(n) - 0.5));
    return b.vertex(q, p);
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto q = [&](int di, int dj) {
            std::array<int, 3> c{};
            c[axis] = side * n;
            c[u] = i + di;
            c[w] = j + dj;
            return vertex(c);
          };
          const int32_t a = q(0, 0), bb = q(1, 0), c = q(1, 1), d = q(0, 1);
          // (u, w, axis) is right-handed, so (a, bb, c) is counter-clockwise seen from +axis.
          if (side == 1) {
            b.faces.push_back({a, bb, c});
            b.faces.push_back({a, c, d});
          } else {
            b.faces.push_back({a, c, bb});
            b.faces.push_back({a, d, c});
          }
        }
    }
  return b.mesh();
}

std::function<double(const Eigen::Vector3d&)> bump_field(double wavelength, uint32_t seed,
                                                         int waves) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> phase(0, 2 * std::numbers::pi);
  std::vector<Eigen::Vector3d> dirs;
  std::vector<double> phases;
  for (int k = 0; k < waves; ++k) {
    Eigen::Vector3d d(gauss(rng), gauss(rng), gauss(rng));
    dirs.push_back(d.normalized());
    phases.push_back(phase(rng));
  }
  const double k = 2 * std::numbers::pi / wavelength;
  return [=](const Eigen::Vector3d& p) {
    double sum = 0;
    for (size_t i = 0; i < dirs.size(); ++i) sum += std::sin(k * dirs[i].dot(p) + phases[i]);
    return sum / static_cast<double>(dirs.size());
  };
}

void displace(TriMesh& mesh, double amplitude,
              const std::function<double(const Eigen::Vector3d&)>& field,
              const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& direction,
              const std::function<bool(const Eigen::Vector3d&)>& mask) {
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    const Eigen::Vector3d p = mesh.V.row(v).transpose();
    if (mask(p)) mesh.V.row(v) = (p + amplitude * field(p) * direction(p)).transpose();
  }
}

void jitter(TriMesh& mesh, double amplitude, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    for (int k = 0; k < 3; ++k) mesh.V(v, k) += u(rng);
}

TriMesh transformed(const TriMesh& mesh, const Eigen::Vector3d& axis, double angle,
                    const Eigen::Vector3d& t, double s) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  TriMesh out = mesh;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    out.V.row(v) = (s * (R * mesh.V.row(v).transpose()) + t).transpose();
  return out;
}

double mean_edge(const TriMesh& mesh) {
  double sum = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      sum += (mesh.V.row(mesh.F(f, k)) - mesh.V.row(mesh.F(f, (k + 1) % 3))).norm();
  return sum / static_cast<double>(3 * mesh.F.rows());
}

}  // namespace asperity::shapes
