#pragma once
/// \file hash.h
/// \brief FNV-1a, 64 bits (Fowler, Noll, Vo): a fast non-cryptographic hash of bytes, for
/// telling whether a file or a description changed (the batch resume fingerprint). Not for
/// anything an adversary chooses.

#include <cstdint>
#include <string_view>

namespace asperity {

/// The FNV-1a 64-bit offset basis: the hash of no bytes.
inline constexpr uint64_t kFnv1a64Basis = 0xcbf29ce484222325ULL;

/// FNV-1a of `bytes`, continuing from `hash` (a hash of earlier bytes, or the basis), so that
/// a stream can be hashed piece by piece: fnv1a64(b, fnv1a64(a)) == fnv1a64(a + b).
constexpr uint64_t fnv1a64(std::string_view bytes, uint64_t hash = kFnv1a64Basis) {
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ULL;  // the FNV 64-bit prime
  }
  return hash;
}

}  // namespace asperity
