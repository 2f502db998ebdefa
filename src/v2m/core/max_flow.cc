#include "v2m/core/max_flow.h"

#include "v2m/core/error.h"

#include <algorithm>
#include <limits>

namespace v2m {

void MaxFlow::Reset(int nodes) {
  nodes_.assign(static_cast<std::size_t>(nodes), Node{});
  arcs_.clear();
  flow_ = 0;
  queue_first_ = queue_last_ = kNone;
  orphans_.clear();
  orphan_head_ = 0;
  time_ = 0;
}

void MaxFlow::AddTerminal(int i, Cap source_cap, Cap sink_cap) {
  Node& n = nodes_[static_cast<std::size_t>(i)];
  const Cap delta = n.tr_cap;
  if (delta > 0)
    source_cap += delta;
  else
    sink_cap -= delta;
  flow_ += std::min(source_cap, sink_cap);
  n.tr_cap = source_cap - sink_cap;
}

void MaxFlow::AddEdge(int i, int j, Cap cap_ij, Cap cap_ji) {
  if (i == j || cap_ij < 0 || cap_ji < 0) throw InvalidArgument("MaxFlow::AddEdge: bad edge");
  const int a = static_cast<int>(arcs_.size());
  arcs_.push_back({j, nodes_[static_cast<std::size_t>(i)].first, cap_ij});
  arcs_.push_back({i, nodes_[static_cast<std::size_t>(j)].first, cap_ji});
  nodes_[static_cast<std::size_t>(i)].first = a;
  nodes_[static_cast<std::size_t>(j)].first = a + 1;
}

void MaxFlow::SetActive(int i) {
  Node& n = nodes_[static_cast<std::size_t>(i)];
  if (n.next != kNone) return;
  if (queue_last_ != kNone)
    nodes_[static_cast<std::size_t>(queue_last_)].next = i;
  else
    queue_first_ = i;
  queue_last_ = i;
  n.next = i;
}

int MaxFlow::NextActive() {
  while (queue_first_ != kNone) {
    const int i = queue_first_;
    Node& n = nodes_[static_cast<std::size_t>(i)];
    if (n.next == i) {
      queue_first_ = queue_last_ = kNone;
    } else {
      queue_first_ = n.next;
    }
    n.next = kNone;
    if (n.parent != kNone) return i;
  }
  return kNone;
}

void MaxFlow::SetOrphanFront(int i) {
  nodes_[static_cast<std::size_t>(i)].parent = kOrphan;
  // Front insertion: place before the unread part of the queue.
  if (orphan_head_ > 0) {
    orphans_[--orphan_head_] = i;
  } else {
    orphans_.insert(orphans_.begin(), i);
  }
}

void MaxFlow::SetOrphanRear(int i) {
  nodes_[static_cast<std::size_t>(i)].parent = kOrphan;
  orphans_.push_back(i);
}

void MaxFlow::Augment(int middle) {
  // middle: arc from a source-tree node to a sink-tree node.
  Cap bottleneck = arcs_[static_cast<std::size_t>(middle)].r_cap;
  // Source side.
  for (int i = arcs_[static_cast<std::size_t>(middle ^ 1)].head;;) {
    const int a = nodes_[static_cast<std::size_t>(i)].parent;
    if (a == kTerminal) break;
    bottleneck = std::min(bottleneck, arcs_[static_cast<std::size_t>(a ^ 1)].r_cap);
    i = arcs_[static_cast<std::size_t>(a)].head;
  }
  {
    int i = arcs_[static_cast<std::size_t>(middle ^ 1)].head;
    while (nodes_[static_cast<std::size_t>(i)].parent != kTerminal)
      i = arcs_[static_cast<std::size_t>(nodes_[static_cast<std::size_t>(i)].parent)].head;
    bottleneck = std::min(bottleneck, nodes_[static_cast<std::size_t>(i)].tr_cap);
  }
  // Sink side.
  for (int i = arcs_[static_cast<std::size_t>(middle)].head;;) {
    const int a = nodes_[static_cast<std::size_t>(i)].parent;
    if (a == kTerminal) {
      bottleneck = std::min(bottleneck, -nodes_[static_cast<std::size_t>(i)].tr_cap);
      break;
    }
    bottleneck = std::min(bottleneck, arcs_[static_cast<std::size_t>(a)].r_cap);
    i = arcs_[static_cast<std::size_t>(a)].head;
  }

  arcs_[static_cast<std::size_t>(middle ^ 1)].r_cap += bottleneck;
  arcs_[static_cast<std::size_t>(middle)].r_cap -= bottleneck;
  for (int i = arcs_[static_cast<std::size_t>(middle ^ 1)].head;;) {
    Node& n = nodes_[static_cast<std::size_t>(i)];
    const int a = n.parent;
    if (a == kTerminal) {
      n.tr_cap -= bottleneck;
      if (n.tr_cap == 0) SetOrphanFront(i);
      break;
    }
    arcs_[static_cast<std::size_t>(a)].r_cap += bottleneck;
    arcs_[static_cast<std::size_t>(a ^ 1)].r_cap -= bottleneck;
    const int next = arcs_[static_cast<std::size_t>(a)].head;
    if (arcs_[static_cast<std::size_t>(a ^ 1)].r_cap == 0) SetOrphanFront(i);
    i = next;
  }
  for (int i = arcs_[static_cast<std::size_t>(middle)].head;;) {
    Node& n = nodes_[static_cast<std::size_t>(i)];
    const int a = n.parent;
    if (a == kTerminal) {
      n.tr_cap += bottleneck;
      if (n.tr_cap == 0) SetOrphanFront(i);
      break;
    }
    arcs_[static_cast<std::size_t>(a ^ 1)].r_cap += bottleneck;
    arcs_[static_cast<std::size_t>(a)].r_cap -= bottleneck;
    const int next = arcs_[static_cast<std::size_t>(a)].head;
    if (arcs_[static_cast<std::size_t>(a)].r_cap == 0) SetOrphanFront(i);
    i = next;
  }
  flow_ += bottleneck;
}

// Finds a new parent for orphan i of the source tree (in_sink_tree = false)
// or the sink tree: the neighbour in the same tree, still rooted at its
// terminal, with the shortest distance to it, through an arc with residual
// capacity towards the terminal's side. Without one, i becomes free and its
// children become orphans. The two trees differ only in the direction of
// that arc: j → i for the source tree, i → j for the sink tree.
void MaxFlow::ProcessOrphan(int i, bool in_sink_tree) {
  const auto open_towards_tree = [&](int a0) {
    return arcs_[static_cast<std::size_t>(in_sink_tree ? a0 : a0 ^ 1)].r_cap > 0;
  };
  constexpr int kInfinite = std::numeric_limits<int>::max();
  int best_arc = kNone, best_dist = kInfinite;
  for (int a0 = nodes_[static_cast<std::size_t>(i)].first; a0 != kNone; a0 = arcs_[static_cast<std::size_t>(a0)].next) {
    if (!open_towards_tree(a0)) continue;
    int j = arcs_[static_cast<std::size_t>(a0)].head;
    if (nodes_[static_cast<std::size_t>(j)].is_sink != in_sink_tree || nodes_[static_cast<std::size_t>(j)].parent == kNone)
      continue;
    // Is j rooted at its terminal? Walk up, counting.
    int d = 0;
    for (;;) {
      Node& nj = nodes_[static_cast<std::size_t>(j)];
      if (nj.ts == time_) {
        d += nj.dist;
        break;
      }
      const int a = nj.parent;
      ++d;
      if (a == kTerminal) {
        nj.ts = time_;
        nj.dist = 1;
        break;
      }
      if (a == kOrphan) {
        d = kInfinite;
        break;
      }
      j = arcs_[static_cast<std::size_t>(a)].head;
    }
    if (d < kInfinite) {
      if (d < best_dist) {
        best_arc = a0;
        best_dist = d;
      }
      for (j = arcs_[static_cast<std::size_t>(a0)].head; nodes_[static_cast<std::size_t>(j)].ts != time_;
           j = arcs_[static_cast<std::size_t>(nodes_[static_cast<std::size_t>(j)].parent)].head) {
        nodes_[static_cast<std::size_t>(j)].ts = time_;
        nodes_[static_cast<std::size_t>(j)].dist = d--;
      }
    }
  }
  Node& n = nodes_[static_cast<std::size_t>(i)];
  n.parent = best_arc;
  if (best_arc != kNone) {
    n.ts = time_;
    n.dist = best_dist + 1;
    return;
  }
  n.parent = kNone;
  for (int a0 = n.first; a0 != kNone; a0 = arcs_[static_cast<std::size_t>(a0)].next) {
    const int j = arcs_[static_cast<std::size_t>(a0)].head;
    Node& nj = nodes_[static_cast<std::size_t>(j)];
    const int a = nj.parent;
    if (nj.is_sink != in_sink_tree || a == kNone) continue;
    if (open_towards_tree(a0)) SetActive(j);
    if (a != kTerminal && a != kOrphan && arcs_[static_cast<std::size_t>(a)].head == i) SetOrphanRear(j);
  }
}

MaxFlow::Cap MaxFlow::Solve() {
  queue_first_ = queue_last_ = kNone;
  orphans_.clear();
  orphan_head_ = 0;
  time_ = 0;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    Node& n = nodes_[i];
    n.next = kNone;
    n.ts = time_;
    if (n.tr_cap > 0) {
      n.is_sink = false;
      n.parent = kTerminal;
      SetActive(static_cast<int>(i));
      n.dist = 1;
    } else if (n.tr_cap < 0) {
      n.is_sink = true;
      n.parent = kTerminal;
      SetActive(static_cast<int>(i));
      n.dist = 1;
    } else {
      n.parent = kNone;
    }
  }
  int current = kNone;
  for (;;) {
    int i = current;
    if (i != kNone) {
      nodes_[static_cast<std::size_t>(i)].next = kNone;  // clear the "active" mark set below
      if (nodes_[static_cast<std::size_t>(i)].parent == kNone) i = kNone;
    }
    if (i == kNone) {
      i = NextActive();
      if (i == kNone) break;
    }
    // Grow the tree of i.
    int found = kNone;
    Node& ni = nodes_[static_cast<std::size_t>(i)];
    // The two trees grow alike; they differ in the direction of the arc
    // that must have residual capacity (away from the source, towards the
    // sink) and in which arc of a found path is the source → sink one.
    const bool sink_tree = ni.is_sink;
    for (int a = ni.first; a != kNone; a = arcs_[static_cast<std::size_t>(a)].next) {
      if (arcs_[static_cast<std::size_t>(sink_tree ? a ^ 1 : a)].r_cap == 0) continue;
      const int j = arcs_[static_cast<std::size_t>(a)].head;
      Node& nj = nodes_[static_cast<std::size_t>(j)];
      if (nj.parent == kNone) {
        nj.is_sink = sink_tree;
        nj.parent = a ^ 1;
        nj.ts = ni.ts;
        nj.dist = ni.dist + 1;
        SetActive(j);
      } else if (nj.is_sink != sink_tree) {
        found = sink_tree ? a ^ 1 : a;
        break;
      } else if (nj.ts <= ni.ts && nj.dist > ni.dist) {
        nj.parent = a ^ 1;
        nj.ts = ni.ts;
        nj.dist = ni.dist + 1;
      }
    }
    ++time_;
    if (found == kNone) {
      current = kNone;
      continue;
    }
    nodes_[static_cast<std::size_t>(i)].next = i;  // keep i marked active while it is current
    current = i;
    Augment(found);
    // Adopt the orphans.
    while (orphan_head_ < orphans_.size()) {
      const int o = orphans_[orphan_head_++];
      if (orphan_head_ == orphans_.size()) {
        orphans_.clear();
        orphan_head_ = 0;
      }
      if (nodes_[static_cast<std::size_t>(o)].is_sink)
        ProcessOrphan(o, /*in_sink_tree=*/true);
      else
        ProcessOrphan(o, /*in_sink_tree=*/false);
    }
  }
  return flow_;
}

bool MaxFlow::InSinkSet(int i) const {
  const Node& n = nodes_[static_cast<std::size_t>(i)];
  return n.parent != kNone && n.is_sink;
}

}  // namespace v2m
