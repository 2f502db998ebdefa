#include "v2m/texture/view_selection.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"
#include "v2m/core/max_flow.h"
#include "v2m/core/parallel.h"
#include "v2m/core/progress.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <queue>

namespace v2m::texture {

namespace {

constexpr double kCostScale = 16;  // integer cost units per pixel²

double FaceArea(const TriangleMesh& mesh, std::size_t f) {
  const auto& face = mesh.faces[f];
  const Vec3d a = mesh.vertices[face[0]].cast<double>(), b = mesh.vertices[face[1]].cast<double>(),
              c = mesh.vertices[face[2]].cast<double>();
  return 0.5 * (b - a).cross(c - a).norm();
}

float MaxArea(std::span<const ViewCandidate> c) {
  float m = 0;
  for (const ViewCandidate& v : c) m = std::max(m, v.area_px);
  return m;
}

// Index of `view` in the (view-sorted) candidate list, or −1.
int Find(std::span<const ViewCandidate> c, std::int32_t view) {
  if (view < 0) return -1;
  auto it = std::lower_bound(c.begin(), c.end(), static_cast<std::uint32_t>(view),
                             [](const ViewCandidate& x, std::uint32_t v) { return x.view < v; });
  return it != c.end() && it->view == static_cast<std::uint32_t>(view) ? static_cast<int>(it - c.begin()) : -1;
}

// Seam weight per adjacency edge in pixels (before the smoothness factor).
std::vector<double> SeamLengthsPx(const TriangleMesh& mesh, const FaceCandidates& candidates,
                                  const FaceAdjacency& adjacency) {
  const std::size_t F = mesh.faces.size();
  std::vector<double> resolution(F, 0);  // pixels per scene unit in the face's best view
  ParallelFor(0, static_cast<std::int64_t>(F), [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t f = b; f < e; ++f) {
      const float amax = MaxArea(candidates.of(static_cast<std::size_t>(f)));
      const double area = FaceArea(mesh, static_cast<std::size_t>(f));
      resolution[static_cast<std::size_t>(f)] = amax > 0 && area > 0 ? std::sqrt(amax / area) : 0;
    }
  }, 1024);
  std::vector<double> length(adjacency.edges.size());
  ParallelFor(0, static_cast<std::int64_t>(length.size()), [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) {
      const auto& edge = adjacency.edges[static_cast<std::size_t>(i)];
      const double world = (mesh.vertices[edge.a] - mesh.vertices[edge.b]).cast<double>().norm();
      length[static_cast<std::size_t>(i)] = world * std::max(resolution[edge.f], resolution[edge.g]);
    }
  }, 4096);
  return length;
}

std::size_t CountPatches(const FaceAdjacency& adjacency, const std::vector<std::int32_t>& label) {
  const std::size_t F = label.size();
  std::vector<std::uint8_t> seen(F, 0);
  std::vector<std::uint32_t> stack;
  std::size_t patches = 0;
  for (std::size_t s = 0; s < F; ++s) {
    if (seen[s] || label[s] < 0) continue;
    ++patches;
    seen[s] = 1;
    stack.assign(1, static_cast<std::uint32_t>(s));
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      for (std::uint32_t e : adjacency.of(f)) {
        const std::uint32_t g = adjacency.Other(e, f);
        if (!seen[g] && label[g] == label[f]) {
          seen[g] = 1;
          stack.push_back(g);
        }
      }
    }
  }
  return patches;
}

LabelingStats Evaluate(const FaceCandidates& candidates, const FaceAdjacency& adjacency,
                       const std::vector<double>& seam_px, const std::vector<std::int32_t>& label,
                       double smoothness) {
  LabelingStats s;
  for (std::size_t f = 0; f < label.size(); ++f) {
    if (label[f] < 0) continue;
    ++s.textured_faces;
    const auto c = candidates.of(f);
    const int i = Find(c, label[f]);
    if (i < 0) throw InvalidArgument("labelling: face " + std::to_string(f) + " has a view that does not see it");
    s.data_cost += MaxArea(c) - c[static_cast<std::size_t>(i)].area_px;
  }
  for (std::size_t e = 0; e < adjacency.edges.size(); ++e) {
    const auto& edge = adjacency.edges[e];
    if (label[edge.f] < 0 || label[edge.g] < 0 || label[edge.f] == label[edge.g]) continue;
    ++s.seam_edges;
    s.seam_length_px += seam_px[e];
  }
  s.energy = s.data_cost + smoothness * s.seam_length_px;
  s.patches = CountPatches(adjacency, label);
  return s;
}

// ------------------------------------------------------------- kBest

std::vector<std::int32_t> BestC1(const FaceCandidates& candidates) {
  std::vector<std::int32_t> label(candidates.faces(), -1);
  for (std::size_t f = 0; f < label.size(); ++f) {
    float best = 0;
    for (const ViewCandidate& c : candidates.of(f))
      if (label[f] < 0 || c.c1 < best) {
        best = c.c1;
        label[f] = static_cast<std::int32_t>(c.view);
      }
  }
  return label;
}

// Region growing with the neighbour bonus (spec §6 step 6).
std::vector<std::int32_t> GrowClusters(const FaceCandidates& candidates, const FaceAdjacency& adjacency,
                                       double bonus_factor) {
  const std::size_t F = candidates.faces();
  std::vector<std::int32_t> best = BestC1(candidates);
  std::vector<double> best_c1;
  for (std::size_t f = 0; f < F; ++f)
    if (best[f] >= 0) best_c1.push_back(candidates.of(f)[static_cast<std::size_t>(Find(candidates.of(f), best[f]))].c1);
  if (best_c1.empty()) return best;
  std::nth_element(best_c1.begin(), best_c1.begin() + static_cast<std::ptrdiff_t>(best_c1.size() / 2), best_c1.end());
  const double a_tex = bonus_factor * std::max(best_c1[best_c1.size() / 2], 1e-12);
  struct Item {
    double score;
    std::uint32_t face, view;
    bool operator<(const Item& o) const {  // min-heap on (score, face, view)
      if (score != o.score) return score > o.score;
      if (face != o.face) return face > o.face;
      return view > o.view;
    }
  };
  std::priority_queue<Item> queue;
  for (std::size_t f = 0; f < F; ++f)
    if (best[f] >= 0)
      queue.push({candidates.of(f)[static_cast<std::size_t>(Find(candidates.of(f), best[f]))].c1,
                  static_cast<std::uint32_t>(f), static_cast<std::uint32_t>(best[f])});
  std::vector<std::int32_t> label(F, -1);
  while (!queue.empty()) {
    const Item it = queue.top();
    queue.pop();
    if (label[it.face] >= 0) continue;
    label[it.face] = static_cast<std::int32_t>(it.view);
    for (std::uint32_t e : adjacency.of(it.face)) {
      const std::uint32_t g = adjacency.Other(e, it.face);
      if (label[g] >= 0) continue;
      const auto c = candidates.of(g);
      const int i = Find(c, static_cast<std::int32_t>(it.view));
      if (i >= 0) queue.push({c[static_cast<std::size_t>(i)].c1 - a_tex, g, it.view});
    }
  }
  return label;
}

// ------------------------------------------------------------- kGraph

class Expansion {
 public:
  Expansion(const FaceCandidates& candidates, const FaceAdjacency& adjacency, const std::vector<double>& seam_px,
            std::size_t views, double smoothness)
      : cand_(candidates), adj_(adjacency), views_(views) {
    const std::size_t F = candidates.faces();
    weight_.resize(adjacency.edges.size());
    for (std::size_t e = 0; e < weight_.size(); ++e)
      weight_[e] = static_cast<MaxFlow::Cap>(std::llround(kCostScale * smoothness * seam_px[e]));
    amax_.resize(F);
    for (std::size_t f = 0; f < F; ++f) amax_[f] = MaxArea(candidates.of(f));
    // Faces per view (CSR), with the candidate's index.
    view_offsets_.assign(views + 1, 0);
    for (const ViewCandidate& c : candidates.entries) ++view_offsets_[c.view + 1];
    for (std::size_t v = 0; v < views; ++v) view_offsets_[v + 1] += view_offsets_[v];
    view_faces_.resize(view_offsets_[views]);
    std::vector<std::uint64_t> fill(view_offsets_.begin(), view_offsets_.end() - 1);
    for (std::size_t f = 0; f < F; ++f) {
      const auto c = candidates.of(f);
      for (std::size_t i = 0; i < c.size(); ++i)
        view_faces_[fill[c[i].view]++] = {static_cast<std::uint32_t>(f), static_cast<std::uint32_t>(i)};
    }
    local_.assign(F, -1);
  }

  MaxFlow::Cap Data(std::size_t f, std::size_t candidate_index) const {
    return static_cast<MaxFlow::Cap>(
        std::llround(kCostScale * (amax_[f] - cand_.of(f)[candidate_index].area_px)));
  }

  // One expansion move; returns the number of faces that switched to alpha.
  std::size_t Expand(std::uint32_t alpha, std::vector<std::int32_t>& label, std::vector<int>& label_index) {
    active_.clear();
    active_index_.clear();
    for (std::uint64_t i = view_offsets_[alpha]; i < view_offsets_[alpha + 1]; ++i) {
      const auto [f, ci] = view_faces_[i];
      if (label[f] == static_cast<std::int32_t>(alpha)) continue;
      local_[f] = static_cast<int>(active_.size());
      active_.push_back(f);
      active_index_.push_back(ci);
    }
    if (active_.empty()) return 0;
    graph_.Reset(static_cast<int>(active_.size()));
    const auto a = static_cast<std::int32_t>(alpha);
    for (std::size_t i = 0; i < active_.size(); ++i) {
      const std::uint32_t f = active_[i];
      MaxFlow::Cap e0 = Data(f, static_cast<std::size_t>(label_index[f])), e1 = Data(f, active_index_[i]);
      for (std::uint32_t e : adj_.of(f)) {
        const std::uint32_t g = adj_.Other(e, f);
        const std::int32_t lg = label[g];
        if (lg < 0) continue;
        const MaxFlow::Cap w = weight_[e];
        if (local_[g] < 0) {  // fixed neighbour
          e0 += lg != label[f] ? w : 0;
          e1 += lg != a ? w : 0;
        } else if (f < g) {  // pair term, once
          const MaxFlow::Cap A = label[f] != lg ? w : 0;  // E00; E01 = E10 = w, E11 = 0
          e1 += w - A;
          graph_.AddTerminal(local_[g], -w, 0);
          graph_.AddEdge(static_cast<int>(i), local_[g], 2 * w - A, 0);
        }
      }
      graph_.AddTerminal(static_cast<int>(i), e1, e0);
    }
    graph_.Solve();
    std::size_t changed = 0;
    for (std::size_t i = 0; i < active_.size(); ++i) {
      const std::uint32_t f = active_[i];
      if (graph_.InSinkSet(static_cast<int>(i))) {
        label[f] = a;
        label_index[f] = static_cast<int>(active_index_[i]);
        ++changed;
      }
      local_[f] = -1;
    }
    return changed;
  }

 private:
  const FaceCandidates& cand_;
  const FaceAdjacency& adj_;
  std::size_t views_;
  std::vector<MaxFlow::Cap> weight_;
  std::vector<float> amax_;
  std::vector<std::uint64_t> view_offsets_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> view_faces_;
  std::vector<int> local_;
  std::vector<std::uint32_t> active_;
  std::vector<std::uint32_t> active_index_;
  MaxFlow graph_;
};

}  // namespace

LabelingStats EvaluateLabeling(const TriangleMesh& mesh, const FaceCandidates& candidates,
                               const FaceAdjacency& adjacency, const std::vector<std::int32_t>& label,
                               double smoothness) {
  if (label.size() != candidates.faces() || candidates.faces() != mesh.faces.size())
    throw InvalidArgument("EvaluateLabeling: sizes of mesh, candidates and labels differ");
  return Evaluate(candidates, adjacency, SeamLengthsPx(mesh, candidates, adjacency), label, smoothness);
}

Labeling SelectViews(const TriangleMesh& mesh, const FaceCandidates& candidates, const FaceAdjacency& adjacency,
                     std::size_t view_count, const ViewSelectionOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t F = mesh.faces.size();
  if (candidates.faces() != F || adjacency.offsets.size() != F + 1)
    throw InvalidArgument("SelectViews: the candidates or the adjacency do not belong to the mesh");
  for (const ViewCandidate& c : candidates.entries)
    if (c.view >= view_count) throw InvalidArgument("SelectViews: candidate view out of range");
  const std::vector<double> seam_px = SeamLengthsPx(mesh, candidates, adjacency);
  Labeling out;
  int cycles = 0;
  std::size_t moves = 0;
  double initial = 0;
  if (options.method == ViewSelectionMethod::kBest) {
    out.label = options.neighbour_bonus > 0 ? GrowClusters(candidates, adjacency, options.neighbour_bonus)
                                            : BestC1(candidates);
  } else {
    // Start: the largest projection per face.
    out.label.assign(F, -1);
    std::vector<int> index(F, -1);
    for (std::size_t f = 0; f < F; ++f) {
      const auto c = candidates.of(f);
      for (std::size_t i = 0; i < c.size(); ++i)
        if (index[f] < 0 || c[i].area_px > c[static_cast<std::size_t>(index[f])].area_px) index[f] = static_cast<int>(i);
      if (index[f] >= 0) out.label[f] = static_cast<std::int32_t>(c[static_cast<std::size_t>(index[f])].view);
    }
    initial = Evaluate(candidates, adjacency, seam_px, out.label, options.smoothness).energy;
    if (options.smoothness > 0) {
      Expansion expansion(candidates, adjacency, seam_px, view_count, options.smoothness);
      Progress progress("texture: view selection", static_cast<std::int64_t>(options.max_cycles * view_count));
      for (cycles = 1; cycles <= options.max_cycles; ++cycles) {
        std::size_t changed = 0;
        for (std::uint32_t alpha = 0; alpha < view_count; ++alpha) {
          const std::size_t c = expansion.Expand(alpha, out.label, index);
          changed += c;
          moves += c > 0;
          progress.Advance();
        }
        std::size_t textured = 0;
        for (std::int32_t l : out.label) textured += l >= 0;
        if (changed == 0 || static_cast<double>(changed) < options.min_change_fraction * static_cast<double>(textured))
          break;
      }
      cycles = std::min(cycles, options.max_cycles);
    }
  }
  out.stats = Evaluate(candidates, adjacency, seam_px, out.label, options.smoothness);
  out.stats.cycles = cycles;
  out.stats.moves = moves;
  out.stats.initial_energy = options.method == ViewSelectionMethod::kGraph ? initial : out.stats.energy;
  out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  V2M_LOG_INFO("texture: view selection ({}): {} faces textured, {} patches, {} seam edges ({:.0f} px), energy {:.4g}"
               "{}, {:.2f} s",
               ToString(options.method), out.stats.textured_faces, out.stats.patches, out.stats.seam_edges,
               out.stats.seam_length_px, out.stats.energy,
               options.method == ViewSelectionMethod::kGraph
                   ? fmt::format(" (start {:.4g}, {} cycles, {} moves)", initial, cycles, moves)
                   : std::string(),
               out.stats.seconds);
  return out;
}

}  // namespace v2m::texture
