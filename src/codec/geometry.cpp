#include "codec/geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "asperity/core/errors.h"
#include "asperity/core/visit_stamp.h"

namespace asperity::detail {
namespace {

constexpr int kMaxLevels = 16;

// Prediction kinds, a context of the residual models: a mean of several parallelograms is
// sharper than a single one, which is much sharper than a neighbour mean, itself sharper than
// the previous vertex (the split of the parallelogram kind by count saves 0.2-0.4 % on the
// real meshes).
enum Kind : int {
  kParallelogram = 0,  // two or more parallelograms
  kSingleParallelogram = 1,
  kNeighbourMean = 2,
  kPreviousVertex = 3,
  kNumKinds = 4
};

// Context on the magnitude of residuals already coded: the largest of the previous vertex's
// residual on the same axis and this vertex's residuals on the axes before. Measured at 11 bits
// (bytes, lion / armadillo / bunny / venus / fandisk, BFS face order): no context 57323 / 65839
// / 40952 / 37983 / 9205; previous vertex same axis 57369 / 65905 / 40662 / 37858 / 9035;
// this vertex's earlier axes 57284 / 65777 / 39765 / 37505 / 8857; the max of both (chosen)
// 57295 / 65810 / 39836 / 37402 / 8833, the best on the smooth synthetic shapes too.
constexpr int kNumMagnitudeContexts = 4;

int magnitude_bucket(int64_t r) {
  const int64_t m = r < 0 ? -r : r;
  return m == 0 ? 0 : m == 1 ? 1 : m <= 3 ? 2 : 3;
}

// Context on the disagreement of the parallelograms, in units of the vertex's step: where
// they agree the surface is locally a parallelogram grid and the residual is small. Buckets
// {<= 1, <= 4, <= 16, more} (powers of 4, the first set tried; {<= 2, 6, 20} and {0, 3, 10}
// were within 1 % of it). Static 11-bit geometry bytes, lion / armadillo / bunny / fandisk /
// venus: 70721 / 65479 / 40495 / 8612 / 36989 without it, 70268 / 65562 / 37395 / 7840 /
// 36542 with it, and 69311 / 64798 / 37183 / 7830 / 36481 with the sign context added.
constexpr int kNumSpreadContexts = 4;
int spread_bucket(int64_t spread, int64_t s) {
  const int64_t t = s == 1 ? spread : spread / s;  // no 64-bit division in the static case
  return t <= 1 ? 0 : t <= 4 ? 1 : t <= 16 ? 2 : 3;
}

// floor(a / b) for b > 0, correct for negative a (C++ division truncates toward zero).
int64_t floor_div(int64_t a, int64_t b) {
  int64_t q = a / b;
  if ((a % b != 0) && (a < 0)) --q;
  return q;
}

// Nearest multiple of s, ties up: s * floor((2p + s) / 2s), exact for any sign and parity.
int64_t round_to_grid(int64_t p, int64_t s) {
  if (s == 1) return p;  // the common static case, without a 64-bit division
  return s * floor_div(2 * p + s, 2 * s);
}

// Rounded mean with ties up, the same in both directions of the codec.
int64_t rounded_mean(int64_t sum, int64_t n) {
  if (n == 1) return sum;
  const int64_t num = 2 * sum + n, den = 2 * n;
  // A 32-bit division when the operands fit (nearly always: coordinates < 2^25, a few terms):
  // the same quotient, several times faster than the 64-bit one.
  if (num >= INT32_MIN && num <= INT32_MAX && den <= INT32_MAX) {
    const auto a = static_cast<int32_t>(num), b = static_cast<int32_t>(den);
    int32_t q = a / b;
    if ((a % b != 0) && (a < 0)) --q;
    return q;
  }
  return floor_div(num, den);
}

// Vertex -> incident faces as CSR (faces in face order), plus the per-vertex scratch state of
// the prediction. Built once; nothing is allocated per vertex.
class Neighbourhood {
 public:
  // Returns false if an index of F is outside [0, V) (the object is then unusable).
  // `given` is the opposite-vertex table per face corner (empty: found by search); entries
  // outside [-1, V) make build fail too.
  bool build(const Triangles& F, int32_t V, std::span<const int32_t> given) {
    f_ = F.data();
    const int64_t corners = 3 * static_cast<int64_t>(F.rows());
    start_.assign(static_cast<size_t>(V) + 1, 0);
    for (int64_t i = 0; i < corners; ++i) {
      const int32_t u = f_[i];
      if (u < 0 || u >= V) return false;
      ++start_[static_cast<size_t>(u) + 1];
    }
    for (size_t v = 0; v < static_cast<size_t>(V); ++v) start_[v + 1] += start_[v];
    // Per corner of each vertex v, in face order: the face (v, a, b) as its next vertex a and
    // previous vertex b, and the opposite vertex w, the third vertex of the first face (in
    // face order) holding the half-edge b -> a, or -1. A face holding b -> a cannot be v's
    // own (there b is followed by v), so no face identity is needed.
    const auto n = static_cast<size_t>(corners);
    next_.resize(n);
    prev_.resize(n);
    opposite_.assign(n, -1);
    const bool search = given.empty();
    if (!search && given.size() != n) return false;
    std::vector<int32_t> fill(start_.begin(), start_.end() - 1);
    for (int64_t f = 0; f < F.rows(); ++f) {
      const int32_t* t = f_ + 3 * f;
      for (int k = 0; k < 3; ++k) {
        const auto j = static_cast<size_t>(fill[static_cast<size_t>(t[k])]++);
        next_[j] = t[(k + 1) % 3];
        prev_[j] = t[(k + 2) % 3];
        if (!search) {
          const int32_t w = given[static_cast<size_t>(3 * f + k)];
          if (w < -1 || w >= V) return false;
          opposite_[j] = w;
        }
      }
    }
    if (search)
      for (int32_t v = 0; v < V; ++v)
        for (int32_t i = start_[static_cast<size_t>(v)]; i < start_[static_cast<size_t>(v) + 1];
             ++i) {
          const int32_t a = next_[static_cast<size_t>(i)], b = prev_[static_cast<size_t>(i)];
          for (int32_t j = start_[static_cast<size_t>(b)]; j < start_[static_cast<size_t>(b) + 1];
               ++j)
            if (next_[static_cast<size_t>(j)] == a) {
              opposite_[static_cast<size_t>(i)] = prev_[static_cast<size_t>(j)];
              break;
            }
        }
    seen_ = VisitStamp(static_cast<size_t>(V));
    neighbours_.reserve(64);
    return true;
  }

  // Collects the distinct already-decoded vertices (index < v) sharing a face with v.
  void gather(int32_t v) {
    neighbours_.clear();
    seen_.begin();
    for (int32_t i = start_[static_cast<size_t>(v)]; i < start_[static_cast<size_t>(v) + 1]; ++i)
      for (const int32_t u : {next_[static_cast<size_t>(i)], prev_[static_cast<size_t>(i)]})
        if (u < v && seen_.visit(u)) neighbours_.push_back(u);
  }

  // Context of v's level after gather(v): rounded mean level of the decoded neighbours, or
  // num_levels when there is none.
  int level_context(const uint8_t* levels, int num_levels) const {
    if (neighbours_.empty()) return num_levels;
    int64_t sum = 0;
    for (const int32_t u : neighbours_) sum += levels[u];
    const auto n = static_cast<int64_t>(neighbours_.size());
    return static_cast<int>(std::min<int64_t>((2 * sum + n) / (2 * n), num_levels - 1));
  }

  // Prediction of v from the rows < v of Q. `gathered` tells whether gather(v) has run (it
  // is run here when the neighbour mean is needed). Returns its kind.
  // Also returns, per axis, the spread (max - min) of the parallelograms and a guess of the
  // residual's sign (0 none, 1 positive, 2 negative), both residual contexts.
  Kind predict(int32_t v, const IntPositions& Q, Predictor predictor, int64_t p[3], bool gathered,
               int64_t spread[3], int hint[3]) {
    for (int x = 0; x < 3; ++x) spread[x] = hint[x] = 0;
    const int32_t* q = Q.data();
    auto set_row = [&](int32_t u) {
      for (int a = 0; a < 3; ++a) p[a] = u < 0 ? 0 : q[3 * static_cast<int64_t>(u) + a];
    };
    if (predictor == Predictor::Previous) {
      set_row(v - 1);
      return kPreviousVertex;
    }
    int64_t sum[3] = {0, 0, 0}, lo[3], hi[3], ring[3] = {0, 0, 0};
    int64_t n = 0, m = 0;
    for (int32_t i = start_[static_cast<size_t>(v)]; i < start_[static_cast<size_t>(v) + 1]; ++i) {
      const int32_t a = next_[static_cast<size_t>(i)], b = prev_[static_cast<size_t>(i)];
      // The next vertices of v's corners run once around its fan: their decoded ones give the
      // ring mean of the sign guess without a visit stamp.
      if (a < v) {
        for (int x = 0; x < 3; ++x) ring[x] += q[3 * static_cast<int64_t>(a) + x];
        ++m;
      }
      const int32_t w = opposite_[static_cast<size_t>(i)];
      if (a >= v || b >= v || w < 0 || w >= v) continue;
      for (int x = 0; x < 3; ++x) {
        const int64_t e = int64_t{q[3 * static_cast<int64_t>(a) + x]} +
                          q[3 * static_cast<int64_t>(b) + x] - q[3 * static_cast<int64_t>(w) + x];
        sum[x] += e;
        lo[x] = n == 0 ? e : std::min(lo[x], e);
        hi[x] = n == 0 ? e : std::max(hi[x], e);
      }
      ++n;
    }
    if (n > 0) {
      for (int x = 0; x < 3; ++x) {
        p[x] = rounded_mean(sum[x], n);
        spread[x] = hi[x] - lo[x];
        // Sign guess: a parallelogram continues the surface flat, so on a curved surface the
        // vertex lies between the prediction and the ring of its decoded neighbours (on the
        // concave side); the side of the ring mean is the context of the residual's sign.
        const int64_t d = ring[x] - m * p[x];
        hint[x] = d > 0 ? 1 : (d < 0 ? 2 : 0);
      }
      return n == 1 ? kSingleParallelogram : kParallelogram;
    }
    if (!gathered) gather(v);
    if (!neighbours_.empty()) {
      for (const int32_t u : neighbours_)
        for (int x = 0; x < 3; ++x) sum[x] += q[3 * static_cast<int64_t>(u) + x];
      n = static_cast<int64_t>(neighbours_.size());
      for (int x = 0; x < 3; ++x) p[x] = rounded_mean(sum[x], n);
      return kNeighbourMean;
    }
    set_row(v - 1);
    return kPreviousVertex;
  }

 private:
  const int32_t* f_ = nullptr;
  std::vector<int32_t> start_, next_, prev_, opposite_, neighbours_;
  VisitStamp seen_;
};

// The adaptive models of one stream direction, indexed by context.
struct Models {
  explicit Models(int levels)
      : num_levels(levels),
        residual(static_cast<size_t>(3 * levels * kNumKinds * kNumMagnitudeContexts *
                                     kNumSpreadContexts)),
        level(static_cast<size_t>(levels + 1), SymbolModel(levels)) {}

  IntModel& residual_model(int axis, int lvl, Kind kind, int magnitude, int sb) {
    return residual[static_cast<size_t>(
        (((axis * num_levels + lvl) * kNumKinds + kind) * kNumMagnitudeContexts + magnitude) *
            kNumSpreadContexts +
        sb)];
  }

  // The model of v's level, in the context of its decoded neighbours' levels (gathered here,
  // so the prediction reuses them).
  SymbolModel& level_model(Neighbourhood& nb, int32_t v, const uint8_t* levels) {
    nb.gather(v);
    return level[static_cast<size_t>(nb.level_context(levels, num_levels))];
  }

  int num_levels;
  std::vector<IntModel> residual;
  std::vector<SymbolModel> level;  // one per level context (num_levels = no neighbour)
};

// The magnitude context of the residual on `axis`, from `prev` (the previous vertex's residuals)
// and `cur` (this vertex's, the axes before `axis` already set).
int magnitude_context(int axis, const int64_t prev[3], const int64_t cur[3]) {
  int64_t m = prev[axis] < 0 ? -prev[axis] : prev[axis];
  for (int x = 0; x < axis; ++x) m = std::max(m, cur[x] < 0 ? -cur[x] : cur[x]);
  return magnitude_bucket(m);
}

// The prediction of vertex v on the grid of its step s, and the residual model of each axis:
// the part the encoder and the decoder share, so that they cannot drift apart.
struct GridPrediction {
  Kind kind;
  int64_t ps[3];      // predicted grid coordinates, multiples of s
  int64_t spread[3];  // spread of the candidate predictions, per axis
  int hint[3];

  GridPrediction(Neighbourhood& nb, int32_t v, const IntPositions& Q, Predictor predictor,
                 bool gathered, int64_t s) {
    int64_t p[3];
    kind = nb.predict(v, Q, predictor, p, gathered, spread, hint);
    for (int x = 0; x < 3; ++x)
      ps[x] = round_to_grid(std::clamp(p[x], -kMaxGridCoordinate, kMaxGridCoordinate), s);
  }
  // `prev`: the previous vertex's residuals; `cur`: this vertex's, the axes before x set.
  IntModel& model(Models& models, int x, int lvl, const int64_t prev[3], const int64_t cur[3],
                  int64_t s) const {
    return models.residual_model(x, lvl, kind, magnitude_context(x, prev, cur),
                                 spread_bucket(spread[x], s));
  }
};

// Empty string when valid, else what is wrong.
std::string check_params(const GeometryParams& params) {
  const auto& s = params.steps;
  if (s.empty() || s.size() > static_cast<size_t>(kMaxLevels)) return "1 to 16 levels";
  if (s[0] < 1) return "steps[0] >= 1";
  for (size_t i = 1; i < s.size(); ++i)
    if (s[i] <= s[i - 1]) return "strictly increasing steps";
  if (s.back() >= kMaxGridCoordinate) return "steps below 2^25 - 1";
  if (params.predictor != Predictor::Parallelogram && params.predictor != Predictor::Previous)
    return "a known predictor";
  return {};
}

}  // namespace

IntPositions encode_geometry(const Triangles& F, const Positions& U, std::span<const uint8_t> level,
                             const GeometryParams& params, RangeEncoder& geom, RangeEncoder& side,
                             std::span<const int32_t> opposite) {
  if (const std::string why = check_params(params); !why.empty()) {
    std::string msg = "encode_geometry: params need ";
    msg += why;
    throw InvalidInput(msg);
  }
  const auto V = static_cast<int32_t>(U.rows());
  if (U.rows() > 3 * F.rows() || static_cast<Eigen::Index>(level.size()) != U.rows())
    throw InvalidInput("encode_geometry: need #level == #U <= 3 #F");
  Neighbourhood nb;
  if (!nb.build(F, V, opposite))
    throw InvalidInput("encode_geometry: face or opposite index out of range");
  const int num_levels = static_cast<int>(params.steps.size());
  for (const uint8_t l : level)
    if (l >= num_levels) throw InvalidInput("encode_geometry: level out of range");

  Models models(num_levels);
  IntPositions Q(V, 3);
  int64_t prev[3] = {0, 0, 0}, cur[3] = {0, 0, 0};
  for (int32_t v = 0; v < V; ++v) {
    const int lvl = level[static_cast<size_t>(v)];
    const int64_t s = params.steps[static_cast<size_t>(lvl)];
    if (num_levels > 1) models.level_model(nb, v, level.data()).encode(side, lvl);
    int64_t q[3];
    for (int x = 0; x < 3; ++x) {
      const double u = U(v, x);
      const double k = std::floor(u / static_cast<double>(s) + 0.5);
      // The comparison is false for NaN too.
      if (!(std::abs(k * static_cast<double>(s)) <= static_cast<double>(kMaxGridCoordinate)))
        throw InvalidInput("encode_geometry: position outside the grid range or not finite");
      q[x] = static_cast<int64_t>(k) * s;
    }
    const GridPrediction g(nb, v, Q, params.predictor, num_levels > 1, s);
    for (int x = 0; x < 3; ++x) {
      cur[x] = (q[x] - g.ps[x]) / s;  // exact: both are multiples of s
      g.model(models, x, lvl, prev, cur, s).encode(geom, cur[x], g.hint[x]);
      Q(v, x) = static_cast<int32_t>(q[x]);
    }
    std::copy(cur, cur + 3, prev);
  }
  return Q;
}

IntPositions decode_geometry(const Triangles& F, int32_t num_vertices, const GeometryParams& params,
                             RangeDecoder& geom, RangeDecoder& side,
                             std::vector<uint8_t>* levels_out, std::span<const int32_t> opposite) {
  if (const std::string why = check_params(params); !why.empty()) {
    std::string msg = "corrupt geometry header: params need ";
    msg += why;
    throw FormatError(msg);
  }
  if (num_vertices < 0 || num_vertices > 3 * F.rows())
    throw FormatError("corrupt geometry header: vertex count");
  const int32_t V = num_vertices;
  Neighbourhood nb;
  if (!nb.build(F, V, opposite))
    throw FormatError("corrupt stream: face or opposite index out of range");
  const int num_levels = static_cast<int>(params.steps.size());

  Models models(num_levels);
  IntPositions Q(V, 3);
  std::vector<uint8_t> levels(static_cast<size_t>(V), 0);
  int64_t prev[3] = {0, 0, 0}, cur[3] = {0, 0, 0};
  for (int32_t v = 0; v < V; ++v) {
    int lvl = 0;
    if (num_levels > 1) {
      lvl = models.level_model(nb, v, levels.data()).decode(side);
      if (lvl < 0 || lvl >= num_levels) throw FormatError("corrupt geometry side info: level");
      levels[static_cast<size_t>(v)] = static_cast<uint8_t>(lvl);
    }
    const int64_t s = params.steps[static_cast<size_t>(lvl)];
    const GridPrediction g(nb, v, Q, params.predictor, num_levels > 1, s);
    for (int x = 0; x < 3; ++x) {
      // |residual| < 2^26 by IntModel's construction and s < 2^25: no overflow in int64.
      cur[x] = g.model(models, x, lvl, prev, cur, s).decode(geom, g.hint[x]);
      const int64_t q = g.ps[x] + cur[x] * s;
      if (q < -kMaxGridCoordinate || q > kMaxGridCoordinate)
        throw FormatError("truncated or corrupt geometry stream");
      Q(v, x) = static_cast<int32_t>(q);
    }
    std::copy(cur, cur + 3, prev);
    // Past the end the decoder reads zeros, which decode as valid symbols: stop as soon as the
    // flush bytes are exhausted rather than fill the mesh with garbage.
    if (geom.overrun() || (num_levels > 1 && side.overrun()))
      throw FormatError("truncated or corrupt geometry stream");
  }
  if (levels_out) *levels_out = std::move(levels);
  return Q;
}

}  // namespace asperity::detail
