#include "v2m/tessellate/marching_cubes.h"

#include <functional>
#include <stdexcept>
#include <vector>

namespace v2m::tessellate {

namespace {

constexpr int kFaces = 6;

int EdgeOf(int c0, int c1) {
  const int diff = c0 ^ c1;
  const int axis = diff == 1 ? 0 : (diff == 2 ? 1 : 2);
  const int lower = c0 & c1;
  // The two bits other than `axis`, packed in order.
  int combo = 0, bit = 0;
  for (int a = 0; a < 3; ++a)
    if (a != axis) combo |= ((lower >> a) & 1) << bit++;
  return axis * 4 + combo;
}

// The four corners of face `face` (axis face / 2, side face % 2) in
// counter-clockwise order seen from outside the cube.
std::array<int, 4> FaceCorners(int face) {
  const int a = face / 2, s = face % 2, b = (a + 1) % 3, c = (a + 2) % 3;
  // (0,0) (1,0) (1,1) (0,1) in (b, c) is counter-clockwise seen from +a,
  // since e_b × e_c = e_a; the side at 0 looks from −a and goes the other way.
  const int bc[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  std::array<int, 4> q{};
  for (int i = 0; i < 4; ++i) {
    const int k = s ? i : (4 - i) % 4;
    q[i] = (s << a) | (bc[k][0] << b) | (bc[k][1] << c);
  }
  return q;
}

bool Inside(int sign_case, int corner) { return (sign_case >> corner) & 1; }

bool FaceIsAmbiguous(int sign_case, const std::array<int, 4>& q) {
  const bool i0 = Inside(sign_case, q[0]), i1 = Inside(sign_case, q[1]);
  return i0 == Inside(sign_case, q[2]) && i1 == Inside(sign_case, q[3]) && i0 != i1;
}

// Chords of one face: each from an edge where the boundary (walked
// counter-clockwise from outside) leaves the negative region to an edge where
// it enters one, so that the negative region lies on the same side of every
// chord and the chords chain into consistently oriented loops.
void AddFaceChords(int sign_case, int face, bool connect_inside, std::array<int, 12>* next) {
  const std::array<int, 4> q = FaceCorners(face);
  int enter[2], leave[2], ne = 0, nl = 0, order[4], n = 0;
  for (int i = 0; i < 4; ++i) {
    const int c0 = q[i], c1 = q[(i + 1) % 4];
    if (Inside(sign_case, c0) == Inside(sign_case, c1)) continue;
    const int edge = EdgeOf(c0, c1);
    order[n++] = edge;
    if (Inside(sign_case, c1)) enter[ne++] = edge;
    else leave[nl++] = edge;
  }
  if (n == 2) {
    (*next)[leave[0]] = enter[0];
    return;
  }
  if (n != 4) return;
  // Rotate the crossings so that they read enter, leave, enter, leave.
  const bool starts_entering = order[0] == enter[0] || order[0] == enter[1];
  const int e1 = starts_entering ? order[0] : order[1], l1 = starts_entering ? order[1] : order[2];
  const int e2 = starts_entering ? order[2] : order[3], l2 = starts_entering ? order[3] : order[0];
  if (connect_inside) {  // one negative region through the face centre
    (*next)[l1] = e2;
    (*next)[l2] = e1;
  } else {  // each negative corner cut off on its own
    (*next)[l1] = e1;
    (*next)[l2] = e2;
  }
}

// Whether cube edges a and b lie on a common ambiguous face (four
// crossings). A fan diagonal between two crossings of such a face that no
// chord joins would run in the face, where the neighbouring cube may draw the
// same segment: the surface would fold onto itself there. (On a face with two
// crossings the two are joined by a chord, so they are never a diagonal.)
bool ShareAnAmbiguousFace(int sign_case, int a, int b) {
  for (int f = 0; f < kFaces; ++f) {
    const std::array<int, 4> q = FaceCorners(f);
    if (!FaceIsAmbiguous(sign_case, q)) continue;
    bool has_a = false, has_b = false;
    for (int i = 0; i < 4; ++i) {
      const int e = EdgeOf(q[i], q[(i + 1) % 4]);
      has_a |= e == a;
      has_b |= e == b;
    }
    if (has_a && has_b) return true;
  }
  return false;
}

// A triangulation of the loop (vertices in loop order) whose diagonals avoid
// ambiguous faces, found by the interval recursion of polygon triangulation:
// the triangle on chord (i, j) has its apex k in (i, j), and chords (i, k),
// (k, j) must be loop edges or allowed diagonals. False when none exists.
bool TriangulateLoop(int sign_case, const std::vector<int>& loop, std::vector<std::array<int, 3>>* out) {
  const int n = static_cast<int>(loop.size());
  auto allowed = [&](int i, int j) { return j - i == 1 || (i == 0 && j == n - 1) || !ShareAnAmbiguousFace(sign_case, loop[i], loop[j]); };
  // apex[i][j]: an apex for the sub-polygon i..j, −1 = none, −2 = not computed.
  std::vector<std::vector<int>> apex(n, std::vector<int>(n, -2));
  std::function<bool(int, int)> solvable = [&](int i, int j) -> bool {
    if (j - i < 2) return true;
    if (apex[i][j] != -2) return apex[i][j] >= 0;
    apex[i][j] = -1;
    for (int k = i + 1; k < j; ++k)
      if (allowed(i, k) && allowed(k, j) && solvable(i, k) && solvable(k, j)) {
        apex[i][j] = k;
        break;
      }
    return apex[i][j] >= 0;
  };
  if (!solvable(0, n - 1)) return false;
  std::function<void(int, int)> emit = [&](int i, int j) {
    if (j - i < 2) return;
    const int k = apex[i][j];
    out->push_back({loop[i], loop[k], loop[j]});
    emit(i, k);
    emit(k, j);
  };
  emit(0, n - 1);
  return true;
}

struct CaseSurface {
  std::vector<CubeTriangle> triangles;
  std::vector<std::uint8_t> centre_edges;
};

CaseSurface Triangulate(int sign_case, int face_bits) {
  std::array<int, 12> next;
  next.fill(-1);
  for (int f = 0; f < kFaces; ++f) AddFaceChords(sign_case, f, (face_bits >> f) & 1, &next);
  CaseSurface surface;
  std::vector<CubeTriangle>& triangles = surface.triangles;
  std::array<bool, 12> used{};
  for (int start = 0; start < 12; ++start) {
    if (next[start] < 0 || used[start]) continue;
    std::vector<int> loop;
    for (int e = start; !used[e]; e = next[e]) {
      used[e] = true;
      loop.push_back(e);
    }
    // The loop runs clockwise around the outward normal (seen from the
    // non-negative side): fanning it backwards gives outward triangles.
    std::vector<std::array<int, 3>> tris;
    if (TriangulateLoop(sign_case, loop, &tris)) {
      // Each triangle (i, k, j) with i < k < j follows the loop's direction.
      for (const auto& t : tris)
        triangles.push_back({static_cast<std::uint8_t>(t[0]), static_cast<std::uint8_t>(t[2]), static_cast<std::uint8_t>(t[1])});
      continue;
    }
    // Every triangulation would draw in an ambiguous face (a tunnel through
    // the cube): fan around the loop's centre instead.
    if (!surface.centre_edges.empty()) throw std::logic_error("marching cubes: two loops of one cube need a centre");
    const int n = static_cast<int>(loop.size());
    for (int i = 0; i < n; ++i) {
      surface.centre_edges.push_back(static_cast<std::uint8_t>(loop[i]));
      triangles.push_back({kCubeCentre, static_cast<std::uint8_t>(loop[(i + 1) % n]), static_cast<std::uint8_t>(loop[i])});
    }
  }
  return surface;
}

// Every sign case × every choice on its faces (a bit per face, used only
// where the face is ambiguous): 256 × 64 small lists, built once.
struct Table {
  std::vector<CaseSurface> cases;
  std::array<std::array<int, 4>, kFaces> faces;
  Table() : cases(256 * 64) {
    for (int f = 0; f < kFaces; ++f) faces[f] = FaceCorners(f);
    for (int c = 0; c < 256; ++c)
      for (int bits = 0; bits < 64; ++bits) cases[c * 64 + bits] = Triangulate(c, bits);
  }
};

const Table& TheTable() {
  static const Table table;
  return table;
}

}  // namespace

std::array<int, 2> CubeEdgeCorners(int edge) {
  const int axis = edge / 4, combo = edge % 4;
  int lower = 0, bit = 0;
  for (int a = 0; a < 3; ++a)
    if (a != axis) lower |= ((combo >> bit++) & 1) << a;
  return {lower, lower | (1 << axis)};
}

CubeSurface CubeTriangles(const std::array<float, 8>& values) {
  int sign_case = 0;
  for (int c = 0; c < 8; ++c) sign_case |= (values[c] < 0) << c;
  if (sign_case == 0 || sign_case == 255) return {};
  const Table& table = TheTable();
  int face_bits = 0;
  for (int f = 0; f < kFaces; ++f) {
    const std::array<int, 4>& q = table.faces[f];
    if (!FaceIsAmbiguous(sign_case, q)) continue;
    const float mean = values[q[0]] + values[q[1]] + values[q[2]] + values[q[3]];
    face_bits |= (mean < 0) << f;
  }
  const CaseSurface& t = table.cases[sign_case * 64 + face_bits];
  return {{t.triangles.data(), t.triangles.size()}, {t.centre_edges.data(), t.centre_edges.size()}};
}

}  // namespace v2m::tessellate
