#include "roughness/shared_window.h"

#include <emmintrin.h>
#include <immintrin.h>

#include <algorithm>
#include <atomic>
#include <limits>

#include "roughness/window_geometry.h"

namespace asperity::detail {
namespace {

// The centres of a group, one lane each, as separate coordinate arrays; unused lanes are NaN,
// so that every comparison with them is false.
struct CentreLanes {
  alignas(32) double x[SharedWindowBuilder::kMaxLanes];
  alignas(32) double y[SharedWindowBuilder::kMaxLanes];
  alignas(32) double z[SharedWindowBuilder::kMaxLanes];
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
    uint32_t m = 0;
    for (int k = 0; k < lanes; k += 2) {
      const __m128d dx = _mm_sub_pd(px, _mm_load_pd(c.x + k));
      const __m128d dy = _mm_sub_pd(py, _mm_load_pd(c.y + k));
      const __m128d dz = _mm_sub_pd(pz, _mm_load_pd(c.z + k));
      const __m128d d2 =
          _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
      m |= static_cast<uint32_t>(_mm_movemask_pd(_mm_cmplt_pd(d2, rr))) << k;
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
    uint32_t m = 0;
    for (int k = 0; k < lanes; k += 4) {
      const __m256d dx = _mm256_sub_pd(px, _mm256_load_pd(c.x + k));
      const __m256d dy = _mm256_sub_pd(py, _mm256_load_pd(c.y + k));
      const __m256d dz = _mm256_sub_pd(pz, _mm256_load_pd(c.z + k));
      const __m256d d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                       _mm256_mul_pd(dz, dz));
      m |= static_cast<uint32_t>(_mm256_movemask_pd(_mm256_cmp_pd(d2, rr, _CMP_LT_OQ))) << k;
    }
    slots[i].inside = m;
  }
}

// t of sphere_exit for n edge points (a, b) of the ball of squared radius r2 centred at o,
// four at a time: the same operations as sphere_exit in every lane (both quotients are formed
// and one is selected, as are the early 1 and the clamp), so the same bits. n is padded to a
// multiple of 4 by the caller.
__attribute__((target("avx2"))) void sphere_exits_avx2(const double* o, const double* ax,
                                                       const double* ay, const double* az,
                                                       const double* bx, const double* by,
                                                       const double* bz, size_t n, double r2,
                                                       double* t) {
  const __m256d ox = _mm256_set1_pd(o[0]), oy = _mm256_set1_pd(o[1]), oz = _mm256_set1_pd(o[2]);
  const __m256d rr = _mm256_set1_pd(r2), zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d lo = _mm256_set1_pd(std::numeric_limits<double>::min());
  const __m256d sign = _mm256_set1_pd(-0.0);
  for (size_t i = 0; i < n; i += 4) {
    const __m256d pax = _mm256_loadu_pd(ax + i), pay = _mm256_loadu_pd(ay + i),
                  paz = _mm256_loadu_pd(az + i);
    const __m256d fx = _mm256_sub_pd(pax, ox), fy = _mm256_sub_pd(pay, oy),
                  fz = _mm256_sub_pd(paz, oz);
    const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(bx + i), pax);
    const __m256d dy = _mm256_sub_pd(_mm256_loadu_pd(by + i), pay);
    const __m256d dz = _mm256_sub_pd(_mm256_loadu_pd(bz + i), paz);
    const __m256d dd = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                     _mm256_mul_pd(dz, dz));
    const __m256d q = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(fx, dx), _mm256_mul_pd(fy, dy)),
                                    _mm256_mul_pd(fz, dz));
    const __m256d c =
        _mm256_sub_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(fx, fx), _mm256_mul_pd(fy, fy)),
                                    _mm256_mul_pd(fz, fz)),
                      rr);
    // std::max(0.0, v) is v when 0 < v, else 0 (NaN too): MAXPD(v, 0) returns 0 in both.
    const __m256d s = _mm256_sqrt_pd(
        _mm256_max_pd(_mm256_sub_pd(_mm256_mul_pd(q, q), _mm256_mul_pd(dd, c)), zero));
    const __m256d t_pos = _mm256_div_pd(_mm256_xor_pd(c, sign), _mm256_add_pd(q, s));
    const __m256d t_neg = _mm256_div_pd(_mm256_sub_pd(s, q), dd);
    __m256d r = _mm256_blendv_pd(t_neg, t_pos, _mm256_cmp_pd(q, zero, _CMP_GE_OQ));
    r = _mm256_blendv_pd(r, one, _mm256_cmp_pd(one, r, _CMP_LT_OQ));    // std::clamp: hi < t
    r = _mm256_blendv_pd(r, lo, _mm256_cmp_pd(r, lo, _CMP_LT_OQ));      // t < lo
    r = _mm256_blendv_pd(one, r, _mm256_cmp_pd(dd, zero, _CMP_GT_OQ));  // !(dd > 0): 1
    _mm256_storeu_pd(t + i, r);
  }
}

WindowIsa detect_isa() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") ? WindowIsa::Avx2 : WindowIsa::Sse2;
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
  if (isa == WindowIsa::Avx2 && detect_isa() != WindowIsa::Avx2) isa = WindowIsa::Sse2;
  return static_cast<WindowIsa>(isa_setting().exchange(static_cast<int>(isa)));
}

SharedWindowBuilder::SharedWindowBuilder(const Adjacency& adjacency)
    : adjacency_(adjacency), slot_of_(static_cast<size_t>(adjacency.num_vertices()), 0) {}

void SharedWindowBuilder::build(const Positions& P, std::span<const int32_t> centres, double r) {
  for (size_t i = 0; i < nslots_; ++i) slot_of_[slots_[i].vertex] = 0;  // forget the last group
  nslots_ = njoined_ = 0;
  for (auto& e : edges_) e.clear();
  expansions_ = scans_ = 0;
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
  auto test_from = [&](size_t first) {
    if (isa == WindowIsa::Avx2)
      inside_masks_avx2(c, test_lanes, r2, pos, slots_.data() + first, nslots_ - first);
    else
      inside_masks_sse2(c, test_lanes, r2, pos, slots_.data() + first, nslots_ - first);
  };

  reserve(static_cast<size_t>(lanes_));
  for (int l = 0; l < lanes_; ++l) {
    const int32_t v = centres_[l] = centres[l];
    c.x[l] = pos[3 * v];
    c.y[l] = pos[3 * v + 1];
    c.z[l] = pos[3 * v + 2];
    slots_[nslots_] = {v, 0, 0, 0, 0};
    slot_of_[v] = static_cast<int32_t>(++nslots_);
  }
  test_from(0);
  if (queue_.size() < static_cast<size_t>(lanes_)) queue_.resize(kMaxLanes);
  size_t tail = 0;
  // A centre belongs to its window whatever the test says (as in WindowBuilder).
  for (int l = 0; l < lanes_; ++l) {
    slots_[l].inside |= 1u << l;
    slots_[l].member = slots_[l].pending = 1u << l;
    queue_[tail++] = joined_[njoined_++] = l;
  }

  // Breadth-first over the union, without data-dependent branches (whether a neighbour joins
  // some window is unpredictable): every neighbour is written to the queue and to the join
  // list, and the write positions advance by the outcome.
  for (size_t head = 0; head < tail; ++head) {
    const int32_t s = queue_[head];
    const uint32_t gained = slots_[s].pending;
    slots_[s].pending = 0;
    const int32_t a = slots_[s].vertex;
    const int32_t begin = offsets[a], end = offsets[a + 1];
    const auto degree = static_cast<size_t>(end - begin);
    ++expansions_;
    scans_ += end - begin;
    if (!slots_[s].ready) {  // first expansion: every neighbour gets a slot and a ball mask
      reserve(degree);
      const size_t first = nslots_;
      for (int32_t k = begin; k < end; ++k) {
        const int32_t b = neighbors[k];
        const bool fresh = slot_of_[b] == 0;
        slots_[nslots_] = {b, 0, 0, 0, 0};
        slot_of_[b] = fresh ? static_cast<int32_t>(nslots_ + 1) : slot_of_[b];
        nslots_ += fresh;
      }
      test_from(first);
      slots_[s].ready = 1;
    }
    if (queue_.size() < tail + degree + 1) queue_.resize(2 * (tail + degree + 1));
    for (int32_t k = begin; k < end; ++k) {
      const int32_t sb = slot_of_[neighbors[k]] - 1;
      Slot& nb = slots_[sb];
      const uint32_t joins = gained & nb.inside & ~nb.member;
      const bool any = joins != 0;
      queue_[tail] = sb;
      tail += any & (nb.pending == 0);
      joined_[njoined_] = sb;
      njoined_ += any & (nb.member == 0);
      nb.member |= joins;
      nb.pending |= joins;
    }
  }

  // Edge points: for each member, every neighbour outside the ball of a window it belongs to.
  for (size_t i = 0; i < njoined_; ++i) {
    const Slot& sa = slots_[joined_[i]];
    const int32_t a = sa.vertex;
    for (int32_t k = offsets[a]; k < offsets[a + 1]; ++k) {
      const int32_t b = neighbors[k];
      for (uint32_t crossing = sa.member & ~slots_[slot_of_[b] - 1].inside; crossing != 0;
           crossing &= crossing - 1)
        edges_[__builtin_ctz(crossing)].push_back({a, b, edges[k], 0.0});
    }
  }

  for (int l = 0; l < lanes_; ++l) {
    const int32_t o = centres_[l];
    if (isa == WindowIsa::Avx2) {
      std::vector<EdgePoint>& ep = edges_[l];
      const size_t n = ep.size(), padded = (n + 3) & ~size_t{3};
      if (stage_.size() < 7 * padded) stage_.resize(14 * padded);
      double* const st = stage_.data();
      double *ax = st, *ay = st + padded, *az = st + 2 * padded, *bx = st + 3 * padded,
             *by = st + 4 * padded, *bz = st + 5 * padded, *t = st + 6 * padded;
      for (size_t i = 0; i < padded; ++i) {  // the padding repeats the last point
        const EdgePoint& e = ep[std::min(i, n - 1)];
        ax[i] = pos[3 * e.inside];
        ay[i] = pos[3 * e.inside + 1];
        az[i] = pos[3 * e.inside + 2];
        bx[i] = pos[3 * e.outside];
        by[i] = pos[3 * e.outside + 1];
        bz[i] = pos[3 * e.outside + 2];
      }
      sphere_exits_avx2(pos + 3 * o, ax, ay, az, bx, by, bz, padded, r2, t);
      for (size_t i = 0; i < n; ++i) ep[i].t = t[i];
      continue;
    }
    const double ox = pos[3 * o], oy = pos[3 * o + 1], oz = pos[3 * o + 2];
    for (EdgePoint& e : edges_[l]) {
      const int32_t a = e.inside, b = e.outside;
      const double ax = pos[3 * a] - ox, ay = pos[3 * a + 1] - oy, az = pos[3 * a + 2] - oz;
      e.t = sphere_exit(ax, ay, az, pos[3 * b] - pos[3 * a], pos[3 * b + 1] - pos[3 * a + 1],
                        pos[3 * b + 2] - pos[3 * a + 2], r2);
    }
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

void SharedWindowBuilder::member_sums(std::span<const double> values, double* sums,
                                      int64_t* counts) const {
  std::fill(sums, sums + lanes_, 0.0);
  std::fill(counts, counts + lanes_, int64_t{0});
  for (size_t i = 0; i < njoined_; ++i) {
    const Slot& s = slots_[joined_[i]];
    const double value = values[s.vertex];
    for (uint32_t m = s.member; m != 0; m &= m - 1) {
      const int l = __builtin_ctz(m);
      sums[l] += value;
      ++counts[l];
    }
  }
}

Eigen::VectorXd window_means(const Positions& P, const Adjacency& adjacency,
                             std::span<const double> values, double r, Threads threads,
                             bool shared) {
  const int64_t nv = P.rows();
  Eigen::VectorXd out(nv);
  if (!shared) {
    parallel_for(
        threads, nv, [&] { return WindowBuilder(adjacency); },
        [&](int64_t v, WindowBuilder& builder) {
          out[v] = window_mean(builder.build(P, static_cast<int32_t>(v), r), values);
        },
        64);
    return out;
  }
  constexpr int64_t kLanes = SharedWindowBuilder::kMaxLanes;
  parallel_for(
      threads, (nv + kLanes - 1) / kLanes, [&] { return SharedWindowBuilder(adjacency); },
      [&](int64_t g, SharedWindowBuilder& builder) {
        const int64_t begin = g * kLanes, n = std::min(kLanes, nv - begin);
        std::array<int32_t, kLanes> centres{};
        for (int64_t l = 0; l < n; ++l) centres[l] = static_cast<int32_t>(begin + l);
        builder.build(P, std::span<const int32_t>(centres.data(), static_cast<size_t>(n)), r);
        std::array<double, kLanes> sums{};
        std::array<int64_t, kLanes> counts{};
        builder.member_sums(values, sums.data(), counts.data());
        for (int l = 0; l < n; ++l) {
          double sum = sums[l];
          const auto ep = builder.edge_points(l);
          for (const EdgePoint& e : ep)
            sum += (1 - e.t) * values[e.inside] + e.t * values[e.outside];
          const auto count = static_cast<size_t>(counts[l]) + ep.size();
          out[begin + l] = count == 0 ? 0.0 : sum / static_cast<double>(count);
        }
      },
      2);
  return out;
}

}  // namespace asperity::detail
