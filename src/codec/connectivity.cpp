#include "codec/connectivity.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "asperity/core/errors.h"
#include "core/union_find.h"

namespace asperity::detail {
namespace {

// The operations, one per face. Gate g = x -> y is a loop element (processed on its left);
// the face across it is (y, x, z).
enum Op : int {
  kC = 0,  // z new (real vertex)
  kR = 1,  // z follows y on the loop: the face closes the next element
  kL = 2,  // z precedes x: the face closes the previous element
  kE = 3,  // both: the loop shrinks by three (ends when it had three elements)
  kS = 4,  // z elsewhere on this loop (offset coded): the loop splits in two
  kM = 5,  // z on a loop of the stack (stack index and offset coded): the loops merge
  kD = 6,  // z new, a dummy vertex (closes a boundary loop)
  kOps = 7
};

inline int32_t next_in_face(int32_t h) {
  return h - h % 3 + (h % 3 + 1) % 3;
}
inline int32_t prev_in_face(int32_t h) {
  return h - h % 3 + (h % 3 + 2) % 3;
}

void fail(const char* what) {
  std::string msg = "corrupt connectivity stream: ";
  msg += what;
  throw FormatError(msg);
}

// Operation models. The context is the previous operation and how many coded faces already
// surround the gate's two vertices: a vertex of valence ~6 with five coded faces is about to
// be closed (R at y, L at x), one with a single face about to grow (C).
struct OpCoder {
  static constexpr int kCount = 8;
  std::vector<SymbolModel> models =
      std::vector<SymbolModel>(static_cast<size_t>(kOps * kCount * kCount), SymbolModel(kOps));
  int prev1 = kC;
  SymbolModel& model(int coded_at_x, int coded_at_y) {
    const int cx = std::min(coded_at_x, kCount - 1), cy = std::min(coded_at_y, kCount - 1);
    return models[static_cast<size_t>((prev1 * kCount + cy) * kCount + cx)];
  }
  void push(int op) { prev1 = op; }
  IntModel split_offset, merge_index, merge_offset;
};

// The cut border that both directions maintain: loops of elements (the border's edges in
// order, each an `Elem` with `next` and `prev` links), the stack of loops that splits put
// aside, and the current loop `cur` (-1 once a component is done). Each operation's relinking
// is written once here; the encoder and the decoder differ only in what an element carries
// (a half-edge and a loop label, or a vertex and an owner corner), in how they learn the
// operation (discovered, or read from an untrusted stream and validated first), and in which
// of two loops keeps which slot (the encoder relabels the smaller part; slot numbers never
// reach the stream, only stack positions do).
template <class Elem>
class CutBorder {
 public:
  struct Loop {
    int32_t gate, size;
  };

  Elem& operator[](int32_t e) { return el_[static_cast<size_t>(e)]; }
  int32_t add(const Elem& e) {
    el_.push_back(e);
    return static_cast<int32_t>(el_.size()) - 1;
  }
  void reserve(size_t n) { el_.reserve(n); }
  int32_t next(int32_t e) const { return el_[static_cast<size_t>(e)].next; }
  int32_t prev(int32_t e) const { return el_[static_cast<size_t>(e)].prev; }
  Loop& loop(int32_t i) { return loops_[static_cast<size_t>(i)]; }
  Loop& current() { return loop(cur); }
  int32_t gate() const { return loops_[static_cast<size_t>(cur)].gate; }
  std::vector<int32_t>& stack() { return stack_; }

  // The element k steps after e, and the number of steps from e to t (t on e's loop).
  int32_t walk(int32_t e, int32_t k) const {
    for (int32_t i = 0; i < k; ++i) e = next(e);
    return e;
  }
  int32_t offset(int32_t e, int32_t t) const {
    int32_t k = 0;
    for (; e != t; e = next(e)) ++k;
    return k;
  }

  // A component's first face: its three elements form the current loop.
  void start(int32_t e0, int32_t e1, int32_t e2) {
    cur = static_cast<int32_t>(loops_.size());
    link(e0, e1);
    link(e1, e2);
    link(e2, e0);
    loops_.push_back({e0, 3});
  }
  // C and D, the face (y, x, z) with z new: the gate x -> y becomes a = x -> z, b = z -> y;
  // b is the new gate.
  void grow(int32_t a, int32_t b) {
    Loop& L = current();
    const int32_t g = L.gate;
    link(prev(g), a);
    link(a, b);
    link(b, next(g));
    L.size += 1;
    L.gate = b;
  }
  // R, z after y: the gate and the next element become a = x -> z, the new gate.
  void close_next(int32_t a) {
    Loop& L = current();
    const int32_t g = L.gate;
    link(prev(g), a);
    link(a, next(next(g)));
    L.size -= 1;
    L.gate = a;
  }
  // L, z before x: the previous element and the gate become b = z -> y, the new gate.
  void close_prev(int32_t b) {
    Loop& L = current();
    const int32_t g = L.gate;
    link(prev(prev(g)), b);
    link(b, next(g));
    L.size -= 1;
    L.gate = b;
  }
  // E: the face closes the gate and both neighbours. A loop of three ends and the loop on top
  // of the stack (if any) becomes current.
  void close_both() {
    Loop& L = current();
    if (L.size == 3) {
      if (stack_.empty()) {
        cur = -1;
      } else {
        cur = stack_.back();
        stack_.pop_back();
      }
      return;
    }
    const int32_t g = L.gate, nn = next(next(g));
    link(prev(prev(g)), nn);
    L.size -= 3;
    L.gate = nn;
  }
  // S, z the start of t, k elements after the gate on the current loop: a = x -> z and
  // b = z -> y cut it into A (b and the k - 1 elements after the gate), which is processed
  // next, and B (a and the elements from t on), pushed on the stack. `a_in_new_slot` puts A
  // into a new slot rather than the current one; returns the new slot.
  int32_t split(int32_t t, int32_t k, int32_t a, int32_t b, bool a_in_new_slot) {
    const int32_t g = gate(), size = current().size;
    const int32_t p = prev(g), n = next(g), u = prev(t);
    link(u, b);
    link(b, n);
    link(p, a);
    link(a, t);
    const Loop part_a{b, k}, part_b{a, size - k + 1};
    const auto fresh = static_cast<int32_t>(loops_.size());
    if (a_in_new_slot) {
      current() = part_b;
      stack_.push_back(cur);
      loops_.push_back(part_a);
      cur = fresh;
    } else {
      current() = part_a;
      loops_.push_back(part_b);
      stack_.push_back(fresh);
    }
    return fresh;
  }
  // M, z the start of t on the loop at stack position `pos`: a = x -> z and b = z -> y join
  // that loop into the current one, of `size` elements (both sizes + 1), b the new gate.
  // `into_other` keeps the other loop's slot instead of the current one.
  void merge(size_t pos, int32_t t, int32_t a, int32_t b, int32_t size, bool into_other) {
    const int32_t other = stack_[pos];
    stack_.erase(stack_.begin() + static_cast<std::ptrdiff_t>(pos));
    const int32_t g = gate();
    const int32_t p = prev(g), n = next(g), u = prev(t);
    link(p, a);
    link(a, t);
    link(u, b);
    link(b, n);
    if (into_other) cur = other;
    current() = {b, size};
  }

  int32_t cur = -1;

 private:
  void link(int32_t a, int32_t b) {
    el_[static_cast<size_t>(a)].next = b;
    el_[static_cast<size_t>(b)].prev = a;
  }
  std::vector<Elem> el_;
  std::vector<Loop> loops_;
  std::vector<int32_t> stack_;
};

}  // namespace

ClosedMesh close_mesh(const Triangles& F, int64_t input_vertices) {
  ClosedMesh m;
  auto& faces = m.faces;
  faces.reserve(static_cast<size_t>(F.rows()) * 2);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int32_t a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (a == b || b == c || a == c) {
      ++m.dropped_faces;
      continue;
    }
    faces.push_back({a, b, c});
  }
  const auto nf = static_cast<int32_t>(faces.size());
  m.real_faces = nf;
  auto from = [&](int32_t h) {
    return faces[static_cast<size_t>(h / 3)][static_cast<size_t>(h % 3)];
  };
  auto to = [&](int32_t h) { return from(next_in_face(h)); };

  // Pair half-edges: an undirected edge is manifold when exactly two half-edges of opposite
  // directions use it. Anything else (three or more faces, two of the same direction) is cut
  // open, each half-edge becoming a boundary.
  struct Key {
    int32_t lo, hi, h;
  };
  std::vector<Key> keys(static_cast<size_t>(nf) * 3);
  for (int32_t h = 0; h < 3 * nf; ++h) {
    const int32_t a = from(h), b = to(h);
    keys[static_cast<size_t>(h)] = {std::min(a, b), std::max(a, b), h};
  }
  std::sort(keys.begin(), keys.end(), [](const Key& p, const Key& q) {
    return p.lo != q.lo ? p.lo < q.lo : (p.hi != q.hi ? p.hi < q.hi : p.h < q.h);
  });
  std::vector<int32_t> opposite(static_cast<size_t>(nf) * 3, -1);
  for (size_t i = 0; i < keys.size();) {
    size_t j = i + 1;
    while (j < keys.size() && keys[j].lo == keys[i].lo && keys[j].hi == keys[i].hi) ++j;
    if (j - i == 2 && from(keys[i].h) != from(keys[i + 1].h)) {
      opposite[static_cast<size_t>(keys[i].h)] = keys[i + 1].h;
      opposite[static_cast<size_t>(keys[i + 1].h)] = keys[i].h;
    } else if (j - i > 1) {
      ++m.cut_edges;
    }
    i = j;
  }

  // Split vertices into fans: corners at the same vertex joined across a paired edge belong
  // to the same fan; each fan becomes its own vertex.
  UnionFind fans(static_cast<int64_t>(nf) * 3);
  for (int32_t h = 0; h < 3 * nf; ++h) {
    const int32_t o = opposite[static_cast<size_t>(h)];
    if (o < h) continue;
    fans.unite(h, next_in_face(o));  // corners at from(h)
    fans.unite(next_in_face(h), o);  // corners at to(h)
  }
  std::vector<int32_t> fan_id(static_cast<size_t>(nf) * 3, -1);
  std::vector<uint8_t> seen(static_cast<size_t>(std::max<int64_t>(input_vertices, 0)), 0);
  for (int32_t c = 0; c < 3 * nf; ++c) {
    const int32_t root = fans.find(c);
    if (fan_id[static_cast<size_t>(root)] < 0) {
      const int32_t v = from(c);
      fan_id[static_cast<size_t>(root)] = static_cast<int32_t>(m.source.size());
      m.source.push_back(v);
      if (seen[static_cast<size_t>(v)])
        ++m.split_vertices;
      else
        seen[static_cast<size_t>(v)] = 1;
    }
  }
  for (int32_t c = 0; c < 3 * nf; ++c)
    faces[static_cast<size_t>(c / 3)][static_cast<size_t>(c % 3)] =
        fan_id[static_cast<size_t>(fans.find(c))];
  m.real_vertices = static_cast<int32_t>(m.source.size());

  // Close each boundary loop with a dummy vertex d: the unpaired half-edge a -> b gets the
  // dummy face (b, a, d). A fan vertex has at most one unpaired half-edge ending at it, so
  // the loops are the cycles of "the unpaired half-edge ending where this one starts".
  std::vector<int32_t> unpaired_into(static_cast<size_t>(m.real_vertices), -1);
  std::vector<int32_t> dummy_face(static_cast<size_t>(nf) * 3, -1);
  int32_t next_face = nf;
  for (int32_t h = 0; h < 3 * nf; ++h) {
    if (opposite[static_cast<size_t>(h)] >= 0) continue;
    int32_t& slot = unpaired_into[static_cast<size_t>(to(h))];
    if (slot >= 0) throw std::logic_error("close_mesh: two boundary half-edges end at one fan");
    slot = h;
    dummy_face[static_cast<size_t>(h)] = next_face++;
  }
  faces.resize(static_cast<size_t>(next_face));
  opposite.resize(static_cast<size_t>(next_face) * 3, -1);
  std::vector<uint8_t> done(static_cast<size_t>(nf) * 3, 0);
  for (int32_t h0 = 0; h0 < 3 * nf; ++h0) {
    if (opposite[static_cast<size_t>(h0)] >= 0 || done[static_cast<size_t>(h0)]) continue;
    const int32_t d = m.real_vertices + m.dummy_vertices++;
    int32_t h = h0;
    do {
      done[static_cast<size_t>(h)] = 1;
      const int32_t a = from(h), b = to(h), df = dummy_face[static_cast<size_t>(h)];
      faces[static_cast<size_t>(df)] = {b, a, d};
      opposite[static_cast<size_t>(h)] = 3 * df;
      opposite[static_cast<size_t>(3 * df)] = h;
      // (a -> d) pairs with (d -> a) of the dummy face of the unpaired half-edge ending at a.
      const int32_t h_in = unpaired_into[static_cast<size_t>(a)];
      if (h_in < 0) throw std::logic_error("close_mesh: open boundary chain");
      const int32_t df_in = dummy_face[static_cast<size_t>(h_in)];
      opposite[static_cast<size_t>(3 * df + 1)] = 3 * df_in + 2;
      opposite[static_cast<size_t>(3 * df_in + 2)] = 3 * df + 1;
      h = h_in;
    } while (h != h0);
  }
  m.opposite = std::move(opposite);
  return m;
}

CodedConnectivity encode_connectivity(const ClosedMesh& mesh, RangeEncoder& enc) {
  const auto& faces = mesh.faces;
  const auto& opp = mesh.opposite;
  const auto total_faces = static_cast<int32_t>(faces.size());
  auto from = [&](int32_t h) {
    return faces[static_cast<size_t>(h / 3)][static_cast<size_t>(h % 3)];
  };
  auto to = [&](int32_t h) { return from(next_in_face(h)); };
  auto check = [](bool ok, const char* what) {
    if (ok) return;
    std::string msg = "encode_connectivity: ";
    msg += what;
    throw std::logic_error(msg);
  };

  struct Elem {
    int32_t he, next, prev, loop;
  };
  CutBorder<Elem> border;
  border.reserve(static_cast<size_t>(total_faces) * 2 + 16);
  std::vector<int32_t> he_elem(static_cast<size_t>(total_faces) * 3, -1);
  std::vector<uint8_t> face_done(static_cast<size_t>(total_faces), 0);
  const int32_t all_vertices = mesh.real_vertices + mesh.dummy_vertices;
  std::vector<int32_t> id(static_cast<size_t>(all_vertices), -1);

  CodedConnectivity out;
  out.vertex_of.reserve(static_cast<size_t>(mesh.real_vertices));
  std::vector<std::array<int32_t, 3>> coded;
  coded.reserve(static_cast<size_t>(mesh.real_faces));
  int32_t next_dummy = 0;

  auto make = [&](int32_t he) {
    const int32_t e = border.add({he, -1, -1, border.cur});
    he_elem[static_cast<size_t>(he)] = e;
    return e;
  };
  auto drop = [&](int32_t e) { he_elem[static_cast<size_t>(border[e].he)] = -1; };
  auto relabel = [&](int32_t slot) {
    const auto& L = border.loop(slot);
    for (int32_t e = L.gate, i = 0; i < L.size; ++i, e = border.next(e)) border[e].loop = slot;
  };
  auto assign = [&](int32_t v) {
    if (v < mesh.real_vertices) {
      id[static_cast<size_t>(v)] = static_cast<int32_t>(out.vertex_of.size());
      out.vertex_of.push_back(v);
    } else {
      id[static_cast<size_t>(v)] = mesh.real_vertices + next_dummy++;
    }
  };
  // A coded face is given by the half-edges leaving its three corners, in output order.
  std::vector<std::array<int32_t, 3>> coded_he;
  coded_he.reserve(static_cast<size_t>(mesh.real_faces));
  auto emit_face = [&](int32_t h0, int32_t h1, int32_t h2) {
    const int32_t a = from(h0), b = from(h1), c = from(h2);
    if (a < mesh.real_vertices && b < mesh.real_vertices && c < mesh.real_vertices) {
      coded.push_back(
          {id[static_cast<size_t>(a)], id[static_cast<size_t>(b)], id[static_cast<size_t>(c)]});
      coded_he.push_back({h0, h1, h2});
    }
  };

  OpCoder coder;
  std::vector<uint8_t> coded_faces_at(static_cast<size_t>(all_vertices), 0);
  auto count_face = [&](int32_t a, int32_t b, int32_t c) {
    for (const int32_t v : {a, b, c}) {
      uint8_t& n = coded_faces_at[static_cast<size_t>(v)];
      if (n < 255) ++n;
    }
  };
  for (int32_t f0 = 0; f0 < mesh.real_faces; ++f0) {
    if (face_done[static_cast<size_t>(f0)]) continue;
    ++out.components;
    face_done[static_cast<size_t>(f0)] = 1;
    for (int i = 0; i < 3; ++i) {
      check(id[static_cast<size_t>(faces[static_cast<size_t>(f0)][static_cast<size_t>(i)])] < 0,
            "start face touches a coded vertex");
      assign(faces[static_cast<size_t>(f0)][static_cast<size_t>(i)]);
    }
    emit_face(3 * f0, 3 * f0 + 1, 3 * f0 + 2);
    count_face(faces[static_cast<size_t>(f0)][0], faces[static_cast<size_t>(f0)][1],
               faces[static_cast<size_t>(f0)][2]);
    const int32_t e0 = make(3 * f0), e1 = make(3 * f0 + 1), e2 = make(3 * f0 + 2);
    border.start(e0, e1, e2);
    for (const int32_t e : {e0, e1, e2}) border[e].loop = border.cur;  // the new loop's label

    while (border.cur >= 0) {
      const int32_t cur = border.cur;
      const int32_t g = border.gate();
      const int32_t hg = border[g].he;
      const int32_t x = from(hg), y = to(hg);
      const int32_t o = opp[static_cast<size_t>(hg)];
      const int32_t face = o / 3;
      check(!face_done[static_cast<size_t>(face)], "gate faces a coded face");
      face_done[static_cast<size_t>(face)] = 1;
      const int32_t h1 = next_in_face(o), h2 = next_in_face(h1);  // x -> z, z -> y
      const int32_t z = to(h1);
      const bool closes_prev = face_done[static_cast<size_t>(opp[static_cast<size_t>(h1)] / 3)];
      const bool closes_next = face_done[static_cast<size_t>(opp[static_cast<size_t>(h2)] / 3)];
      const int32_t p = border.prev(g), n1 = border.next(g);
      int op;
      int32_t t = -1;  // S and M: the loop element leaving z that bounds the face's wedge
      if (closes_prev && closes_next) {
        op = kE;
        check(he_elem[static_cast<size_t>(opp[static_cast<size_t>(h1)])] == p &&
                  he_elem[static_cast<size_t>(opp[static_cast<size_t>(h2)])] == n1,
              "E does not close its neighbours");
      } else if (closes_next) {
        op = kR;
        check(he_elem[static_cast<size_t>(opp[static_cast<size_t>(h2)])] == n1, "R mismatch");
      } else if (closes_prev) {
        op = kL;
        check(he_elem[static_cast<size_t>(opp[static_cast<size_t>(h1)])] == p, "L mismatch");
      } else if (id[static_cast<size_t>(z)] < 0) {
        op = z < mesh.real_vertices ? kC : kD;
        assign(z);
      } else {
        // z is on a loop: rotate around z from this face, away from the gate, through uncoded
        // faces until a coded one; the half-edge leaving z there is the loop element t that
        // bounds this face's wedge at z.
        int32_t out_he = h2;
        for (int32_t guard = 0; guard <= total_faces; ++guard) {
          const int32_t q = opp[static_cast<size_t>(prev_in_face(out_he))];
          if (face_done[static_cast<size_t>(q / 3)]) {
            t = he_elem[static_cast<size_t>(q)];
            break;
          }
          out_he = q;
        }
        check(t >= 0, "no loop element around a coded vertex");
        op = border[t].loop == cur ? kS : kM;
      }
      coder.model(coded_faces_at[static_cast<size_t>(x)], coded_faces_at[static_cast<size_t>(y)])
          .encode(enc, op);
      coder.push(op);
      emit_face(o, h1, h2);
      count_face(x, y, z);

      drop(g);
      switch (op) {
        case kC:
        case kD: {
          const int32_t a = make(h1), b = make(h2);
          border.grow(a, b);
          break;
        }
        case kR:
          drop(n1);
          border.close_next(make(h1));
          break;
        case kL:
          drop(p);
          border.close_prev(make(h2));
          break;
        case kE:
          drop(p);
          drop(n1);
          border.close_both();
          break;
        case kS: {
          const int32_t size = border.current().size;
          const int32_t k = border.offset(g, t);
          check(k >= 2 && k <= size - 1, "split offset out of range");
          coder.split_offset.encode(enc, k - 2);
          const int32_t b = make(h2), a = make(h1);  // z -> y closes A, x -> z B
          // Relabel the smaller part so the total relabelling cost stays O(n log n).
          const int32_t size_a = k, size_b = size - k + 1;
          relabel(border.split(t, k, a, b, size_a <= size_b));
          break;
        }
        case kM: {
          auto& stack = border.stack();
          const int32_t other = border[t].loop;
          const auto pos = std::find(stack.begin(), stack.end(), other) - stack.begin();
          check(pos < static_cast<std::ptrdiff_t>(stack.size()), "merge loop not on the stack");
          const int32_t index = static_cast<int32_t>(stack.size()) - 1 - static_cast<int32_t>(pos);
          const auto o_loop = border.loop(other);
          coder.merge_index.encode(enc, index);
          coder.merge_offset.encode(enc, border.offset(o_loop.gate, t));
          const int32_t size_cur = border.current().size;
          const int32_t a = make(h1), b = make(h2);
          // Relabel the smaller loop, as for S.
          const bool into_other = size_cur - 1 < o_loop.size;
          if (!into_other) {
            for (int32_t e = t, i = 0; i < o_loop.size; ++i, e = border.next(e))
              border[e].loop = cur;
          } else {
            for (int32_t e = n1, i = 0; i < size_cur - 1; ++i, e = border.next(e))
              border[e].loop = other;
            border[a].loop = other;
            border[b].loop = other;
          }
          border.merge(static_cast<size_t>(pos), t, a, b, size_cur + o_loop.size + 1, into_other);
          break;
        }
        default:
          break;
      }
    }
  }
  check(static_cast<int32_t>(out.vertex_of.size()) == mesh.real_vertices &&
            next_dummy == mesh.dummy_vertices,
        "not every vertex was reached");
  out.faces.resize(static_cast<Eigen::Index>(coded.size()), 3);
  for (size_t f = 0; f < coded.size(); ++f)
    for (int i = 0; i < 3; ++i)
      out.faces(static_cast<Eigen::Index>(f), i) = coded[f][static_cast<size_t>(i)];
  // Opposite vertex of each corner: across the edge joining the other two corners, the third
  // vertex of the neighbouring real face (-1 across a boundary, i.e. a dummy face).
  out.opposite.assign(coded.size() * 3, -1);
  for (size_t f = 0; f < coded.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int32_t twin = opp[static_cast<size_t>(coded_he[f][static_cast<size_t>((k + 1) % 3)])];
      if (twin / 3 >= mesh.real_faces) continue;
      out.opposite[3 * f + static_cast<size_t>(k)] =
          id[static_cast<size_t>(to(next_in_face(twin)))];
    }
  return out;
}

DecodedConnectivity decode_connectivity(RangeDecoder& dec, const ConnectivityCounts& counts) {
  const int32_t V = counts.vertices, D = counts.dummy_vertices, F = counts.faces;
  if (V < 0 || D < 0 || F < 0 || counts.components < 0) fail("negative count");
  if (counts.components > F) fail("more components than faces");
  // Each operation adds one face; dummy faces are at most the boundary edges, 3 F.
  const int64_t face_limit = 4 * static_cast<int64_t>(F);
  // owner: the output corner opposite the element's edge in the face that made it, -1 when
  // that face is a dummy one.
  struct Elem {
    int32_t v, next, prev, owner;
  };
  CutBorder<Elem> border;
  border.reserve(static_cast<size_t>(std::min<int64_t>(F, 1 << 20)) * 2 + 16);
  // Faces and the opposite table grow as faces are decoded (nothing is sized from the header
  // up front, so a forged face count cannot make the decoder allocate what it never decodes).
  std::vector<int32_t> tri;
  tri.reserve(static_cast<size_t>(std::min<int64_t>(F, int64_t{1} << 20)) * 3);
  int32_t faces_out = 0, next_real = 0, next_dummy = 0;
  int64_t faces_seen = 0;

  auto make = [&](int32_t v, int32_t owner) { return border.add({v, -1, -1, owner}); };
  std::vector<int32_t> opposite;
  opposite.reserve(tri.capacity());
  // The face just made: its first corner's index when real, else -1.
  int32_t corner0 = -1;
  auto own = [&](int k) { return corner0 < 0 ? -1 : corner0 + k; };
  // Pairs the corner `c` of the new face (c = corner0 + k) with the owner of element e, the
  // corner across the same edge.
  auto pair_across = [&](int k, int32_t e) {
    const int32_t o = border[e].owner;
    if (corner0 < 0 || o < 0) return;
    opposite[static_cast<size_t>(corner0 + k)] = tri[static_cast<size_t>(o)];
    opposite[static_cast<size_t>(o)] = tri[static_cast<size_t>(corner0 + k)];
  };
  // Coded faces per vertex, real and dummy, appended as the vertices appear (so a forged
  // header cannot make the decoder allocate more than the stream decodes).
  std::vector<uint8_t> real_count, dummy_count;
  auto new_real = [&] {
    if (next_real >= V) fail("more vertices than the header states");
    real_count.push_back(0);
    return next_real++;
  };
  auto count_of = [&](int32_t v) -> uint8_t& {
    return v < V ? real_count[static_cast<size_t>(v)] : dummy_count[static_cast<size_t>(v - V)];
  };
  auto face = [&](int32_t a, int32_t b, int32_t c) {
    if (a == b || b == c || a == c) fail("degenerate face");
    for (const int32_t v : {a, b, c}) {
      uint8_t& n = count_of(v);
      if (n < 255) ++n;
    }
    if (++faces_seen > face_limit + counts.components) fail("too many faces");
    corner0 = -1;
    if (a < V && b < V && c < V) {
      if (faces_out >= F) fail("more faces than the header states");
      tri.insert(tri.end(), {a, b, c});
      opposite.insert(opposite.end(), {-1, -1, -1});
      corner0 = 3 * faces_out;
      ++faces_out;
    }
  };

  OpCoder coder;
  for (int32_t comp = 0; comp < counts.components; ++comp) {
    const int32_t a = new_real(), b = new_real(), c = new_real();
    face(a, b, c);
    // a -> b is opposite corner c (2), b -> c corner a (0), c -> a corner b (1).
    const int32_t e0 = make(a, corner0 + 2), e1 = make(b, corner0), e2 = make(c, corner0 + 1);
    border.start(e0, e1, e2);
    while (border.cur >= 0) {
      if (dec.overrun()) fail("truncated");
      const int32_t size = border.current().size;
      const int32_t g = border.gate();
      const int32_t p = border.prev(g), n1 = border.next(g);
      const int32_t x = border[g].v, y = border[n1].v;
      const int op = coder.model(count_of(x), count_of(y)).decode(dec);
      coder.push(op);
      switch (op) {
        case kC:
        case kD: {
          int32_t z;
          if (op == kC) {
            z = new_real();
          } else {
            if (next_dummy >= D) fail("more dummy vertices than the header states");
            dummy_count.push_back(0);
            z = V + next_dummy++;
          }
          face(y, x, z);
          pair_across(2, g);
          const int32_t ea = make(x, own(0)), eb = make(z, own(1));
          border.grow(ea, eb);
          break;
        }
        case kR: {
          if (size < 3) fail("R on a short loop");
          face(y, x, border[border.next(n1)].v);
          pair_across(2, g);
          pair_across(1, n1);
          border.close_next(make(x, own(0)));
          break;
        }
        case kL: {
          if (size < 3) fail("L on a short loop");
          const int32_t z = border[p].v;
          face(y, x, z);
          pair_across(2, g);
          pair_across(0, p);
          border.close_prev(make(z, own(1)));
          break;
        }
        case kE: {
          if (size < 3) fail("E on a short loop");
          const int32_t z = border[p].v;
          if (border[border.next(n1)].v != z) fail("E does not close");
          face(y, x, z);
          pair_across(2, g);
          pair_across(1, n1);
          pair_across(0, p);
          border.close_both();
          break;
        }
        case kS: {
          const int64_t k = coder.split_offset.decode(dec) + 2;
          if (k < 2 || k > size - 1) fail("split offset out of range");
          const auto k32 = static_cast<int32_t>(k);
          const int32_t t = border.walk(g, k32);
          const int32_t z = border[t].v;
          face(y, x, z);
          pair_across(2, g);
          const int32_t ea = make(z, own(1)), eb = make(x, own(0));
          border.split(t, k32, eb, ea, false);
          break;
        }
        case kM: {
          const int64_t index = coder.merge_index.decode(dec);
          const int64_t k = coder.merge_offset.decode(dec);
          const auto& stack = border.stack();
          if (index < 0 || index >= static_cast<int64_t>(stack.size()))
            fail("merge index out of range");
          const auto pos = static_cast<int64_t>(stack.size()) - 1 - index;
          const auto o_loop = border.loop(stack[static_cast<size_t>(pos)]);
          if (k < 0 || k >= o_loop.size) fail("merge offset out of range");
          const int32_t t = border.walk(o_loop.gate, static_cast<int32_t>(k));
          const int32_t z = border[t].v;
          face(y, x, z);
          pair_across(2, g);
          const int32_t ea = make(x, own(0)), eb = make(z, own(1));
          const int64_t merged = static_cast<int64_t>(size) + o_loop.size + 1;
          if (merged > 4 * static_cast<int64_t>(F) + 8) fail("loop too long");
          border.merge(static_cast<size_t>(pos), t, ea, eb, static_cast<int32_t>(merged), false);
          break;
        }
        default:
          fail("unknown operation");
      }
    }
  }
  if (next_real != V) fail("fewer vertices than the header states");
  if (next_dummy != D) fail("fewer dummy vertices than the header states");
  if (faces_out != F) fail("fewer faces than the header states");
  DecodedConnectivity result;
  result.faces.resize(F, 3);
  std::copy(tri.begin(), tri.end(), result.faces.data());
  result.opposite = std::move(opposite);
  return result;
}

}  // namespace asperity::detail
