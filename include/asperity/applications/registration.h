#pragma once
/// \file registration.h
/// \brief Rigid-plus-scale registration of a mesh onto another with the same vertices, used
/// before extracting a watermark after a similarity attack.

#include "asperity/core/mesh.h"

namespace asperity {

/// The similarity (s, R, t) minimising sum |s R y_i + t - x_i|^2 over corresponding vertices
/// (Umeyama 1991: SVD of the cross-covariance, reflection excluded, closed-form scale),
/// applied to `suspect` so that it lies on `original`. Correspondence is by index, which a
/// connectivity-preserving attack keeps.
/// \throws InvalidInput when the vertex counts differ or the suspect is degenerate.
Positions register_similarity(const TriMesh& original, const TriMesh& suspect);

}  // namespace asperity
