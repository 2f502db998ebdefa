// View selection: one texturing view (label) per face.
//
// kBest — the dissertation (Sec. 5.4, spec §6 steps 5-6): among the views
//   that see the face wholly, the one with the smallest
//   c1 = |G C_k|·(1 − cos alpha). With a neighbour bonus A_tex > 0 the
//   score becomes c1 − A_tex·[a neighbour has view k], applied by region
//   growing from the best faces (a priority queue ordered by the score),
//   which textures the mesh cluster-wise.
//
// kGraph — beyond the dissertation (its Ch. 7 remedy 1, as in mvs-texturing):
//   the labelling l minimising the MRF energy on the face adjacency graph
//     E(l) = sum_f D_f(l_f) + sum_{(f,g) adjacent} w_fg·[l_f != l_g]
//   with the data term D_f(k) = a_max(f) − a_k(f) (pixels of resolution lost
//   against the face's best view; a_k = projected area) and the Potts seam
//   weight w_fg = smoothness · (length of the shared edge in pixels, in the
//   sharper of the two faces' best views). The solver is alpha-expansion
//   (Boykov, Veksler, Zabih 2001) with Boykov–Kolmogorov max-flow
//   (core/max_flow.h): Potts is a metric, so each expansion move is an exact
//   min-cut and the result is within a factor 2 of the global optimum —
//   unlike ICM or loopy BP, which offer no such bound and, with Potts, stall
//   at single-face changes. Costs are quantised to 1/16 pixel² (integer
//   capacities: exact and deterministic). Starts from the best-area labels;
//   cycles over the views in index order until a cycle changes nothing, or
//   fewer than min_change_fraction of the textured faces (or max_cycles).
//
// Faces without candidates get −1 (untextured) in both methods.
#pragma once

#include "v2m/core/triangle_mesh.h"
#include "v2m/texture/adjacency.h"
#include "v2m/texture/texture_options.h"
#include "v2m/texture/visibility.h"

#include <cstdint>
#include <vector>

namespace v2m::texture {

struct LabelingStats {
  std::size_t textured_faces = 0;
  std::size_t seam_edges = 0;      // adjacent textured faces with different views
  double seam_length_px = 0;       // their total length in pixels (as in the seam weight)
  double data_cost = 0;            // sum_f D_f(l_f) (pixels²)
  double energy = 0;               // data_cost + smoothness · seam_length_px
  std::size_t patches = 0;         // connected components of equal labels
  int cycles = 0;                  // kGraph: alpha-expansion cycles run
  std::size_t moves = 0;           // kGraph: expansions that changed labels
  double initial_energy = 0;       // kGraph: of the best-area start
  double seconds = 0;
};

struct Labeling {
  std::vector<std::int32_t> label;  // per face: view index, or −1
  LabelingStats stats;
};

Labeling SelectViews(const TriangleMesh& mesh, const FaceCandidates& candidates, const FaceAdjacency& adjacency,
                     std::size_t view_count, const ViewSelectionOptions& options);

// The energy terms of any labelling (for comparisons): data cost, seams and
// patches as defined above with `smoothness`.
LabelingStats EvaluateLabeling(const TriangleMesh& mesh, const FaceCandidates& candidates,
                               const FaceAdjacency& adjacency, const std::vector<std::int32_t>& label,
                               double smoothness);

}  // namespace v2m::texture
