// The client's draw set (cut_draw.hpp) on a hand-made tree: a parent stays
// drawn until all the nodes that replace it are held, held descendants stand
// in for a coarser cut node after zooming out, no region is ever drawn twice,
// the nodes still wanted are the ones the picture waits for, and the node
// cache evicts replaced nodes (never the cut or what is drawn) to stay
// within its budget, refusing a node rather than going over.
#include <dp/net/cut_draw.hpp>
#include <dp/net/node_cache.hpp>

#include <gtest/gtest.h>

#include <algorithm>

namespace dp::net {
namespace {

// 0: the root; 1, 2 its children; 3, 4 under 1 and 5, 6 under 2. Boxes side
// by side along x, normals towards -y. face_away: node 6 faces +y.
std::vector<ChunkInfo> tree(bool face_away = false) {
  std::vector<ChunkInfo> n(7);
  const float x0[7] = {0, 0, 2, 0, 1, 2, 3}, x1[7] = {4, 2, 4, 1, 2, 3, 4};
  for (std::uint32_t i = 0; i < 7; ++i) {
    n[i].chunk_id = i;
    n[i].dp_count = 1;
    n[i].level = std::uint16_t(i == 0 ? 0 : i < 3 ? 1 : 2);
    n[i].parent = i == 0 ? k_no_parent : 0;
    n[i].bounds_min = {x0[i], 0.0f, 0.0f};
    n[i].bounds_max = {x1[i], 0.1f, 1.0f};
    n[i].cone_axis = {0.0f, -1.0f, 0.0f};
    n[i].cone_cos = 0.5f;
  }
  n[3].parent = n[4].parent = 1;
  n[5].parent = n[6].parent = 2;
  n[0].first_child = 1, n[0].child_count = 2;
  n[1].first_child = 3, n[1].child_count = 2;
  n[2].first_child = 5, n[2].child_count = 2;
  if (face_away) n[6].cone_axis = {0.0f, 1.0f, 0.0f};
  EXPECT_TRUE(check_hierarchy(n, 3).ok());
  return n;
}

Camera front() {
  Camera c;
  c.eye = {2.0, -20.0, 0.5};
  c.target = {2.0, 0.0, 0.5};
  c.up = {0.0, 0.0, 1.0};
  c.fov_y_degrees = 40.0;
  c.z_near = 0.1;
  c.z_far = 100.0;
  return c;
}

std::vector<bool> held_of(std::initializer_list<std::uint32_t> ids) {
  std::vector<bool> h(7, false);
  for (std::uint32_t i : ids) h[i] = true;
  return h;
}

std::vector<std::uint32_t> sorted(std::vector<std::uint32_t> v) {
  std::sort(v.begin(), v.end());
  return v;
}

// Refined 0 and 1: the cut is 3, 4 (fine, left) and 2 (coarser, right).
const Selection k_mixed{{3, 4, 2}, {0, 1, 2, 3, 4}, 0.0, 3, 0, false};
// Far away: the root alone.
const Selection k_root{{0}, {0}, 0.0, 1, 0, false};

TEST(CutDraw, AParentStaysUntilAllItsReplacementsAreHeld) {
  const auto n = tree();
  const Camera c = front();
  DrawSet d = draw_set(n, k_mixed, held_of({}), c);
  EXPECT_TRUE(d.nodes.empty());
  EXPECT_FALSE(d.whole);
  d = draw_set(n, k_mixed, held_of({0}), c);
  EXPECT_EQ(d.nodes, (std::vector<std::uint32_t>{0}));
  EXPECT_TRUE(d.whole);
  EXPECT_FALSE(d.final);
  EXPECT_EQ(d.stand_ins, 1u);
  // 3 alone cannot replace 1; 1 and 2 not both drawable: the root stays.
  EXPECT_EQ(draw_set(n, k_mixed, held_of({0, 3}), c).nodes, (std::vector<std::uint32_t>{0}));
  EXPECT_EQ(draw_set(n, k_mixed, held_of({0, 1, 3}), c).nodes, (std::vector<std::uint32_t>{0}));
  // 1 and 2 held: they replace the root; 1 stays until 4 arrives too.
  d = draw_set(n, k_mixed, held_of({0, 1, 2, 3}), c);
  EXPECT_EQ(sorted(d.nodes), (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(d.stand_ins, 1u);
  d = draw_set(n, k_mixed, held_of({0, 1, 2, 3, 4}), c);
  EXPECT_EQ(sorted(d.nodes), (std::vector<std::uint32_t>{2, 3, 4}));
  EXPECT_TRUE(d.whole && d.final);
  EXPECT_EQ(d.stand_ins, 0u);
}

TEST(CutDraw, HeldDescendantsStandInAfterZoomingOut) {
  const auto n = tree();
  const Camera c = front();
  DrawSet d = draw_set(n, k_root, held_of({3, 4, 5, 6}), c);
  EXPECT_EQ(sorted(d.nodes), (std::vector<std::uint32_t>{3, 4, 5, 6}));
  EXPECT_TRUE(d.whole);
  EXPECT_FALSE(d.final);
  EXPECT_EQ(draw_set(n, k_root, held_of({1, 5, 6}), c).nodes.size(), 3u);
  // A missing visible leaf: no partial cover (it would leave a hole and mix levels).
  d = draw_set(n, k_root, held_of({3, 4, 5}), c);
  EXPECT_TRUE(d.nodes.empty());
  EXPECT_FALSE(d.whole);
  // ... even when that leaf faces away: the back of an open surface shows
  // through its openings (lod_select.hpp), so it is needed too.
  const auto away = tree(true);
  d = draw_set(away, k_root, held_of({3, 4, 5}), c);
  EXPECT_TRUE(d.nodes.empty());
  EXPECT_FALSE(d.whole);
  // Once the root arrives it is drawn alone.
  d = draw_set(n, k_root, held_of({0, 3, 4, 5, 6}), c);
  EXPECT_EQ(d.nodes, (std::vector<std::uint32_t>{0}));
  EXPECT_TRUE(d.final);
}

TEST(CutDraw, NoRegionIsEverDrawnTwiceAndAWholeDrawCoversEveryLeaf) {
  const auto n = tree();
  const Camera c = front();
  const Selection fine{{3, 4, 5, 6}, {0, 1, 2, 3, 4, 5, 6}, 0.0, 4, 0, false};
  for (const Selection* s : {&k_mixed, &k_root, &fine})
    for (unsigned mask = 0; mask < 128; ++mask) {
      std::vector<bool> held(7);
      for (int i = 0; i < 7; ++i) held[i] = (mask >> i) & 1;
      const DrawSet d = draw_set(n, *s, held, c);
      for (std::uint32_t i : d.nodes) EXPECT_TRUE(held[i]) << mask;
      for (std::uint32_t leaf = 3; leaf < 7; ++leaf) {
        int on_path = 0;
        for (std::uint32_t i = leaf; i != k_no_parent; i = n[i].parent)
          on_path += int(std::count(d.nodes.begin(), d.nodes.end(), i));
        EXPECT_LE(on_path, 1) << "leaf " << leaf << " drawn twice, held mask " << mask;
        if (d.whole) {
          EXPECT_EQ(on_path, 1) << "leaf " << leaf << " a hole in a whole draw, mask " << mask;
        }
      }
      // A node drawn once stays drawn (or is replaced) when one more node arrives.
      for (int extra = 0; extra < 7; ++extra) {
        if (held[extra]) continue;
        std::vector<bool> more = held;
        more[extra] = true;
        if (d.whole) {
          EXPECT_TRUE(draw_set(n, *s, more, c).whole) << mask << " + " << extra;
        }
      }
    }
}

TEST(CutDraw, WantedAreTheNodesThePictureWaitsFor) {
  const auto n = tree();
  EXPECT_EQ(nodes_wanted(n, k_mixed, held_of({})), (std::vector<std::uint32_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(nodes_wanted(n, k_mixed, held_of({0, 3})), (std::vector<std::uint32_t>{1, 2, 4}));
  // 1's replacements are held: 1 is not wanted; the root still is (2 is missing).
  EXPECT_EQ(nodes_wanted(n, k_mixed, held_of({3, 4})), (std::vector<std::uint32_t>{0, 2}));
  EXPECT_TRUE(nodes_wanted(n, k_mixed, held_of({2, 3, 4})).empty());
  EXPECT_EQ(nodes_wanted(n, k_root, held_of({3, 4, 5, 6})), (std::vector<std::uint32_t>{0}));
}

// Hands `node` to the cache as a client does: room first, then hold it.
bool arrive(NodeCache& cache, std::uint32_t node, const std::vector<ChunkInfo>& n, const Selection& s,
            std::uint64_t frame) {
  const DrawSet before = draw_set(n, s, cache.held(), front());
  cache.mark_drawn(before, frame);
  if (!cache.make_room(node, s, before)) return false;
  cache.hold(node);
  EXPECT_LE(cache.bytes_held(), cache.budget());
  return true;
}

TEST(NodeCache, EvictsReplacedNodesAndNeverExceedsTheBudget) {
  const auto n = tree();
  EXPECT_EQ(NodeCache(n, 0).node_bytes(0), 72u); // one DP of 72 bytes a node
  NodeCache cache(n, 4 * 72);
  std::uint64_t frame = 0;
  for (std::uint32_t node : {0u, 1u, 2u, 3u}) ASSERT_TRUE(arrive(cache, node, n, k_mixed, ++frame)) << node;
  EXPECT_EQ(cache.evictions(), 0u);
  // Full: 4 needs room, and the root (replaced by 1 and 2) is what goes.
  ASSERT_TRUE(arrive(cache, 4, n, k_mixed, ++frame));
  EXPECT_EQ(cache.evictions(), 1u);
  EXPECT_FALSE(cache.held()[0]);
  EXPECT_TRUE(draw_set(n, k_mixed, cache.held(), front()).final);
  EXPECT_EQ(cache.max_bytes_held(), 4u * 72);
}

TEST(NodeCache, RefusesRatherThanEvictTheCutOrWhatIsDrawn) {
  const auto n = tree();
  NodeCache cache(n, 3 * 72);
  for (std::uint32_t node : {0u, 1u, 2u}) ASSERT_TRUE(arrive(cache, node, n, k_mixed, 1));
  ASSERT_TRUE(arrive(cache, 3, n, k_mixed, 2)); // evicts the replaced root
  // 1 stands in for 3 and 4, 2 and 3 are the cut: no room for 4, nothing evicted.
  EXPECT_FALSE(arrive(cache, 4, n, k_mixed, 3));
  EXPECT_EQ(cache.bytes_held(), 3u * 72);
  EXPECT_TRUE(cache.held()[1] && cache.held()[2] && cache.held()[3]);
  EXPECT_TRUE(draw_set(n, k_mixed, cache.held(), front()).whole) << "no hole opened";
  // Larger than the whole budget: refused at once.
  std::vector<ChunkInfo> big = n;
  big[4].dp_count = 4;
  NodeCache small(big, 3 * 72);
  EXPECT_FALSE(small.make_room(4, k_mixed, DrawSet{}).has_value());
}

TEST(NodeCache, AnArrivingAncestorReplacesTheDescendantsStandingIn) {
  const auto n = tree();
  NodeCache cache(n, 4 * 72);
  for (std::uint32_t node : {3u, 4u, 5u, 6u}) cache.hold(node);
  // Zoomed out to the root: the four leaves stand in for it and fill the budget.
  ASSERT_TRUE(draw_set(n, k_root, cache.held(), front()).whole);
  ASSERT_TRUE(arrive(cache, 0, n, k_root, 1));
  EXPECT_EQ(cache.evictions(), 1u);
  const DrawSet d = draw_set(n, k_root, cache.held(), front());
  EXPECT_EQ(d.nodes, (std::vector<std::uint32_t>{0}));
  EXPECT_TRUE(d.final);
}

} // namespace
} // namespace dp::net
