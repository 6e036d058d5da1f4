// The spanning tree that loopsim chooses for a mechanism written as a joint
// graph (docs/scene-format.md, "Joint graph"): bodies 0..B (0 the ground) and
// joints, each joining two bodies. The tree grows from the ground one joint
// at a time; the next joint is, of those that join a reached body to an
// unreached one and can carry a body (1 DOF),
//   1. an actuated one if there is any (the actuated joints stay coordinates),
//   2. then the one whose new body is nearest the ground in joints (breadth
//      first: the chains stay shortest),
//   3. then the first in the file.
// Every other joint is a cut. Rule 1 makes the tree hold as many actuated
// joints as any spanning tree can (Prim's rule for a maximum-weight tree,
// weight 1 for an actuated joint), so an actuated joint is cut only where
// every other joint of its loop is actuated too.
#pragma once

#include <vector>

namespace loopsim {

struct GraphEdge {
  int parent = 0, child = 0;  // the bodies it joins, as the file names them
  bool carries = true;        // 1 DOF: may be a tree joint
  bool actuated = false;
};

struct SpanningTree {
  std::vector<int> carrier;     // per body, the joint that carries it (-1: the ground or not reached)
  std::vector<int> depth;       // per body, joints from the ground (-1: not reached)
  std::vector<bool> reversed;   // per joint, a tree joint that carries its file parent from its file child
  std::vector<bool> in_tree;    // per joint
  std::vector<int> cuts;        // the joints not in the tree, in file order
};

// Needs every edge's bodies in [0, bodies) and parent != child.
SpanningTree choose_spanning_tree(int bodies, const std::vector<GraphEdge>& edges);

// The tree joints of cut `cut`'s loop: from the cut's parent body up to the
// bodies' deepest common ancestor, then down to its child body.
std::vector<int> tree_loop(const SpanningTree& t, const std::vector<GraphEdge>& edges, int cut);

}  // namespace loopsim
