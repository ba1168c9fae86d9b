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
  struct Loop {
    int32_t gate, size;
  };
  std::vector<Elem> el;
  el.reserve(static_cast<size_t>(total_faces) * 2 + 16);
  std::vector<int32_t> he_elem(static_cast<size_t>(total_faces) * 3, -1);
  std::vector<uint8_t> face_done(static_cast<size_t>(total_faces), 0);
  std::vector<Loop> loops;
  std::vector<int32_t> stack;
  const int32_t all_vertices = mesh.real_vertices + mesh.dummy_vertices;
  std::vector<int32_t> id(static_cast<size_t>(all_vertices), -1);

  CodedConnectivity out;
  out.vertex_of.reserve(static_cast<size_t>(mesh.real_vertices));
  std::vector<std::array<int32_t, 3>> coded;
  coded.reserve(static_cast<size_t>(mesh.real_faces));
  int32_t next_dummy = 0;

  auto make = [&](int32_t he, int32_t loop) {
    el.push_back({he, -1, -1, loop});
    he_elem[static_cast<size_t>(he)] = static_cast<int32_t>(el.size()) - 1;
    return static_cast<int32_t>(el.size()) - 1;
  };
  auto link = [&](int32_t a, int32_t b) {
    el[static_cast<size_t>(a)].next = b;
    el[static_cast<size_t>(b)].prev = a;
  };
  auto drop = [&](int32_t e) { he_elem[static_cast<size_t>(el[static_cast<size_t>(e)].he)] = -1; };
  auto relabel = [&](int32_t start, int32_t count, int32_t loop) {
    for (int32_t e = start, i = 0; i < count; ++i, e = el[static_cast<size_t>(e)].next)
      el[static_cast<size_t>(e)].loop = loop;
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
    int32_t cur = static_cast<int32_t>(loops.size());
    const int32_t e0 = make(3 * f0, cur), e1 = make(3 * f0 + 1, cur), e2 = make(3 * f0 + 2, cur);
    link(e0, e1);
    link(e1, e2);
    link(e2, e0);
    loops.push_back({e0, 3});

    while (true) {
      Loop& L = loops[static_cast<size_t>(cur)];
      const int32_t g = L.gate;
      const int32_t hg = el[static_cast<size_t>(g)].he;
      const int32_t x = from(hg), y = to(hg);
      const int32_t o = opp[static_cast<size_t>(hg)];
      const int32_t face = o / 3;
      check(!face_done[static_cast<size_t>(face)], "gate faces a coded face");
      face_done[static_cast<size_t>(face)] = 1;
      const int32_t h1 = next_in_face(o), h2 = next_in_face(h1);  // x -> z, z -> y
      const int32_t z = to(h1);
      const bool closes_prev = face_done[static_cast<size_t>(opp[static_cast<size_t>(h1)] / 3)];
      const bool closes_next = face_done[static_cast<size_t>(opp[static_cast<size_t>(h2)] / 3)];
      const int32_t p = el[static_cast<size_t>(g)].prev, n1 = el[static_cast<size_t>(g)].next;
      int op;
      int32_t t = -1;  // S and M: the loop element leaving z that bounds the face's wedge
      if (closes_prev && closes_next) {
        op = kE;
        check(he_elem[static_cast<size_t>(opp[static_cast<size_t>(h1)])] == p &&
                  he_elem[static_cast<size_t>(opp[static_cast<size_t>(h2)])] == n1,
              "E does not close its neighbours");
        drop(p);
        drop(g);
        drop(n1);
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
        op = el[static_cast<size_t>(t)].loop == cur ? kS : kM;
      }
      coder.model(coded_faces_at[static_cast<size_t>(x)], coded_faces_at[static_cast<size_t>(y)])
          .encode(enc, op);
      coder.push(op);
      emit_face(o, h1, h2);
      count_face(x, y, z);

      switch (op) {
        case kC:
        case kD: {
          const int32_t a = make(h1, cur), b = make(h2, cur);
          drop(g);
          link(p, a);
          link(a, b);
          link(b, n1);
          L.size += 1;
          L.gate = b;
          break;
        }
        case kR: {
          const int32_t nn = el[static_cast<size_t>(n1)].next;
          drop(g);
          drop(n1);
          const int32_t a = make(h1, cur);
          link(p, a);
          link(a, nn);
          L.size -= 1;
          L.gate = a;
          break;
        }
        case kL: {
          const int32_t pp = el[static_cast<size_t>(p)].prev;
          drop(g);
          drop(p);
          const int32_t b = make(h2, cur);
          link(pp, b);
          link(b, n1);
          L.size -= 1;
          L.gate = b;
          break;
        }
        case kE: {
          if (L.size == 3) {
            if (stack.empty()) {
              cur = -1;
            } else {
              cur = stack.back();
              stack.pop_back();
            }
          } else {
            const int32_t pp = el[static_cast<size_t>(p)].prev;
            const int32_t nn = el[static_cast<size_t>(n1)].next;
            link(pp, nn);
            L.size -= 3;
            L.gate = nn;
          }
          break;
        }
        case kS: {
          int32_t k = 0;
          for (int32_t e = g; e != t; e = el[static_cast<size_t>(e)].next) ++k;
          check(k >= 2 && k <= L.size - 1, "split offset out of range");
          coder.split_offset.encode(enc, k - 2);
          const int32_t u = el[static_cast<size_t>(t)].prev;
          const int32_t size = L.size;
          drop(g);
          const int32_t ea = make(h2, cur), eb = make(h1, cur);  // z -> y closes A, x -> z B
          link(u, ea);
          link(ea, n1);
          link(p, eb);
          link(eb, t);
          const int32_t size_a = k, size_b = size - k + 1;
          const int32_t fresh = static_cast<int32_t>(loops.size());
          // Relabel the smaller part so the total relabelling cost stays O(n log n).
          if (size_a <= size_b) {
            relabel(n1, size_a, fresh);
            loops[static_cast<size_t>(cur)] = {eb, size_b};
            stack.push_back(cur);
            loops.push_back({ea, size_a});
            cur = fresh;
          } else {
            relabel(t, size_b, fresh);
            loops[static_cast<size_t>(cur)] = {ea, size_a};
            loops.push_back({eb, size_b});
            stack.push_back(fresh);
          }
          break;
        }
        case kM: {
          const int32_t other = el[static_cast<size_t>(t)].loop;
          const auto pos = std::find(stack.begin(), stack.end(), other) - stack.begin();
          check(pos < static_cast<std::ptrdiff_t>(stack.size()), "merge loop not on the stack");
          const int32_t index = static_cast<int32_t>(stack.size()) - 1 - static_cast<int32_t>(pos);
          const Loop o_loop = loops[static_cast<size_t>(other)];
          int32_t k = 0;
          for (int32_t e = o_loop.gate; e != t; e = el[static_cast<size_t>(e)].next) ++k;
          coder.merge_index.encode(enc, index);
          coder.merge_offset.encode(enc, k);
          stack.erase(stack.begin() + pos);
          const int32_t u = el[static_cast<size_t>(t)].prev;
          const int32_t size_cur = loops[static_cast<size_t>(cur)].size;
          drop(g);
          const int32_t a = make(h1, cur), b = make(h2, cur);
          link(p, a);
          link(a, t);
          link(u, b);
          link(b, n1);
          if (size_cur - 1 >= o_loop.size) {
            relabel(t, o_loop.size, cur);
          } else {
            relabel(n1, size_cur - 1, other);
            el[static_cast<size_t>(a)].loop = other;
            el[static_cast<size_t>(b)].loop = other;
            cur = other;
          }
          loops[static_cast<size_t>(cur)] = {b, size_cur + o_loop.size + 1};
          break;
        }
        default:
          break;
      }
      if (cur < 0) break;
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
  struct Loop {
    int32_t gate, size;
  };
  std::vector<Elem> el;
  el.reserve(static_cast<size_t>(std::min<int64_t>(F, 1 << 20)) * 2 + 16);
  std::vector<Loop> loops;
  std::vector<int32_t> stack;
  // Faces and the opposite table grow as faces are decoded (nothing is sized from the header
  // up front, so a forged face count cannot make the decoder allocate what it never decodes).
  std::vector<int32_t> tri;
  tri.reserve(static_cast<size_t>(std::min<int64_t>(F, int64_t{1} << 20)) * 3);
  int32_t faces_out = 0, next_real = 0, next_dummy = 0;
  int64_t faces_seen = 0;

  auto make = [&](int32_t v, int32_t owner) {
    el.push_back({v, -1, -1, owner});
    return static_cast<int32_t>(el.size()) - 1;
  };
  std::vector<int32_t> opposite;
  opposite.reserve(tri.capacity());
  // The face just made: its first corner's index when real, else -1.
  int32_t corner0 = -1;
  auto own = [&](int k) { return corner0 < 0 ? -1 : corner0 + k; };
  // Pairs the corner `c` of the new face (c = corner0 + k) with the owner of element e, the
  // corner across the same edge.
  auto pair_across = [&](int k, int32_t e) {
    const int32_t o = el[static_cast<size_t>(e)].owner;
    if (corner0 < 0 || o < 0) return;
    opposite[static_cast<size_t>(corner0 + k)] = tri[static_cast<size_t>(o)];
    opposite[static_cast<size_t>(o)] = tri[static_cast<size_t>(corner0 + k)];
  };
  auto link = [&](int32_t a, int32_t b) {
    el[static_cast<size_t>(a)].next = b;
    el[static_cast<size_t>(b)].prev = a;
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
  auto walk = [&](int32_t e, int32_t k) {
    for (int32_t i = 0; i < k; ++i) e = el[static_cast<size_t>(e)].next;
    return e;
  };

  OpCoder coder;
  for (int32_t comp = 0; comp < counts.components; ++comp) {
    const int32_t a = new_real(), b = new_real(), c = new_real();
    face(a, b, c);
    int32_t cur = static_cast<int32_t>(loops.size());
    // a -> b is opposite corner c (2), b -> c corner a (0), c -> a corner b (1).
    const int32_t e0 = make(a, corner0 + 2), e1 = make(b, corner0), e2 = make(c, corner0 + 1);
    link(e0, e1);
    link(e1, e2);
    link(e2, e0);
    loops.push_back({e0, 3});
    while (cur >= 0) {
      if (dec.overrun()) fail("truncated");
      Loop& L = loops[static_cast<size_t>(cur)];
      const int32_t g = L.gate;
      const int32_t p = el[static_cast<size_t>(g)].prev, n1 = el[static_cast<size_t>(g)].next;
      const int32_t x = el[static_cast<size_t>(g)].v, y = el[static_cast<size_t>(n1)].v;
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
          link(p, ea);
          link(ea, eb);
          link(eb, n1);
          L.size += 1;
          L.gate = eb;
          break;
        }
        case kR: {
          if (L.size < 3) fail("R on a short loop");
          const int32_t nn = el[static_cast<size_t>(n1)].next;
          const int32_t z = el[static_cast<size_t>(nn)].v;
          face(y, x, z);
          pair_across(2, g);
          pair_across(1, n1);
          const int32_t ea = make(x, own(0));
          link(p, ea);
          link(ea, nn);
          L.size -= 1;
          L.gate = ea;
          break;
        }
        case kL: {
          if (L.size < 3) fail("L on a short loop");
          const int32_t z = el[static_cast<size_t>(p)].v;
          face(y, x, z);
          pair_across(2, g);
          pair_across(0, p);
          const int32_t pp = el[static_cast<size_t>(p)].prev;
          const int32_t eb = make(z, own(1));
          link(pp, eb);
          link(eb, n1);
          L.size -= 1;
          L.gate = eb;
          break;
        }
        case kE: {
          if (L.size < 3) fail("E on a short loop");
          const int32_t z = el[static_cast<size_t>(p)].v;
          const int32_t nn = el[static_cast<size_t>(n1)].next;
          if (el[static_cast<size_t>(nn)].v != z) fail("E does not close");
          face(y, x, z);
          pair_across(2, g);
          pair_across(1, n1);
          pair_across(0, p);
          if (L.size == 3) {
            if (stack.empty()) {
              cur = -1;
            } else {
              cur = stack.back();
              stack.pop_back();
            }
          } else {
            const int32_t pp = el[static_cast<size_t>(p)].prev;
            link(pp, nn);
            L.size -= 3;
            L.gate = nn;
          }
          break;
        }
        case kS: {
          const int64_t k = coder.split_offset.decode(dec) + 2;
          if (k < 2 || k > L.size - 1) fail("split offset out of range");
          const auto k32 = static_cast<int32_t>(k);
          const int32_t t = walk(g, k32);
          const int32_t z = el[static_cast<size_t>(t)].v;
          face(y, x, z);
          const int32_t u = el[static_cast<size_t>(t)].prev;
          const int32_t size = L.size;
          pair_across(2, g);
          const int32_t ea = make(z, own(1)), eb = make(x, own(0));
          link(u, ea);
          link(ea, n1);
          link(p, eb);
          link(eb, t);
          loops[static_cast<size_t>(cur)] = {ea, k32};
          stack.push_back(static_cast<int32_t>(loops.size()));
          loops.push_back({eb, size - k32 + 1});
          break;
        }
        case kM: {
          const int64_t index = coder.merge_index.decode(dec);
          const int64_t k = coder.merge_offset.decode(dec);
          if (index < 0 || index >= static_cast<int64_t>(stack.size()))
            fail("merge index out of range");
          const auto pos = static_cast<int64_t>(stack.size()) - 1 - index;
          const int32_t other = stack[static_cast<size_t>(pos)];
          const Loop o_loop = loops[static_cast<size_t>(other)];
          if (k < 0 || k >= o_loop.size) fail("merge offset out of range");
          const int32_t t = walk(o_loop.gate, static_cast<int32_t>(k));
          const int32_t z = el[static_cast<size_t>(t)].v;
          face(y, x, z);
          stack.erase(stack.begin() + pos);
          const int32_t u = el[static_cast<size_t>(t)].prev;
          pair_across(2, g);
          const int32_t ea = make(x, own(0)), eb = make(z, own(1));
          link(p, ea);
          link(ea, t);
          link(u, eb);
          link(eb, n1);
          const int64_t size =
              static_cast<int64_t>(loops[static_cast<size_t>(cur)].size) + o_loop.size + 1;
          if (size > 4 * static_cast<int64_t>(F) + 8) fail("loop too long");
          loops[static_cast<size_t>(cur)] = {eb, static_cast<int32_t>(size)};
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
