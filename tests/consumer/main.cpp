// Computes the roughness of a noisy sphere with an installed asperity and checks that the
// noisy half is the rough one. Exit 0 on success.
#include <asperity/core/mesh.h>
#include <asperity/roughness/roughness.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  // A UV sphere with a seeded bump pattern on its upper half.
  const int rings = 60, around = 120;
  asperity::TriMesh m;
  m.V.resize((rings - 1) * around + 2, 3);
  m.V.row(0) << 0, 1, 0;
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < around; ++j) {
      const double t = M_PI * i / rings, p = 2 * M_PI * j / around;
      const double bump = std::cos(t) > 0.2 ? 1 + 0.01 * std::sin(37.0 * j + 11.0 * i) : 1;
      m.V.row(1 + (i - 1) * around + j) << bump * std::sin(t) * std::cos(p), bump * std::cos(t),
          bump * std::sin(t) * std::sin(p);
    }
  const int south = static_cast<int>(m.V.rows()) - 1;
  m.V.row(south) << 0, -1, 0;
  std::vector<std::array<int, 3>> faces;
  for (int j = 0; j < around; ++j) faces.push_back({0, 1 + (j + 1) % around, 1 + j});
  for (int i = 1; i < rings - 1; ++i)
    for (int j = 0; j < around; ++j) {
      const int a = 1 + (i - 1) * around + j, b = 1 + (i - 1) * around + (j + 1) % around;
      faces.push_back({a, b, a + around});
      faces.push_back({b, b + around, a + around});
    }
  for (int j = 0; j < around; ++j) {
    const int base = 1 + (rings - 2) * around;
    faces.push_back({south, base + j, base + (j + 1) % around});
  }
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f)
    m.F.row(static_cast<Eigen::Index>(f)) << faces[f][0], faces[f][1], faces[f][2];
  asperity::require_valid(m);
  const asperity::Roughness r = asperity::compute_roughness(m, {.scale = 0.03});
  double top = 0, bottom = 0;
  int nt = 0, nb = 0;
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    if (m.V(v, 1) > 0.4) top += r.roughness[v], ++nt;
    if (m.V(v, 1) < -0.4) bottom += r.roughness[v], ++nb;
  }
  std::printf("consumer: mean roughness %.4g (bumpy half) vs %.4g (smooth half)\n", top / nt,
              bottom / nb);
  return top / nt > 10 * (bottom / nb) + 1e-12 ? 0 : 1;
}
