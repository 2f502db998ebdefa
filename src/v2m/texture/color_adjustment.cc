#include "v2m/texture/color_adjustment.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/parallel.h"
#include "v2m/texture/image_sampling.h"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace v2m::texture {

namespace {

struct Pair {
  std::uint32_t i, j;  // i < j
  float w;
  bool operator<(const Pair& o) const { return i != o.i ? i < o.i : j < o.j; }
};

struct Constraint {
  std::uint32_t i, j;  // want g_i − g_j = d
  float w;
  Vec3f d;
};

// Symmetric sparse matrix in CSR form (both triangles stored), with its diagonal.
struct Sym {
  std::vector<std::uint64_t> offsets;
  std::vector<std::uint32_t> cols;
  std::vector<double> vals;
  std::vector<double> diag;

  // y = A x for n×3 row-major vectors.
  void Multiply(const std::vector<Eigen::Vector3d>& x, std::vector<Eigen::Vector3d>& y) const {
    const auto n = static_cast<std::int64_t>(diag.size());
    ParallelFor(0, n, [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t r = b; r < e; ++r) {
        Eigen::Vector3d s = diag[static_cast<std::size_t>(r)] * x[static_cast<std::size_t>(r)];
        for (std::uint64_t k = offsets[static_cast<std::size_t>(r)]; k < offsets[static_cast<std::size_t>(r) + 1]; ++k)
          s += vals[k] * x[cols[k]];
        y[static_cast<std::size_t>(r)] = s;
      }
    }, 4096);
  }
};

// Builds the Laplacian-like normal matrix from merged pairs plus eps·I.
Sym BuildMatrix(std::size_t n, std::vector<Pair>& pairs, double eps) {
  tbb::parallel_sort(pairs.begin(), pairs.end());
  std::size_t m = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (m > 0 && pairs[m - 1].i == pairs[k].i && pairs[m - 1].j == pairs[k].j)
      pairs[m - 1].w += pairs[k].w;
    else
      pairs[m++] = pairs[k];
  }
  pairs.resize(m);
  Sym A;
  A.diag.assign(n, eps);
  A.offsets.assign(n + 1, 0);
  for (const Pair& p : pairs) {
    ++A.offsets[p.i + 1];
    ++A.offsets[p.j + 1];
    A.diag[p.i] += p.w;
    A.diag[p.j] += p.w;
  }
  for (std::size_t r = 0; r < n; ++r) A.offsets[r + 1] += A.offsets[r];
  A.cols.resize(A.offsets[n]);
  A.vals.resize(A.offsets[n]);
  std::vector<std::uint64_t> fill(A.offsets.begin(), A.offsets.end() - 1);
  for (const Pair& p : pairs) {  // sorted by (i, j): each row's columns come out sorted
    A.cols[fill[p.i]] = p.j;
    A.vals[fill[p.i]++] = -p.w;
  }
  for (const Pair& p : pairs) {
    A.cols[fill[p.j]] = p.i;
    A.vals[fill[p.j]++] = -p.w;
  }
  return A;
}

Eigen::Vector3d Dot3(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  return DeterministicReduce(
      0, static_cast<std::int64_t>(a.size()), 16384, Eigen::Vector3d(Eigen::Vector3d::Zero()),
      [&](std::int64_t s, std::int64_t e) {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (std::int64_t i = s; i < e; ++i) sum += a[static_cast<std::size_t>(i)].cwiseProduct(b[static_cast<std::size_t>(i)]);
        return sum;
      },
      [](const Eigen::Vector3d& x, const Eigen::Vector3d& y) { return Eigen::Vector3d(x + y); });
}

// Preconditioned conjugate gradients, three right-hand sides at once; x holds
// the start and receives the solution. Returns the iterations run.
int SolveCg(const Sym& A, const std::vector<Eigen::Vector3d>& b, std::vector<Eigen::Vector3d>& x, int max_iterations,
            double tolerance) {
  const std::size_t n = b.size();
  std::vector<Eigen::Vector3d> r(n), z(n), p(n), q(n);
  A.Multiply(x, q);
  for (std::size_t i = 0; i < n; ++i) r[i] = b[i] - q[i];
  const Eigen::Vector3d bnorm2 = Dot3(b, b);
  auto precondition = [&]() {
    ParallelFor(0, static_cast<std::int64_t>(n), [&](std::int64_t s, std::int64_t e) {
      for (std::int64_t i = s; i < e; ++i) z[static_cast<std::size_t>(i)] = r[static_cast<std::size_t>(i)] / A.diag[static_cast<std::size_t>(i)];
    }, 16384);
  };
  precondition();
  p = z;
  Eigen::Vector3d rz = Dot3(r, z);
  int it = 0;
  for (; it < max_iterations; ++it) {
    const Eigen::Vector3d rr = Dot3(r, r);
    bool done = true;
    for (int c = 0; c < 3; ++c) done = done && rr[c] <= tolerance * tolerance * std::max(bnorm2[c], 1e-300);
    if (done) break;
    A.Multiply(p, q);
    const Eigen::Vector3d pq = Dot3(p, q);
    Eigen::Vector3d alpha;
    for (int c = 0; c < 3; ++c) alpha[c] = pq[c] > 0 ? rz[c] / pq[c] : 0;
    ParallelFor(0, static_cast<std::int64_t>(n), [&](std::int64_t s, std::int64_t e) {
      for (std::int64_t i = s; i < e; ++i) {
        const auto k = static_cast<std::size_t>(i);
        x[k] += alpha.cwiseProduct(p[k]);
        r[k] -= alpha.cwiseProduct(q[k]);
      }
    }, 16384);
    precondition();
    const Eigen::Vector3d rz_new = Dot3(r, z);
    Eigen::Vector3d beta;
    for (int c = 0; c < 3; ++c) beta[c] = rz[c] > 0 ? rz_new[c] / rz[c] : 0;
    rz = rz_new;
    ParallelFor(0, static_cast<std::int64_t>(n), [&](std::int64_t s, std::int64_t e) {
      for (std::int64_t i = s; i < e; ++i) {
        const auto k = static_cast<std::size_t>(i);
        p[k] = z[k] + beta.cwiseProduct(p[k]);
      }
    }, 16384);
  }
  return it;
}

Vec3f LogColor(const cv::Mat& image, const Vec2d& p) {
  const Vec3f c = SampleBilinear(image, p);
  return Vec3f(std::log1p(c[0]), std::log1p(c[1]), std::log1p(c[2]));
}

// One constant offset per view (an exposure per frame): least squares over
// the seam rows, g(l) − g(l') = d, with a weak pull of every view towards 0
// that fixes the free constant. Per view rather than per patch: a view
// meets many others along many seams, so misregistration differences
// (roof colour against facade colour at a badly placed edge) average out
// instead of drifting along chains of small patches.
std::vector<Eigen::Vector3d> ViewOffsets(const std::vector<std::uint32_t>& seams, const std::vector<Constraint>& cons,
                                         const FaceAdjacency& adjacency, const std::vector<std::int32_t>& label,
                                         std::size_t views) {
  const auto N = static_cast<Eigen::Index>(views);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(N, N), rhs = Eigen::MatrixXd::Zero(N, 3);
  double wsum = 0;
  for (std::size_t k = 0; k < seams.size(); ++k) {
    const auto& edge = adjacency.edges[seams[k]];
    const Eigen::Index p = label[edge.f], q = label[edge.g];
    for (int s = 0; s < 2; ++s) {
      const Constraint& c = cons[2 * k + s];
      M(p, p) += c.w;
      M(q, q) += c.w;
      M(p, q) -= c.w;
      M(q, p) -= c.w;
      rhs.row(p) += c.w * c.d.cast<double>().transpose();
      rhs.row(q) -= c.w * c.d.cast<double>().transpose();
      wsum += c.w;
    }
  }
  // The pull: 1e-3 of the mean seam weight per view.
  M.diagonal().array() += 1e-3 * std::max(wsum, 1.0) / static_cast<double>(views);
  const Eigen::MatrixXd sol = M.ldlt().solve(rhs);
  std::vector<Eigen::Vector3d> G(views);
  for (std::size_t l = 0; l < views; ++l) G[l] = sol.row(static_cast<Eigen::Index>(l)).transpose();
  return G;
}

double OffsetRms(const std::vector<Eigen::Vector3d>& g) {
  double s = 0;
  for (const Eigen::Vector3d& v : g) s += v.squaredNorm();
  return g.empty() ? 0 : std::sqrt(s / (3.0 * static_cast<double>(g.size())));
}

}  // namespace

ColorAdjustment ComputeColorAdjustment(const TriangleMesh& mesh, const std::vector<std::int32_t>& label,
                                       const FaceAdjacency& adjacency, const std::vector<TextureView>& views,
                                       const ColorAdjustmentOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t F = mesh.faces.size();
  if (label.size() != F) throw InvalidArgument("ComputeColorAdjustment: one label per face expected");
  ColorAdjustment out;
  out.corner_offset.assign(3 * F, Vec3f::Zero());

  // Variables: (vertex, view) of textured corners.
  std::vector<std::uint64_t> keys;
  keys.reserve(3 * F);
  for (std::size_t f = 0; f < F; ++f)
    if (label[f] >= 0)
      for (int c = 0; c < 3; ++c) keys.push_back((std::uint64_t{mesh.faces[f][c]} << 32) | static_cast<std::uint32_t>(label[f]));
  tbb::parallel_sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  const std::size_t n = keys.size();
  out.stats.variables = n;
  if (n == 0) return out;
  auto var = [&](std::uint32_t v, std::int32_t l) {
    const std::uint64_t k = (std::uint64_t{v} << 32) | static_cast<std::uint32_t>(l);
    return static_cast<std::uint32_t>(std::lower_bound(keys.begin(), keys.end(), k) - keys.begin());
  };

  // Seam constraints: two per seam edge (one per end vertex).
  std::vector<std::uint32_t> seams;
  for (std::size_t e = 0; e < adjacency.edges.size(); ++e) {
    const auto& edge = adjacency.edges[e];
    if (label[edge.f] >= 0 && label[edge.g] >= 0 && label[edge.f] != label[edge.g])
      seams.push_back(static_cast<std::uint32_t>(e));
  }
  std::vector<Constraint> cons(2 * seams.size());
  const float robust = static_cast<float>(options.robust_log_difference);
  ParallelFor(0, static_cast<std::int64_t>(seams.size()), [&](std::int64_t s, std::int64_t e) {
    for (std::int64_t k = s; k < e; ++k) {
      const auto& edge = adjacency.edges[seams[static_cast<std::size_t>(k)]];
      const std::int32_t lf = label[edge.f], lg = label[edge.g];
      const Camera& cf = views[static_cast<std::size_t>(lf)].camera;
      const Camera& cg = views[static_cast<std::size_t>(lg)].camera;
      const cv::Mat& imf = views[static_cast<std::size_t>(lf)].image;
      const cv::Mat& img = views[static_cast<std::size_t>(lg)].image;
      const Vec3d A = mesh.vertices[edge.a].cast<double>(), B = mesh.vertices[edge.b].cast<double>();
      const double len = std::max((cf.Project(A) - cf.Project(B)).norm(), (cg.Project(A) - cg.Project(B)).norm());
      const int samples = std::clamp(static_cast<int>(std::lround(len)), 2, 16);
      Vec3f fa_f = Vec3f::Zero(), fa_g = Vec3f::Zero(), fb_f = Vec3f::Zero(), fb_g = Vec3f::Zero();
      float wa = 0, wb = 0;
      for (int i = 0; i < samples; ++i) {
        const double t = (i + 0.5) / samples;
        const Vec3d X = (1 - t) * A + t * B;
        const Vec3f lf_col = LogColor(imf, cf.Project(X)), lg_col = LogColor(img, cg.Project(X));
        const auto ta = static_cast<float>(1 - t), tb = static_cast<float>(t);
        fa_f += ta * lf_col;
        fa_g += ta * lg_col;
        fb_f += tb * lf_col;
        fb_g += tb * lg_col;
        wa += ta;
        wb += tb;
      }
      auto make = [&](std::uint32_t v, const Vec3f& from_f, const Vec3f& from_g) {
        Constraint c;
        c.i = var(v, lf);
        c.j = var(v, lg);
        c.d = from_g - from_f;  // g(v, lf) − g(v, lg) = f_lg − f_lf
        const float m = c.d.cwiseAbs().maxCoeff();
        c.w = m > robust ? robust / m : 1.0f;
        return c;
      };
      cons[2 * static_cast<std::size_t>(k)] = make(edge.a, fa_f / wa, fa_g / wa);
      cons[2 * static_cast<std::size_t>(k) + 1] = make(edge.b, fb_f / wb, fb_g / wb);
    }
  }, 256);
  out.stats.seam_constraints = cons.size();
  if (cons.empty()) {
    out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  }

  // Corner variables.
  std::vector<std::uint32_t> corner_var(3 * F, 0);
  ParallelFor(0, static_cast<std::int64_t>(F), [&](std::int64_t s, std::int64_t e) {
    for (std::int64_t f = s; f < e; ++f)
      if (label[static_cast<std::size_t>(f)] >= 0)
        for (int c = 0; c < 3; ++c)
          corner_var[3 * static_cast<std::size_t>(f) + c] =
              var(mesh.faces[static_cast<std::size_t>(f)][c], label[static_cast<std::size_t>(f)]);
  }, 4096);

  // Patches (connected components of equal labels) and the best constant
  // offset per patch: a small sparse least-squares problem.
  std::vector<std::int32_t> patch(F, -1);
  std::size_t patches = 0;
  {
    std::vector<std::uint32_t> stack;
    for (std::size_t s = 0; s < F; ++s) {
      if (patch[s] >= 0 || label[s] < 0) continue;
      const auto id = static_cast<std::int32_t>(patches++);
      patch[s] = id;
      stack.assign(1, static_cast<std::uint32_t>(s));
      while (!stack.empty()) {
        const std::uint32_t f = stack.back();
        stack.pop_back();
        for (std::uint32_t e : adjacency.of(f)) {
          const std::uint32_t g = adjacency.Other(e, f);
          if (patch[g] < 0 && label[g] == label[f]) {
            patch[g] = id;
            stack.push_back(g);
          }
        }
      }
    }
  }
  out.stats.patches = patches;
  // Start: one constant per view (its exposure), x = G(view of the variable).
  const std::vector<Eigen::Vector3d> G = ViewOffsets(seams, cons, adjacency, label, views.size());
  std::vector<Eigen::Vector3d> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = G[keys[i] & 0xffffffffu];
  out.stats.view_offset_rms = OffsetRms(G);

  // The full per-vertex system.
  std::vector<Pair> pairs;
  pairs.reserve(3 * F + cons.size());
  const auto mu = static_cast<float>(options.smoothness);
  for (std::size_t f = 0; f < F; ++f) {
    if (label[f] < 0) continue;
    for (int c = 0; c < 3; ++c) {
      std::uint32_t i = corner_var[3 * f + c], j = corner_var[3 * f + (c + 1) % 3];
      if (i == j) continue;
      if (i > j) std::swap(i, j);
      pairs.push_back({i, j, mu});
    }
  }
  std::vector<Eigen::Vector3d> b(n, Eigen::Vector3d::Zero());
  for (const Constraint& c : cons) {
    if (c.i == c.j) continue;
    pairs.push_back({std::min(c.i, c.j), std::max(c.i, c.j), c.w});
    b[c.i] += c.w * c.d.cast<double>();
    b[c.j] -= c.w * c.d.cast<double>();
  }
  // Local corrections h = x − x_G, pulled towards 0 with weight `prior`:
  // (L + prior·I) h = b − L x_G, where L x_G = A x_G − prior·x_G.
  const double prior = std::max(options.prior, 1e-6);
  const Sym A = BuildMatrix(n, pairs, prior);
  std::vector<Pair>().swap(pairs);
  {
    std::vector<Eigen::Vector3d> Ax(n);
    A.Multiply(x, Ax);
    for (std::size_t i = 0; i < n; ++i) b[i] -= Ax[i] - prior * x[i];
  }
  std::vector<Eigen::Vector3d> h(n, Eigen::Vector3d::Zero());
  out.stats.iterations = SolveCg(A, b, h, options.max_iterations, options.tolerance);
  for (std::size_t i = 0; i < n; ++i) x[i] += h[i];

  double before = 0, after = 0, wsum = 0;
  for (const Constraint& c : cons) {
    before += c.w * c.d.cast<double>().squaredNorm();
    after += c.w * (x[c.i] - x[c.j] - c.d.cast<double>()).squaredNorm();
    wsum += c.w;
  }
  out.stats.seam_rms_before = std::sqrt(before / (3 * wsum));
  out.stats.seam_rms_after = std::sqrt(after / (3 * wsum));
  for (std::size_t f = 0; f < F; ++f)
    if (label[f] >= 0)
      for (int c = 0; c < 3; ++c) out.corner_offset[3 * f + c] = x[corner_var[3 * f + c]].cast<float>();
  out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  V2M_LOG_INFO("texture: colour adjustment: {} variables, {} seam rows, {} patches, {} CG iterations; seam RMS "
               "{:.4f} -> {:.4f} (log units), {:.2f} s",
               n, cons.size(), patches, out.stats.iterations, out.stats.seam_rms_before, out.stats.seam_rms_after,
               out.stats.seconds);
  return out;
}

}  // namespace v2m::texture
