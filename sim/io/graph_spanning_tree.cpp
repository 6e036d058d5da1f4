#include "sim/io/graph_spanning_tree.hpp"

#include <algorithm>
#include <queue>
#include <tuple>

namespace loopsim {

SpanningTree choose_spanning_tree(int bodies, const std::vector<GraphEdge>& edges) {
  SpanningTree t;
  t.carrier.assign(static_cast<size_t>(bodies), -1);
  t.depth.assign(static_cast<size_t>(bodies), -1);
  t.reversed.assign(edges.size(), false);
  t.in_tree.assign(edges.size(), false);
  std::vector<std::vector<int>> incident(static_cast<size_t>(bodies));
  for (size_t e = 0; e < edges.size(); ++e)
    if (edges[e].carries) {
      incident[static_cast<size_t>(edges[e].parent)].push_back(static_cast<int>(e));
      incident[static_cast<size_t>(edges[e].child)].push_back(static_cast<int>(e));
    }
  // (passive, depth of the body it would carry, joint): the smallest is taken first
  using Key = std::tuple<int, int, int>;
  std::priority_queue<Key, std::vector<Key>, std::greater<Key>> frontier;
  const auto reach = [&](int body, int depth) {
    t.depth[static_cast<size_t>(body)] = depth;
    for (int e : incident[static_cast<size_t>(body)]) {
      const GraphEdge& g = edges[static_cast<size_t>(e)];
      const int other = g.parent == body ? g.child : g.parent;
      if (t.depth[static_cast<size_t>(other)] < 0) frontier.emplace(g.actuated ? 0 : 1, depth + 1, e);
    }
  };
  if (bodies > 0) reach(0, 0);
  while (!frontier.empty()) {
    const auto [passive, depth, e] = frontier.top();
    frontier.pop();
    const GraphEdge& g = edges[static_cast<size_t>(e)];
    const bool parent_reached = t.depth[static_cast<size_t>(g.parent)] >= 0;
    const bool child_reached = t.depth[static_cast<size_t>(g.child)] >= 0;
    if (parent_reached && child_reached) continue;
    const int body = parent_reached ? g.child : g.parent;
    t.in_tree[static_cast<size_t>(e)] = true;
    t.reversed[static_cast<size_t>(e)] = !parent_reached;
    t.carrier[static_cast<size_t>(body)] = e;
    reach(body, depth);
  }
  for (size_t e = 0; e < edges.size(); ++e)
    if (!t.in_tree[e]) t.cuts.push_back(static_cast<int>(e));
  return t;
}

std::vector<int> tree_loop(const SpanningTree& t, const std::vector<GraphEdge>& edges, int cut) {
  const auto up = [&](int body) {
    const int e = t.carrier[static_cast<size_t>(body)];
    const GraphEdge& g = edges[static_cast<size_t>(e)];
    return t.reversed[static_cast<size_t>(e)] ? g.child : g.parent;
  };
  int a = edges[static_cast<size_t>(cut)].parent, b = edges[static_cast<size_t>(cut)].child;
  std::vector<int> from_a, from_b;
  while (t.depth[static_cast<size_t>(a)] > t.depth[static_cast<size_t>(b)]) {
    from_a.push_back(t.carrier[static_cast<size_t>(a)]);
    a = up(a);
  }
  while (t.depth[static_cast<size_t>(b)] > t.depth[static_cast<size_t>(a)]) {
    from_b.push_back(t.carrier[static_cast<size_t>(b)]);
    b = up(b);
  }
  while (a != b) {
    from_a.push_back(t.carrier[static_cast<size_t>(a)]);
    from_b.push_back(t.carrier[static_cast<size_t>(b)]);
    a = up(a);
    b = up(b);
  }
  from_a.insert(from_a.end(), from_b.rbegin(), from_b.rend());
  return from_a;
}

}  // namespace loopsim
