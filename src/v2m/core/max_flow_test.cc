#include "v2m/core/max_flow.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace v2m {
namespace {

struct Problem {
  int n = 0;
  std::vector<MaxFlow::Cap> source_cap, sink_cap;  // paid in the sink / source set
  struct E {
    int i, j;
    MaxFlow::Cap ij, ji;
  };
  std::vector<E> edges;

  // Cost of a labelling (bit i set = node i in the sink set).
  MaxFlow::Cap Cost(unsigned sink_set) const {
    MaxFlow::Cap c = 0;
    for (int i = 0; i < n; ++i) c += (sink_set >> i & 1u) ? source_cap[i] : sink_cap[i];
    for (const E& e : edges) {
      const bool si = sink_set >> e.i & 1u, sj = sink_set >> e.j & 1u;
      if (!si && sj) c += e.ij;
      if (si && !sj) c += e.ji;
    }
    return c;
  }
};

Problem Random(std::mt19937& rng, int n, int m) {
  Problem p;
  p.n = n;
  std::uniform_int_distribution<int> cap(-20, 40), ecap(0, 30), node(0, n - 1);
  for (int i = 0; i < n; ++i) {
    p.source_cap.push_back(cap(rng));
    p.sink_cap.push_back(cap(rng));
  }
  for (int k = 0; k < m; ++k) {
    const int i = node(rng), j = node(rng);
    if (i != j) p.edges.push_back({i, j, ecap(rng), ecap(rng)});
  }
  return p;
}

TEST(MaxFlow, MatchesBruteForceOnRandomGraphs) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 10;
    const Problem p = Random(rng, n, 3 * n);
    MaxFlow g;
    g.Reset(n);
    for (int i = 0; i < n; ++i) g.AddTerminal(i, p.source_cap[i], p.sink_cap[i]);
    for (const auto& e : p.edges) g.AddEdge(e.i, e.j, e.ij, e.ji);
    const MaxFlow::Cap flow = g.Solve();
    MaxFlow::Cap best = std::numeric_limits<MaxFlow::Cap>::max();
    for (unsigned s = 0; s < (1u << n); ++s) best = std::min(best, p.Cost(s));
    unsigned cut = 0;
    for (int i = 0; i < n; ++i) cut |= g.InSinkSet(i) ? 1u << i : 0u;
    ASSERT_EQ(flow, best) << "trial " << trial;
    ASSERT_EQ(p.Cost(cut), best) << "trial " << trial;  // the reported cut is a minimum cut
  }
}

TEST(MaxFlow, ChainHasItsBottleneck) {
  // source -> 0 -> 1 -> 2 -> sink with capacities 5, 3, 4 and 6: the flow is 3.
  MaxFlow g;
  g.Reset(3);
  g.AddTerminal(0, 5, 0);
  g.AddEdge(0, 1, 3, 0);
  g.AddEdge(1, 2, 4, 0);
  g.AddTerminal(2, 0, 6);
  EXPECT_EQ(g.Solve(), 3);
  EXPECT_FALSE(g.InSinkSet(0));  // the cut is the 0 -> 1 arc
  EXPECT_TRUE(g.InSinkSet(1));
  EXPECT_TRUE(g.InSinkSet(2));
}

TEST(MaxFlow, ReusableAfterReset) {
  MaxFlow g;
  g.Reset(2);
  g.AddTerminal(0, 10, 0);
  g.AddTerminal(1, 0, 10);
  g.AddEdge(0, 1, 7, 0);
  EXPECT_EQ(g.Solve(), 7);
  g.Reset(1);
  g.AddTerminal(0, 4, 9);
  EXPECT_EQ(g.Solve(), 4);
  EXPECT_TRUE(g.InSinkSet(0));
}

TEST(MaxFlow, RejectsNegativeEdges) {
  MaxFlow g;
  g.Reset(2);
  EXPECT_THROW(g.AddEdge(0, 1, -1, 0), std::exception);
  EXPECT_THROW(g.AddEdge(0, 0, 1, 0), std::exception);
}

}  // namespace
}  // namespace v2m
