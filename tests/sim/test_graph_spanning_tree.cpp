// The spanning tree loopsim chooses for a joint graph (graph_spanning_tree.hpp):
// breadth first from the ground, ties by file order, actuated joints first so
// that one is cut only where its whole loop is actuated, joints of more than
// one DOF always cut, and the tree joints of each cut's loop.
#include <gtest/gtest.h>

#include "sim/io/graph_spanning_tree.hpp"

namespace loopsim {
namespace {

GraphEdge pin(int parent, int child, bool actuated = false) { return GraphEdge{parent, child, true, actuated}; }

// A four-bar: 0 ground, 1 crank, 2 coupler, 3 rocker.
std::vector<GraphEdge> four_bar() { return {pin(0, 1, true), pin(1, 2), pin(0, 3), pin(2, 3)}; }

TEST(SpanningTree, BreadthFirstCutsTheJointBetweenTheTwoDeepestBodies) {
  const SpanningTree t = choose_spanning_tree(4, four_bar());
  EXPECT_EQ(t.cuts, std::vector<int>{3});
  EXPECT_EQ(t.depth, (std::vector<int>{0, 1, 2, 1}));
  EXPECT_EQ(t.carrier, (std::vector<int>{-1, 0, 1, 2}));
  for (bool r : t.reversed) EXPECT_FALSE(r);
}

// A chain of four passive pins 0-1-2-3-4 closed by 0-4: breadth first cuts the
// joint farthest round from the ground (between bodies 2 and 3), so both
// halves of the loop stay two joints long; depth-first would cut 0-4.
TEST(SpanningTree, ChainsStayShortest) {
  const std::vector<GraphEdge> e = {pin(0, 1), pin(1, 2), pin(2, 3), pin(3, 4), pin(0, 4)};
  const SpanningTree t = choose_spanning_tree(5, e);
  EXPECT_EQ(t.cuts, std::vector<int>{2});
  EXPECT_EQ(t.depth, (std::vector<int>{0, 1, 2, 2, 1}));
  EXPECT_TRUE(t.reversed[3]) << "body 3 hangs from body 4 through the joint that names it the parent";
  EXPECT_EQ(tree_loop(t, e, 2), (std::vector<int>{1, 0, 4, 3})) << "from body 2 round to body 3";
}

// Two joints reach body 3 at the same depth: the earlier in the file carries it.
TEST(SpanningTree, TiesGoToTheFileOrder) {
  std::vector<GraphEdge> e = four_bar();
  std::swap(e[1], e[3]);  // 2-3 before 1-2: the coupler now hangs from the rocker
  const SpanningTree t = choose_spanning_tree(4, e);
  EXPECT_EQ(t.cuts, std::vector<int>{3});
  EXPECT_EQ(t.carrier[2], 1);
  EXPECT_TRUE(t.reversed[1]) << "joint 1 names the coupler as its parent";
}

// An actuated rocker pin: breadth first would cut it (as in the plain
// four-bar); it is kept and the coupler pin is cut instead.
TEST(SpanningTree, AnActuatedJointIsKeptWhereAPassiveOneCanBeCut) {
  std::vector<GraphEdge> e = four_bar();
  e[3].actuated = true;
  const SpanningTree t = choose_spanning_tree(4, e);
  EXPECT_EQ(t.cuts, std::vector<int>{1});
  EXPECT_TRUE(t.in_tree[3]);
  EXPECT_TRUE(t.in_tree[0]);
  // every joint actuated: one must go, and it is the breadth-first one
  for (GraphEdge& g : e) g.actuated = true;
  EXPECT_EQ(choose_spanning_tree(4, e).cuts, std::vector<int>{3});
}

// A Delta-like pair of loops: two arms from the ground, a platform on a
// third pin, each arm tied to the platform by a ball (not 1 DOF): both balls
// are cuts, whatever their place in the file.
TEST(SpanningTree, JointsOfMoreThanOneDofAreAlwaysCut) {
  std::vector<GraphEdge> e = {GraphEdge{1, 3, false, false}, pin(0, 1, true), pin(0, 2, true),
                              GraphEdge{2, 3, false, false}, pin(0, 3)};
  const SpanningTree t = choose_spanning_tree(4, e);
  EXPECT_EQ(t.cuts, (std::vector<int>{0, 3}));
  EXPECT_EQ(tree_loop(t, e, 0), (std::vector<int>{1, 4}));
  EXPECT_EQ(tree_loop(t, e, 3), (std::vector<int>{2, 4}));
  e.pop_back();  // no pin holds the platform: only the balls reach it
  EXPECT_EQ(choose_spanning_tree(4, e).depth[3], -1);
}

TEST(SpanningTree, TheChoiceDependsOnTheJointsOnly) {
  const SpanningTree a = choose_spanning_tree(4, four_bar()), b = choose_spanning_tree(4, four_bar());
  EXPECT_EQ(a.cuts, b.cuts);
  EXPECT_EQ(a.carrier, b.carrier);
  EXPECT_EQ(a.reversed, b.reversed);
}

}  // namespace
}  // namespace loopsim
