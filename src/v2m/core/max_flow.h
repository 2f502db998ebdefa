// Minimum s-t cut / maximum flow by the Boykov–Kolmogorov algorithm
// ("An experimental comparison of min-cut/max-flow algorithms for energy
// minimization in vision", PAMI 2004): two search trees grown from the
// terminals, augmentation along the paths where they meet, adoption of
// orphans. Integer capacities (exact, always terminates); written for the
// alpha-expansion moves of view_selection.cc, where graphs are sparse
// (a mesh's face adjacency) and have many terminal links.
//
//   MaxFlow g;  g.Reset(nodes);
//   g.AddTerminal(i, cost_if_sink, cost_if_source);   // any sign
//   g.AddEdge(i, j, cap_ij, cap_ji);
//   g.Solve();  g.InSinkSet(i);
//
// Deterministic: the result depends only on the order of the calls.
#pragma once

#include <cstdint>
#include <vector>

namespace v2m {

class MaxFlow {
 public:
  using Cap = std::int64_t;

  // Clears the graph and creates `nodes` nodes without edges.
  void Reset(int nodes);
  int nodes() const { return static_cast<int>(nodes_.size()); }

  // Terminal links of node i: `source_cap` is paid when i ends in the sink
  // set, `sink_cap` when it ends in the source set. Calls accumulate; any
  // sign is allowed (only the difference matters, plus a constant).
  void AddTerminal(int i, Cap source_cap, Cap sink_cap);
  // Directed capacities i→j and j→i (>= 0): cap_ij is paid when i is in the
  // source set and j in the sink set.
  void AddEdge(int i, int j, Cap cap_ij, Cap cap_ji);

  // Returns the value of the minimum cut (including the constants folded in
  // by AddTerminal).
  Cap Solve();
  // After Solve: true when node i is on the sink side of the minimum cut
  // (nodes reachable from neither terminal count as source side).
  bool InSinkSet(int i) const;

 private:
  static constexpr int kNone = -1, kTerminal = -2, kOrphan = -3;
  struct Node {
    int first = kNone;    // first outgoing arc
    int parent = kNone;   // arc to the parent in its tree, or kTerminal / kOrphan / kNone
    int next = kNone;     // next active node (itself for the last), kNone = not active
    int ts = 0, dist = 0; // time stamp and distance to the terminal (heuristics)
    bool is_sink = false;
    Cap tr_cap = 0;       // > 0: residual source→i, < 0: residual i→sink
  };
  struct Arc {
    int head;
    int next;  // next arc out of the same node
    Cap r_cap; // residual capacity
  };
  void SetActive(int i);
  int NextActive();
  void SetOrphanFront(int i);
  void SetOrphanRear(int i);
  void Augment(int middle);
  void ProcessOrphan(int i, bool in_sink_tree);

  std::vector<Node> nodes_;
  std::vector<Arc> arcs_;  // arcs 2k and 2k+1 are sisters
  Cap flow_ = 0;
  int queue_first_ = kNone, queue_last_ = kNone;
  std::vector<int> orphans_;
  std::size_t orphan_head_ = 0;
  int time_ = 0;
};

}  // namespace v2m
