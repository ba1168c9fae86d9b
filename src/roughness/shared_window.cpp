#include "roughness/shared_window.h"

#include <cpuid.h>
#include <emmintrin.h>
#include <immintrin.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/huge_pages.h"
#include "roughness/window_geometry.h"

namespace asperity::detail {
namespace {

// For each byte value, the positions of its set bits, one per byte from the lowest: the
// lanes of a crossing are listed a byte of its mask at a time.
constexpr std::array<uint64_t, 256> kByteLanes = [] {
  std::array<uint64_t, 256> t{};
  for (uint32_t b = 0; b < 256; ++b)
    for (uint32_t j = 0, k = 0; j < 8; ++j)
      if ((b >> j) & 1u) t[b] |= uint64_t{j} << (8 * k++);
  return t;
}();

// The centres of a group, one lane each, as separate coordinate arrays; unused lanes are NaN,
// so that every comparison with them is false.
struct CentreLanes {
  alignas(64) double x[SharedWindowBuilder::kMaxLanes];
  alignas(64) double y[SharedWindowBuilder::kMaxLanes];
  alignas(64) double z[SharedWindowBuilder::kMaxLanes];
};

// Bit l of out[i]: |p(verts[i]) - centre l|^2 < r2, computed as WindowBuilder does:
// b = p - centre, then (bx bx + by by) + bz bz, a strict comparison. Lanes in [0, lanes)
// rounded up to a multiple of 4. Only intrinsics: no function of external linkage is
// compiled for AVX2, and neither version contracts into FMA (the AVX2 one is compiled
// without it, the file with -ffp-contract=off).
// The masks of n slots.
void inside_masks_sse2(const CentreLanes& c, int lanes, double r2, const double* pos,
                       SharedWindowSlot* slots, size_t n) {
  const __m128d rr = _mm_set1_pd(r2);
  for (size_t i = 0; i < n; ++i) {
    const double* p = pos + 3 * static_cast<size_t>(slots[i].vertex);
    const __m128d px = _mm_set1_pd(p[0]), py = _mm_set1_pd(p[1]), pz = _mm_set1_pd(p[2]);
    uint64_t m = 0;
    for (int k = 0; k < lanes; k += 2) {
      const __m128d dx = _mm_sub_pd(px, _mm_load_pd(c.x + k));
      const __m128d dy = _mm_sub_pd(py, _mm_load_pd(c.y + k));
      const __m128d dz = _mm_sub_pd(pz, _mm_load_pd(c.z + k));
      const __m128d d2 =
          _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
      m |= static_cast<uint64_t>(_mm_movemask_pd(_mm_cmplt_pd(d2, rr))) << k;
    }
    slots[i].inside = m;
  }
}

__attribute__((target("avx2"))) void inside_masks_avx2(const CentreLanes& c, int lanes, double r2,
                                                       const double* pos, SharedWindowSlot* slots,
                                                       size_t n) {
  const __m256d rr = _mm256_set1_pd(r2);
  for (size_t i = 0; i < n; ++i) {
    const double* p = pos + 3 * static_cast<size_t>(slots[i].vertex);
    const __m256d px = _mm256_set1_pd(p[0]), py = _mm256_set1_pd(p[1]), pz = _mm256_set1_pd(p[2]);
    uint64_t m = 0;
    for (int k = 0; k < lanes; k += 4) {
      const __m256d dx = _mm256_sub_pd(px, _mm256_load_pd(c.x + k));
      const __m256d dy = _mm256_sub_pd(py, _mm256_load_pd(c.y + k));
      const __m256d dz = _mm256_sub_pd(pz, _mm256_load_pd(c.z + k));
      const __m256d d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                       _mm256_mul_pd(dz, dz));
      m |= static_cast<uint64_t>(_mm256_movemask_pd(_mm256_cmp_pd(d2, rr, _CMP_LT_OQ))) << k;
    }
    slots[i].inside = m;
  }
}

// The same eight lanes at a time, where the CPU has AVX-512 (the mask comes out of the
// comparison itself).
__attribute__((target("avx512f"))) void inside_masks_avx512(const CentreLanes& c, int lanes,
                                                            double r2, const double* pos,
                                                            SharedWindowSlot* slots, size_t n) {
  const __m512d rr = _mm512_set1_pd(r2);
  for (size_t i = 0; i < n; ++i) {
    const double* p = pos + 3 * static_cast<size_t>(slots[i].vertex);
    const __m512d px = _mm512_set1_pd(p[0]), py = _mm512_set1_pd(p[1]), pz = _mm512_set1_pd(p[2]);
    uint64_t m = 0;
    for (int k = 0; k < lanes; k += 8) {
      const __m512d dx = _mm512_sub_pd(px, _mm512_load_pd(c.x + k));
      const __m512d dy = _mm512_sub_pd(py, _mm512_load_pd(c.y + k));
      const __m512d dz = _mm512_sub_pd(pz, _mm512_load_pd(c.z + k));
      const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                       _mm512_mul_pd(dz, dz));
      m |= static_cast<uint64_t>(_mm512_cmp_pd_mask(d2, rr, _CMP_LT_OQ)) << k;
    }
    slots[i].inside = m;
  }
}

// t of sphere_exit for n edge points, f = a - o (a the member, o the centre) and d = b - a,
// four at a time: the same operations as sphere_exit in every lane (the operands of one of
// the two quotients are selected, as are the early 1 and the clamp), so the same bits. n is padded
// to a multiple of 4 by the caller.
__attribute__((target("avx2"))) void sphere_exits_avx2(const double* fx, const double* fy,
                                                       const double* fz, const double* dx,
                                                       const double* dy, const double* dz, size_t n,
                                                       double r2, double* t) {
  const __m256d rr = _mm256_set1_pd(r2), zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d lo = _mm256_set1_pd(std::numeric_limits<double>::min());
  const __m256d sign = _mm256_set1_pd(-0.0);
  for (size_t i = 0; i < n; i += 4) {
    const __m256d px = _mm256_loadu_pd(fx + i), py = _mm256_loadu_pd(fy + i),
                  pz = _mm256_loadu_pd(fz + i);
    const __m256d qx = _mm256_loadu_pd(dx + i), qy = _mm256_loadu_pd(dy + i),
                  qz = _mm256_loadu_pd(dz + i);
    const __m256d dd = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(qx, qx), _mm256_mul_pd(qy, qy)),
                                     _mm256_mul_pd(qz, qz));
    const __m256d q = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(px, qx), _mm256_mul_pd(py, qy)),
                                    _mm256_mul_pd(pz, qz));
    const __m256d c =
        _mm256_sub_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(px, px), _mm256_mul_pd(py, py)),
                                    _mm256_mul_pd(pz, pz)),
                      rr);
    // std::max(0.0, v) is v when 0 < v, else 0 (NaN too): MAXPD(v, 0) returns 0 in both.
    const __m256d s = _mm256_sqrt_pd(
        _mm256_max_pd(_mm256_sub_pd(_mm256_mul_pd(q, q), _mm256_mul_pd(dd, c)), zero));
    // One division of the selected operands: a quotient is the same bits whether its
    // operands or the quotients of both pairs are selected.
    const __m256d pos = _mm256_cmp_pd(q, zero, _CMP_GE_OQ);
    const __m256d num = _mm256_blendv_pd(_mm256_sub_pd(s, q), _mm256_xor_pd(c, sign), pos);
    const __m256d den = _mm256_blendv_pd(dd, _mm256_add_pd(q, s), pos);
    __m256d r = _mm256_div_pd(num, den);
    r = _mm256_blendv_pd(r, one, _mm256_cmp_pd(one, r, _CMP_LT_OQ));    // std::clamp: hi < t
    r = _mm256_blendv_pd(r, lo, _mm256_cmp_pd(r, lo, _CMP_LT_OQ));      // t < lo
    r = _mm256_blendv_pd(one, r, _mm256_cmp_pd(dd, zero, _CMP_GT_OQ));  // !(dd > 0): 1
    _mm256_storeu_pd(t + i, r);
  }
}

// The member a and the edge vector d = b - a of every crossing, coordinate by coordinate
// (ax ay az dx dy dz, each `stride` long, with room for 8 entries read beyond the last).
struct CrossingEnds {
  const double* at;
  size_t stride;
  const double* operator[](int k) const { return at + static_cast<size_t>(k) * stride; }
};

// Entry l of each lane of a 64-entry table (l < 64), by permutations of its four quarters.
[[gnu::always_inline]] inline __attribute__((target("avx512f"))) __m512d lane_entry(
    const double* table, __m512i l) {
  const __m512d q0 = _mm512_permutex2var_pd(_mm512_load_pd(table), l, _mm512_load_pd(table + 8));
  const __m512d q1 =
      _mm512_permutex2var_pd(_mm512_load_pd(table + 16), l, _mm512_load_pd(table + 24));
  const __m512d q2 =
      _mm512_permutex2var_pd(_mm512_load_pd(table + 32), l, _mm512_load_pd(table + 40));
  const __m512d q3 =
      _mm512_permutex2var_pd(_mm512_load_pd(table + 48), l, _mm512_load_pd(table + 56));
  const __mmask8 b4 = _mm512_test_epi64_mask(l, _mm512_set1_epi64(16));
  const __mmask8 b5 = _mm512_test_epi64_mask(l, _mm512_set1_epi64(32));
  return _mm512_mask_blend_pd(b5, _mm512_mask_blend_pd(b4, q0, q1),
                              _mm512_mask_blend_pd(b4, q2, q3));
}

// The exit parameters t of edge points [0, n) at AVX-512 (F and DQ), eight at a time and
// without the staging of sphere_exits_avx2: the points of a crossing are consecutive, so
// eight consecutive points lie on at most eight consecutive crossings, whose a and d are
// loaded once and permuted to the points, as are the lane centres. f = a - centre and then
// the operations of sphere_exit (as sphere_exits_avx2, with mask blends for the
// selections), so the same bits. With `points`, also the edge
// points a + t d (as x, y, z triples). Reads up to 7 lane bytes and crossing indices beyond
// n and writes up to 7 results beyond n (not used: the lane is masked to 6 bits, and a
// permutation index reads no memory).
__attribute__((target("avx512f,avx512dq"))) void point_exits_avx512(
    const CrossingEnds& e, const CentreLanes& c, const uint8_t* lane, const int32_t* crossing,
    size_t n, double r2, double* t, double* points) {
  const __m512d rr = _mm512_set1_pd(r2), zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const __m512d lo = _mm512_set1_pd(std::numeric_limits<double>::min());
  const __m512d sign = _mm512_set1_pd(-0.0);
  const __m512i lane_bits = _mm512_set1_epi64(SharedWindowBuilder::kMaxLanes - 1);
  // x y z of eight points into three vectors of triples: each from two permutations.
  const __m512i xy0 = _mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10);
  const __m512i z0 = _mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7);
  const __m512i xy1 = _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5);
  const __m512i z1 = _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7);
  const __m512i xy2 = _mm512_setr_epi64(13, 0, 6, 14, 0, 7, 15, 0);
  const __m512i z2 = _mm512_setr_epi64(0, 13, 2, 3, 14, 5, 6, 15);
  for (size_t i = 0; i < n; i += 8) {
    const int32_t c0 = crossing[i];
    // The zero-masked forms with every lane set are the plain ones (GCC 12's plain ones read
    // an undefined register, which -Wmaybe-uninitialized reports). MAXPD(v, 0) returns 0 for
    // NaN too, as std::max(0.0, v) does.
    const __m512i rel = _mm512_maskz_cvtepi32_epi64(
        0xFF, _mm256_sub_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(crossing + i)),
                               _mm256_set1_epi32(c0)));
    const auto u0 = static_cast<size_t>(c0);
    __m512d at[6];
    for (int k = 0; k < 6; ++k)
      at[k] = _mm512_maskz_permutexvar_pd(0xFF, rel, _mm512_loadu_pd(e[k] + u0));
    const __m512i l =
        _mm512_and_si512(_mm512_maskz_cvtepu8_epi64(
                             0xFF, _mm_loadl_epi64(reinterpret_cast<const __m128i*>(lane + i))),
                         lane_bits);
    const __m512d px = _mm512_sub_pd(at[0], lane_entry(c.x, l));
    const __m512d py = _mm512_sub_pd(at[1], lane_entry(c.y, l));
    const __m512d pz = _mm512_sub_pd(at[2], lane_entry(c.z, l));
    const __m512d qx = at[3], qy = at[4], qz = at[5];
    const __m512d dd = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(qx, qx), _mm512_mul_pd(qy, qy)),
                                     _mm512_mul_pd(qz, qz));
    const __m512d q = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(px, qx), _mm512_mul_pd(py, qy)),
                                    _mm512_mul_pd(pz, qz));
    const __m512d cc =
        _mm512_sub_pd(_mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(px, px), _mm512_mul_pd(py, py)),
                                    _mm512_mul_pd(pz, pz)),
                      rr);
    const __m512d s = _mm512_maskz_sqrt_pd(
        0xFF,
        _mm512_maskz_max_pd(0xFF, _mm512_sub_pd(_mm512_mul_pd(q, q), _mm512_mul_pd(dd, cc)), zero));
    const __mmask8 pos = _mm512_cmp_pd_mask(q, zero, _CMP_GE_OQ);  // one division, as above
    const __m512d num = _mm512_mask_blend_pd(pos, _mm512_sub_pd(s, q), _mm512_xor_pd(cc, sign));
    const __m512d den = _mm512_mask_blend_pd(pos, dd, _mm512_add_pd(q, s));
    __m512d r = _mm512_div_pd(num, den);
    r = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(one, r, _CMP_LT_OQ), r, one);    // hi < t
    r = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(r, lo, _CMP_LT_OQ), r, lo);      // t < lo
    r = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(dd, zero, _CMP_GT_OQ), one, r);  // !(dd > 0): 1
    _mm512_storeu_pd(t + i, r);
    if (points == nullptr) continue;
    // a + t d, the operations of Eigen's a + t * (b - a).
    const __m512d x = _mm512_add_pd(at[0], _mm512_mul_pd(r, qx));
    const __m512d y = _mm512_add_pd(at[1], _mm512_mul_pd(r, qy));
    const __m512d z = _mm512_add_pd(at[2], _mm512_mul_pd(r, qz));
    double* const out = points + 3 * i;
    _mm512_storeu_pd(out, _mm512_permutex2var_pd(_mm512_permutex2var_pd(x, xy0, y), z0, z));
    _mm512_storeu_pd(out + 8, _mm512_permutex2var_pd(_mm512_permutex2var_pd(x, xy1, y), z1, z));
    _mm512_storeu_pd(out + 16, _mm512_permutex2var_pd(_mm512_permutex2var_pd(x, xy2, y), z2, z));
  }
}

// counts[l] += the number of the n crossings that lane l crosses, by byte counters (AVX-512
// BW) emptied before they can overflow.
__attribute__((target("avx512f,avx512bw"))) void lane_counts_avx512(const SharedCrossing* crossings,
                                                                    size_t n, size_t* counts) {
  alignas(64) uint8_t bytes[SharedWindowBuilder::kMaxLanes];
  for (size_t first = 0; first < n; first += 255) {
    const size_t last = std::min(n, first + 255);
    __m512i acc = _mm512_setzero_si512();
    for (size_t u = first; u < last; ++u)
      acc = _mm512_sub_epi8(acc, _mm512_movm_epi8(crossings[u].lanes));  // -(-1) per lane
    _mm512_store_si512(bytes, acc);
    for (int l = 0; l < SharedWindowBuilder::kMaxLanes; ++l) counts[l] += bytes[l];
  }
}

// half_segment_sums, one point: the operations of Eigen's 0.5 * (y - x).norm() summed over
// the two segments (0 + h0 + h1 is h0 + h1: the halves are not negative).
double half_segments(const double* x, const double* y0, const double* y1) {
  const double ax = y0[0] - x[0], ay = y0[1] - x[1], az = y0[2] - x[2];
  const double bx = y1[0] - x[0], by = y1[1] - x[1], bz = y1[2] - x[2];
  return 0.5 * std::sqrt((ax * ax + ay * ay) + az * az) +
         0.5 * std::sqrt((bx * bx + by * by) + bz * bz);
}

// The doubles at base[index[i]] (_mm256_i32gather_pd with its undefined source, which GCC 12
// warns about, made explicit).
__attribute__((target("avx2"))) __m256d gather(const double* base, __m128i index) {
  return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, index,
                                  _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), 8);
}

// The same four points at a time: the other ends are gathered (3 doubles per point), the
// square roots, which dominated the scalar loop, are formed four at a time.
__attribute__((target("avx2"))) void half_segment_sums_avx2(const double* pts,
                                                            const int32_t* others, size_t n,
                                                            double* weights) {
  const __m256d half = _mm256_set1_pd(0.5);
  const __m256i split = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
  size_t p = 0;
  for (; p + 4 <= n; p += 4) {
    // The four points' coordinates, from three loads: a = (x0 y0 z0 x1), b = (y1 z1 x2 y2),
    // c = (z2 x3 y3 z3); the blends give (x0 x3 x2 x1), (y1 y0 y3 y2) and (z2 z1 z0 z3),
    // which the permutations put in order.
    const double* const x = pts + 3 * p;
    const __m256d a = _mm256_loadu_pd(x), b = _mm256_loadu_pd(x + 4), c = _mm256_loadu_pd(x + 8);
    const __m256d xx =
        _mm256_permute4x64_pd(_mm256_blend_pd(_mm256_blend_pd(a, b, 0b0100), c, 0b0010), 0x6C);
    const __m256d xy =
        _mm256_permute_pd(_mm256_blend_pd(_mm256_blend_pd(a, b, 0b1001), c, 0b0100), 0b0101);
    const __m256d xz =
        _mm256_permute4x64_pd(_mm256_blend_pd(_mm256_blend_pd(a, b, 0b0010), c, 0b1001), 0xC6);
    // The others of the four points, face 0 in the low half and face 1 in the high half, times 3.
    __m256i o = _mm256_permutevar8x32_epi32(
        _mm256_loadu_si256(reinterpret_cast<const __m256i*>(others + 2 * p)), split);
    o = _mm256_add_epi32(o, _mm256_add_epi32(o, o));
    __m256d sum = _mm256_setzero_pd();
    for (int k = 0; k < 2; ++k) {
      const __m128i ok = k == 0 ? _mm256_castsi256_si128(o) : _mm256_extracti128_si256(o, 1);
      const __m256d dx = _mm256_sub_pd(gather(pts, ok), xx);
      const __m256d dy = _mm256_sub_pd(gather(pts + 1, ok), xy);
      const __m256d dz = _mm256_sub_pd(gather(pts + 2, ok), xz);
      const __m256d d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                       _mm256_mul_pd(dz, dz));
      const __m256d h = _mm256_mul_pd(half, _mm256_sqrt_pd(d2));
      sum = k == 0 ? h : _mm256_add_pd(sum, h);
    }
    _mm256_storeu_pd(weights + p, sum);
  }
  for (; p < n; ++p)
    weights[p] = half_segments(pts + 3 * p, pts + 3 * static_cast<size_t>(others[2 * p]),
                               pts + 3 * static_cast<size_t>(others[2 * p + 1]));
}

// Where SharedWindowBuilder::build lists the edge points of its crossings.
struct ListedPoints {
  SharedCrossing* crossings;
  uint8_t* lane;
  int32_t* crossing;
};

// The crossing index of a crossing's `total` points, from position npoints: 16 are written
// whatever the count, more only when needed.
inline void list_crossing(int32_t* crossing, size_t npoints, size_t index, size_t total) {
  const __m128i u = _mm_set1_epi32(static_cast<int32_t>(index));
  for (size_t q = 0; q < 16; q += 4)
    _mm_storeu_si128(reinterpret_cast<__m128i*>(crossing + npoints + q), u);
  for (size_t q = 16; q < total; ++q)  // rarely needed
    crossing[npoints + q] = static_cast<int32_t>(index);
}

// The edge points of crossings [first, last): each crossing's `first`, and the lane and the
// crossing index of each point from position npoints on; returns the new count. Writes up to
// 64 lane bytes and 16 crossing indices beyond a crossing's last point. The lanes of a mask
// are listed a byte at a time from a table (list_points_compress: by one AVX-512 VBMI2 byte
// compression, the same bytes).
size_t list_points(const ListedPoints& out, size_t first, size_t last, size_t npoints) {
  for (size_t index = first; index < last; ++index) {
    SharedCrossing& cr = out.crossings[index];
    const uint64_t lanes = cr.lanes;
    cr.first = static_cast<int32_t>(npoints);
    // Where the lanes of each byte go: the bit counts of the bytes (the first steps of
    // bit_count) and their prefix sums by one multiplication, so that the only chain from
    // one crossing to the next is npoints.
    uint64_t counts = lanes - ((lanes >> 1) & 0x5555555555555555u);
    counts = (counts & 0x3333333333333333u) + ((counts >> 2) & 0x3333333333333333u);
    counts = (counts + (counts >> 4)) & 0x0F0F0F0F0F0F0F0Fu;
    const uint64_t before = counts * 0x0101010101010100u;  // byte j: the counts below it
    for (uint32_t byte = 0; byte < 8; ++byte) {
      const uint64_t listed =
          kByteLanes[(lanes >> (8 * byte)) & 0xFFu] + 0x0808080808080808u * byte;
      std::memcpy(out.lane + npoints + ((before >> (8 * byte)) & 0xFFu), &listed, sizeof listed);
    }
    const size_t total = (counts * 0x0101010101010101u) >> 56;
    list_crossing(out.crossing, npoints, index, total);
    npoints += total;
  }
  return npoints;
}

__attribute__((target("avx512f,avx512bw,avx512vbmi2,popcnt"))) size_t list_points_compress(
    const ListedPoints& out, size_t first, size_t last, size_t npoints) {
  const __m512i iota = _mm512_set_epi8(
      63, 62, 61, 60, 59, 58, 57, 56, 55, 54, 53, 52, 51, 50, 49, 48, 47, 46, 45, 44, 43, 42, 41,
      40, 39, 38, 37, 36, 35, 34, 33, 32, 31, 30, 29, 28, 27, 26, 25, 24, 23, 22, 21, 20, 19, 18,
      17, 16, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  for (size_t index = first; index < last; ++index) {
    SharedCrossing& cr = out.crossings[index];
    const uint64_t lanes = cr.lanes;
    cr.first = static_cast<int32_t>(npoints);
    _mm512_storeu_si512(out.lane + npoints, _mm512_maskz_compress_epi8(lanes, iota));
    const auto total = static_cast<size_t>(__builtin_popcountll(lanes));
    list_crossing(out.crossing, npoints, index, total);
    npoints += total;
  }
  return npoints;
}

// BMI1 and BMI2 (CPUID leaf 7, EBX bits 3 and 8) and LZCNT (leaf 0x80000001, ECX bit 5), read
// from CPUID itself: Clang's __builtin_cpu_supports does not know "bmi", "bmi2" or "lzcnt".
// None of them needs the operating system's support (no new register state).
bool has_bmi_and_lzcnt() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return false;
  const bool bmi = ((b >> 3) & 1u) != 0 && ((b >> 8) & 1u) != 0;
  if (!bmi || !__get_cpuid(0x80000001u, &a, &b, &c, &d)) return false;
  return ((c >> 5) & 1u) != 0;
}

WindowIsa detect_isa() {
  __builtin_cpu_init();
  const bool v3 =
      __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt") && has_bmi_and_lzcnt();
  if (!v3) return WindowIsa::Sse2;
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
                 __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vbmi2")
             ? WindowIsa::Avx512
             : WindowIsa::Avx2;
}

std::atomic<int>& isa_setting() {
  static std::atomic<int> isa{static_cast<int>(detect_isa())};
  return isa;
}

}  // namespace

WindowIsa window_isa() {
  return static_cast<WindowIsa>(isa_setting().load());
}

WindowIsa force_window_isa(WindowIsa isa) {
  isa = std::min(isa, detect_isa());
  return static_cast<WindowIsa>(isa_setting().exchange(static_cast<int>(isa)));
}

const char* window_isa_name(WindowIsa isa) {
  return isa == WindowIsa::Avx512 ? "AVX-512" : isa == WindowIsa::Avx2 ? "AVX2" : "SSE2";
}

void half_segment_sums(const Eigen::Vector3d* points, const int32_t* others, size_t n,
                       double* weights) {
  if (n == 0) return;
  const double* const pts = points->data();
  if (window_isa() >= WindowIsa::Avx2) return half_segment_sums_avx2(pts, others, n, weights);
  for (size_t p = 0; p < n; ++p)
    weights[p] = half_segments(pts + 3 * p, pts + 3 * static_cast<size_t>(others[2 * p]),
                               pts + 3 * static_cast<size_t>(others[2 * p + 1]));
}

SharedWindowBuilder::SharedWindowBuilder(const Adjacency& adjacency) : adjacency_(adjacency) {
  resize_advised(slot_of_, static_cast<size_t>(adjacency.num_vertices()), 0);
}

void SharedWindowBuilder::build(const Positions& P, std::span<const int32_t> centres, double r,
                                bool lane_lists, bool point_positions) {
  if (window_isa() >= WindowIsa::Avx2)
    build_v3(P, centres, r, lane_lists, point_positions);
  else
    build_body(P, centres, r, lane_lists, point_positions);
}

ASPERITY_V3 void SharedWindowBuilder::build_v3(const Positions& P, std::span<const int32_t> centres,
                                               double r, bool lane_lists, bool point_positions) {
  build_body(P, centres, r, lane_lists, point_positions);
}

[[gnu::always_inline]] inline void SharedWindowBuilder::build_body(const Positions& P,
                                                                   std::span<const int32_t> centres,
                                                                   double r, bool lane_lists,
                                                                   bool point_positions) {
  for (size_t i = 0; i < nslots_; ++i) slot_of_[slots_[i].vertex] = 0;  // forget the last group
  nslots_ = njoined_ = ncrossings_ = npoints_ = 0;
  for (auto& e : edges_) e.clear();
  counts_.fill(0);
  expansions_ = scans_ = row_probes_ = 0;
  lanes_ = static_cast<int>(std::min<size_t>(centres.size(), kMaxLanes));
  const int test_lanes = (lanes_ + 3) & ~3;
  const double r2 = r * r;
  const double* const pos = P.data();
  const int32_t* const offsets = adjacency_.offsets.data();
  const int32_t* const neighbors = adjacency_.neighbors.data();
  const int32_t* const edges = adjacency_.edge_of.data();
  const WindowIsa isa = window_isa();

  CentreLanes c;
  std::fill(std::begin(c.x), std::end(c.x), std::numeric_limits<double>::quiet_NaN());
  std::fill(std::begin(c.y), std::end(c.y), std::numeric_limits<double>::quiet_NaN());
  std::fill(std::begin(c.z), std::end(c.z), std::numeric_limits<double>::quiet_NaN());
  // Room for n more slots, and for one join entry per slot (a slot joins its first window
  // once) plus the one written ahead.
  auto reserve = [&](size_t n) {
    if (slots_.size() < nslots_ + n) {
      const size_t size = std::max(nslots_ + n, 2 * slots_.size());
      slots_.resize(size);
      joined_.resize(size + 1);
    }
  };
  // Ball masks of the slots from `first` on.
  const bool wide_test = isa == WindowIsa::Avx512;
  const int test_lanes8 = (lanes_ + 7) & ~7;
  auto test_from = [&](size_t first) {
    if (wide_test)
      inside_masks_avx512(c, test_lanes8, r2, pos, slots_.data() + first, nslots_ - first);
    else if (isa == WindowIsa::Avx2)
      inside_masks_avx2(c, test_lanes, r2, pos, slots_.data() + first, nslots_ - first);
    else
      inside_masks_sse2(c, test_lanes, r2, pos, slots_.data() + first, nslots_ - first);
  };

  // The counters live in locals until the end of the build: the 64-bit mask stores below
  // could alias a size_t member, which would keep them in memory (a store and a reload per
  // neighbour scanned).
  size_t nslots = 0, njoined = 0;
  int64_t expansions = 0, scans = 0;
  reserve(static_cast<size_t>(lanes_));
  for (int l = 0; l < lanes_; ++l) {
    const int32_t v = centres_[l] = centres[l];
    c.x[l] = pos[3 * v];
    c.y[l] = pos[3 * v + 1];
    c.z[l] = pos[3 * v + 2];
    slots_[nslots] = {0, 0, 0, v, -1};
    slot_of_[v] = static_cast<int32_t>(++nslots);
  }
  nslots_ = nslots;
  test_from(0);
  if (queue_.size() < static_cast<size_t>(lanes_)) queue_.resize(kMaxLanes);
  size_t tail = 0;
  // A centre belongs to its window whatever the test says (as in WindowBuilder).
  for (int l = 0; l < lanes_; ++l) {
    slots_[l].inside |= uint64_t{1} << l;
    slots_[l].member = slots_[l].pending = uint64_t{1} << l;
    queue_[tail++] = joined_[njoined++] = l;
  }
  int32_t* const slot_of = slot_of_.data();

  // Breadth-first over the union, without data-dependent branches (whether a neighbour joins
  // some window is unpredictable): every neighbour is written to the queue and to the join
  // list, and the write positions advance by the outcome. A slot is expanded once per wave
  // of windows it joins, and the crossings below scan the neighbours of every member once
  // more, so the slots of a vertex's neighbours are listed at its first expansion and read
  // from there (one load instead of the neighbour and then its slot).
  size_t nlisted = 0;
  for (size_t head = 0; head < tail; ++head) {
    const int32_t s = queue_[head];
    const uint64_t gained = slots_[s].pending;
    slots_[s].pending = 0;
    const int32_t a = slots_[s].vertex;
    const int32_t begin = offsets[a], end = offsets[a + 1];
    const auto degree = static_cast<size_t>(end - begin);
    ++expansions;
    scans += end - begin;
    if (slots_[s].neighbours < 0) {  // first expansion: every neighbour gets a slot and a ball mask
      reserve(degree);
      if (neighbour_slots_.size() < nlisted + degree)
        neighbour_slots_.resize(2 * (nlisted + degree));
      const size_t first = nslots;
      Slot* const slots = slots_.data();
      int32_t* const listed = neighbour_slots_.data() + nlisted;
      // Only the vertex of every candidate slot is written; the fresh ones are cleared below.
      for (int32_t k = begin; k < end; ++k) {
        const int32_t b = neighbors[k];
        const int32_t known = slot_of[b];
        const bool fresh = known == 0;
        slots[nslots].vertex = b;
        // Selected by a mask: GCC 12 makes a conditional jump of the plain selection.
        const int32_t fresh_mask = -static_cast<int32_t>(fresh);
        const int32_t sb =
            (static_cast<int32_t>(nslots) & fresh_mask) | ((known - 1) & ~fresh_mask);
        slot_of[b] = sb + 1;
        listed[k - begin] = sb;
        nslots += fresh;
      }
      for (size_t i = first; i < nslots; ++i) {
        slots[i].member = slots[i].pending = 0;
        slots[i].neighbours = -1;
      }
      nslots_ = nslots;
      test_from(first);
      slots[s].neighbours = static_cast<int32_t>(nlisted);
      nlisted += degree;
    }
    if (queue_.size() < tail + degree + 1) queue_.resize(2 * (tail + degree + 1));
    Slot* const slots = slots_.data();
    int32_t* const queue = queue_.data();
    int32_t* const joined = joined_.data();
    const int32_t* const listed = neighbour_slots_.data() + slots[s].neighbours;
    for (size_t j = 0; j < degree; ++j) {
      const int32_t sb = listed[j];
      Slot& nb = slots[sb];
      const uint64_t joins = gained & nb.inside & ~nb.member;
      const bool any = joins != 0;
      queue[tail] = sb;
      tail += any & (nb.pending == 0);
      joined[njoined] = sb;
      njoined += any & (nb.member == 0);
      nb.member |= joins;
      nb.pending |= joins;
    }
  }
  njoined_ = njoined;
  expansions_ = expansions;
  scans_ = scans;

  // Crossings: for each member, every neighbour outside the ball of a window it belongs to,
  // once for all those windows. Branch-free like the traversal (whether a neighbour is
  // crossed is unpredictable): every candidate is written and the count advances by the
  // outcome. Most candidates are not crossed, so their edge points are listed afterwards.
  // The crossing index of the neighbours of each member sit at the same offsets as their
  // slots in neighbour_slots_ (a member has been expanded, so it has them).
  size_t ncrossings = 0;
  if (crossing_at_.size() < nlisted) crossing_at_.resize(2 * nlisted);
  int32_t* const crossing_at = crossing_at_.data();
  const Slot* const slots = slots_.data();
  for (size_t i = 0; i < njoined; ++i) {
    Slot& sa = slots_[joined_[i]];
    const int32_t a = sa.vertex;
    const uint64_t member = sa.member;
    const int32_t begin = offsets[a], end = offsets[a + 1];
    const auto degree = static_cast<size_t>(end - begin);
    if (crossings_.size() < ncrossings + degree + 1)
      crossings_.resize(2 * (ncrossings + degree + 1));
    const int32_t row = sa.neighbours;
    SharedCrossing* const out = crossings_.data();
    int32_t* const at = crossing_at + row;
    const int32_t* const listed = neighbour_slots_.data() + row;
    for (int32_t k = begin; k < end; ++k) {
      const int32_t b = neighbors[k];
      const uint64_t lanes = member & ~slots[listed[k - begin]].inside;
      const auto index = static_cast<int32_t>(ncrossings);
      const int32_t crossed = -static_cast<int32_t>(lanes != 0);  // all ones or 0
      out[ncrossings] = {lanes, a, b, edges[k], 0, k, row};
      at[k - begin] = (index & crossed) | ~crossed;  // or -1
      ncrossings += lanes != 0;
    }
  }
  ncrossings_ = ncrossings;

  // The edge points of the crossings (lane and crossing of each), without branches either
  // (how many windows cross an edge is unpredictable).
  size_t npoints = 0;
  ListedPoints out{crossings_.data(), point_lane_.data(), point_crossing_.data()};
  // Room for a crossing's points (at most 64) and for what is written ahead: 64 lane bytes,
  // 16 crossing indices.
  constexpr size_t kAhead = 80;
  for (size_t first = 0; first < ncrossings;) {
    // The crossings whose points surely fit (at most 64 each) in the room there is.
    if (point_lane_.size() < npoints + kAhead + 64) {
      point_lane_.resize(2 * (npoints + kAhead + 64));
      point_crossing_.resize(point_lane_.size());
      out.lane = point_lane_.data();
      out.crossing = point_crossing_.data();
    }
    const size_t room = (point_lane_.size() - npoints - kAhead) / 64;
    const size_t last = std::min(ncrossings, first + std::max<size_t>(room, 1));
    npoints = isa == WindowIsa::Avx512 ? list_points_compress(out, first, last, npoints)
                                       : list_points(out, first, last, npoints);
    first = last;
  }
  npoints_ = npoints;

  // The exit parameter of every edge point, with the centre of its lane: one flat loop over
  // the points (a loop over the lanes of each crossing would end at unpredictable counts).
  if (exits_.size() < npoints_ + kStage) exits_.resize(2 * npoints_ + kStage);
  double* const t = exits_.data();
  npositions_ = 0;
  if (isa == WindowIsa::Avx512) {
    // a and d once per crossing (the subtractions of the staging below, once for all the
    // crossing's points), the per-lane counts from the masks, then the points in registers
    // (and, for the smoothing, the edge points themselves).
    const size_t stride = ncrossings + 8;
    if (ends_.size() < 6 * stride) ends_.resize(12 * stride);
    double* const e = ends_.data();
    for (size_t u = 0; u < ncrossings; ++u) {
      const double* const pa = pos + 3 * crossings_[u].inside;
      const double* const pb = pos + 3 * crossings_[u].outside;
      e[u] = pa[0];
      e[stride + u] = pa[1];
      e[2 * stride + u] = pa[2];
      e[3 * stride + u] = pb[0] - pa[0];
      e[4 * stride + u] = pb[1] - pa[1];
      e[5 * stride + u] = pb[2] - pa[2];
    }
    lane_counts_avx512(crossings_.data(), ncrossings, counts_.data());
    double* formed = nullptr;
    if (point_positions) {
      if (positions_.size() < npoints_ + 8) positions_.resize(2 * npoints_ + 8);
      formed = positions_.data()->data();
      npositions_ = npoints_;
    }
    point_exits_avx512({e, stride}, c, point_lane_.data(), point_crossing_.data(), npoints_, r2, t,
                       formed);
  }
  // Below AVX-512 the operands of each point are formed here: the SSE2 path computes the
  // exits one by one, the AVX2 one stages them a chunk at a time, so that they stay in the L1
  // cache, for sphere_exits_avx2.
  const bool wide = isa == WindowIsa::Avx2;
  double* const st = stage_.data();
  for (size_t first = 0; first < (isa == WindowIsa::Avx512 ? 0 : npoints_); first += kStage) {
    const size_t n = std::min(kStage, npoints_ - first);
    for (size_t i = 0; i < n; ++i) {
      const size_t p = first + i;
      const int l = point_lane_[p];
      const SharedCrossing& cr = crossings_[static_cast<size_t>(point_crossing_[p])];
      ++counts_[l];
      const double* const pa = pos + 3 * cr.inside;
      const double* const pb = pos + 3 * cr.outside;
      const double dx = pb[0] - pa[0], dy = pb[1] - pa[1], dz = pb[2] - pa[2];
      const double fx = pa[0] - c.x[l], fy = pa[1] - c.y[l], fz = pa[2] - c.z[l];
      if (!wide) {
        t[p] = sphere_exit(fx, fy, fz, dx, dy, dz, r2);
        continue;
      }
      st[i] = fx;
      st[kStage + i] = fy;
      st[2 * kStage + i] = fz;
      st[3 * kStage + i] = dx;
      st[4 * kStage + i] = dy;
      st[5 * kStage + i] = dz;
    }
    if (!wide) continue;
    const size_t padded = (n + 3) & ~size_t{3};
    for (size_t i = n; i < padded; ++i)  // the padding repeats the last point
      for (size_t k = 0; k < 6; ++k) st[k * kStage + i] = st[k * kStage + n - 1];
    sphere_exits_avx2(st, st + kStage, st + 2 * kStage, st + 3 * kStage, st + 4 * kStage,
                      st + 5 * kStage, padded, r2, t + first);
  }

  if (!lane_lists) return;
  for (int l = 0; l < lanes_; ++l) edges_[l].reserve(counts_[l]);
  for (size_t p = 0; p < npoints_; ++p) {
    const SharedCrossing& cr = crossings_[static_cast<size_t>(point_crossing_[p])];
    edges_[point_lane_[p]].push_back({cr.inside, cr.outside, cr.edge, t[p]});
  }
}

void SharedWindowBuilder::members(int lane, std::vector<int32_t>& out) const {
  out.clear();
  out.push_back(centres_[lane]);
  for (size_t i = 0; i < njoined_; ++i) {
    const Slot& s = slots_[joined_[i]];
    if (((s.member >> lane) & 1u) != 0 && s.vertex != centres_[lane]) out.push_back(s.vertex);
  }
}

namespace {
// The member sums of slots [0, n) of `joined`: one copy for the baseline, one for x86-64-v3
// (TZCNT and BLSR for the bit iteration).
[[gnu::always_inline]] inline void sum_members(const SharedWindowSlot* slots, const int32_t* joined,
                                               size_t n, std::span<const double> values,
                                               double* sums, int64_t* counts) {
  for (size_t i = 0; i < n; ++i) {
    const SharedWindowSlot& s = slots[joined[i]];
    const double value = values[s.vertex];
    for (uint64_t m = s.member; m != 0; m &= m - 1) {
      const int l = __builtin_ctzll(m);
      sums[l] += value;
      ++counts[l];
    }
  }
}
}  // namespace

ASPERITY_V3 void SharedWindowBuilder::member_sums_v3(std::span<const double> values, double* sums,
                                                     int64_t* counts) const {
  sum_members(slots_.data(), joined_.data(), njoined_, values, sums, counts);
}

void SharedWindowBuilder::member_sums(std::span<const double> values, double* sums,
                                      int64_t* counts) const {
  std::fill(sums, sums + lanes_, 0.0);
  std::fill(counts, counts + lanes_, int64_t{0});
  if (window_isa() >= WindowIsa::Avx2)
    member_sums_v3(values, sums, counts);
  else
    sum_members(slots_.data(), joined_.data(), njoined_, values, sums, counts);
}

Eigen::VectorXd window_means(const Positions& P, const Adjacency& adjacency,
                             std::span<const double> values, double r, Threads threads, bool shared,
                             GroupMask mask) {
  const int64_t nv = P.rows();
  Eigen::VectorXd out(nv);
  constexpr int64_t kLanes = SharedWindowBuilder::kMaxLanes;
  if (!shared) {
    parallel_for(
        threads, nv, [&] { return WindowBuilder(adjacency); },
        [&](int64_t v, WindowBuilder& builder) {
          out[v] = mask.computes(v / kLanes)
                       ? window_mean(builder.build(P, static_cast<int32_t>(v), r), values)
                       : 0.0;
        },
        64);
    return out;
  }
  parallel_for(
      threads, (nv + kLanes - 1) / kLanes, [&] { return SharedWindowBuilder(adjacency); },
      [&](int64_t g, SharedWindowBuilder& builder) {
        const int64_t begin = g * kLanes, n = std::min(kLanes, nv - begin);
        if (!mask.computes(g)) {
          out.segment(begin, n).setZero();
          return;
        }
        std::array<int32_t, kLanes> centres{};
        for (int64_t l = 0; l < n; ++l) centres[l] = static_cast<int32_t>(begin + l);
        builder.build(P, std::span<const int32_t>(centres.data(), static_cast<size_t>(n)), r,
                      false);
        std::array<double, kLanes> sums{};
        std::array<int64_t, kLanes> counts{};
        builder.member_sums(values, sums.data(), counts.data());
        // The edge points in one flat loop: each lane still adds its own in the order of
        // edge_points(lane), after its members, so the sums are those of the lane lists.
        const std::span<const double> t = builder.exits();
        const std::span<const uint8_t> lane = builder.point_lanes();
        const std::span<const int32_t> crossing = builder.point_crossings();
        const std::span<const SharedCrossing> crossings = builder.crossings();
        for (size_t p = 0; p < t.size(); ++p) {
          const SharedCrossing& cr = crossings[static_cast<size_t>(crossing[p])];
          sums[lane[p]] += (1 - t[p]) * values[cr.inside] + t[p] * values[cr.outside];
        }
        for (int l = 0; l < n; ++l) {
          const auto count = static_cast<size_t>(counts[l]) + builder.edge_point_count(l);
          out[begin + l] = count == 0 ? 0.0 : sums[l] / static_cast<double>(count);
        }
      },
      2);
  return out;
}

}  // namespace asperity::detail
