#pragma once
/// \file attacks.h
/// \brief Seeded geometric attacks on a watermarked mesh (connectivity kept); the
/// registration that undoes a similarity attack is in registration.h.
#include <cstdint>

#include "asperity/core/mesh.h"

namespace asperity {

/// Adds U(-E, E) to every coordinate; E in units of L (largest bbox side). Range E >= 0.
Positions attack_noise(const TriMesh& mesh, double amplitude, uint64_t seed);

/// Multiplies each axis, about the bounding-box centre, by a factor drawn in [1 - S, 1 + S];
/// S in [0, 1).
Positions attack_scale_nonuniform(const TriMesh& mesh, double s_max, uint64_t seed);

/// N steps of the uniform umbrella operator p <- p + gamma (mean of 1-ring - p), Jacobi
/// update (spec section 9.3); gamma in (0, 1], default 0.5. Isolated vertices stay.
Positions attack_smooth(const TriMesh& mesh, int steps, double gamma = 0.5);

/// B-bit uniform quantization on the cubic grid of side L anchored at the bbox minimum,
/// cell centres (spec section 9.2); B in [1, 30]. Error per coordinate <= L / 2^(B+1).
Positions attack_quantize(const TriMesh& mesh, int bits);

/// A random similarity p -> s R p + t: R uniform over rotations, s = 2^U(-1, 1), t with each
/// component U(-L, L).
Positions attack_similarity(const TriMesh& mesh, uint64_t seed);

}  // namespace asperity
