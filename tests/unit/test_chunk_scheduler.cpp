// The per-session chunk order: the selection's fetch order (coarse to fine,
// then nearest first among equal errors), culled ones only when prefetching,
// nothing handed out twice unless the client dropped it.
#include "chunk_scheduler.hpp"

#include <gtest/gtest.h>

#include <set>

namespace dp::server {
namespace {

// A row of unit boxes along x, normals facing -y (towards a camera at -y).
std::vector<ChunkInfo> row_of_chunks(int n) {
  std::vector<ChunkInfo> chunks(n);
  for (int i = 0; i < n; ++i) {
    chunks[i].chunk_id = std::uint32_t(i);
    chunks[i].bounds_min = {float(3 * i), 0.0f, 0.0f};
    chunks[i].bounds_max = {float(3 * i + 1), 0.1f, 1.0f};
    chunks[i].cone_axis = {0.0f, -1.0f, 0.0f};
    chunks[i].cone_cos = 0.9f;
  }
  return chunks;
}

protocol::View looking_at(glm::dvec3 eye, glm::dvec3 target, std::uint32_t flags = 0) {
  protocol::View v;
  v.flags = flags;
  v.camera.eye = eye;
  v.camera.target = target;
  v.camera.up = {0.0, 0.0, 1.0};
  v.camera.fov_y_degrees = 30.0;
  v.camera.aspect = 1.0;
  v.camera.z_near = 0.1;
  v.camera.z_far = 100.0;
  v.viewport_width = v.viewport_height = 500;
  return v;
}

std::vector<std::uint32_t> drain(ChunkScheduler& s) {
  std::vector<std::uint32_t> out;
  while (std::optional<std::uint32_t> c = s.next()) out.push_back(*c);
  return out;
}

TEST(ChunkScheduler, NothingBeforeAView) {
  const auto chunks = row_of_chunks(4);
  ChunkScheduler s(chunks);
  EXPECT_FALSE(s.next().has_value());
}

TEST(ChunkScheduler, FrustumCullsAndNearestFirst) {
  const auto chunks = row_of_chunks(10);
  ChunkScheduler s(chunks);
  // Close to chunk 0, looking along the row's start: far chunks are smaller on screen.
  s.set_view(looking_at({0.5, -4.0, 0.5}, {0.5, 0.0, 0.5}));
  const std::vector<std::uint32_t> order = drain(s);
  ASSERT_FALSE(order.empty());
  EXPECT_EQ(order.front(), 0u);
  EXPECT_LT(order.size(), chunks.size()); // the far end is outside a 30 degree frustum
  for (std::size_t i = 1; i < order.size(); ++i) EXPECT_LT(order[i - 1], order[i]);
  EXPECT_EQ(s.needed_remaining(), 0u);
}

TEST(ChunkScheduler, FacingAwayIsSentToo) {
  const auto chunks = row_of_chunks(3);
  ChunkScheduler s(chunks);
  // From behind (+y), every chunk's normals face away; the back of an open
  // surface shows (lod_select.hpp), so the chunks in the frustum are needed.
  s.set_view(looking_at({4.0, 30.0, 0.5}, {4.0, 0.0, 0.5}));
  EXPECT_EQ(s.needed_remaining(), 3u);
  EXPECT_EQ(drain(s).size(), 3u);
  EXPECT_TRUE(s.all_handed_out());
}

TEST(ChunkScheduler, NeverTwiceAndHeldNever) {
  const auto chunks = row_of_chunks(8);
  ChunkScheduler s(chunks);
  const std::uint32_t held[] = {2, 5, 99}; // an id outside the table is ignored
  s.mark_held(held);
  std::set<std::uint32_t> seen;
  for (int round = 0; round < 3; ++round) {
    s.set_view(looking_at({10.0, -30.0, 0.5}, {10.0, 0.0, 0.5}, protocol::k_view_prefetch));
    for (int k = 0; k < 2; ++k) {
      if (std::optional<std::uint32_t> c = s.next()) {
        EXPECT_TRUE(seen.insert(*c).second) << *c;
      }
    }
  }
  for (std::uint32_t c : drain(s)) EXPECT_TRUE(seen.insert(c).second) << c;
  EXPECT_EQ(seen.size(), 6u);
  EXPECT_FALSE(seen.count(2) || seen.count(5));
  EXPECT_TRUE(s.all_handed_out());
}

TEST(ChunkScheduler, NewViewReordersAndCancelDrops) {
  const auto chunks = row_of_chunks(6);
  ChunkScheduler s(chunks);
  s.set_view(looking_at({0.5, -5.0, 0.5}, {0.5, 0.0, 0.5}, protocol::k_view_prefetch));
  EXPECT_EQ(*s.next(), 0u);
  // Now near the other end: chunk 5 first.
  s.set_view(looking_at({15.5, -5.0, 0.5}, {15.5, 0.0, 0.5}, protocol::k_view_prefetch));
  EXPECT_EQ(*s.next(), 5u);
  const std::uint32_t drop[] = {4};
  s.cancel(drop);
  const std::vector<std::uint32_t> rest = drain(s);
  EXPECT_EQ(std::count(rest.begin(), rest.end(), 4u), 0);
  EXPECT_EQ(rest.size(), 3u);
  // A later view queues the cancelled chunk again; cancelling everything empties the queue.
  s.set_view(looking_at({12.5, -5.0, 0.5}, {12.5, 0.0, 0.5}));
  EXPECT_EQ(s.needed_remaining(), 1u);
  s.cancel({});
  EXPECT_EQ(s.needed_remaining(), 0u);
  EXPECT_FALSE(s.next().has_value());
}

// A root (error 1) over two children (error 0.01) side by side along x, all
// facing -y: far away the root is enough, close up the children replace it.
std::vector<ChunkInfo> two_level_tree() {
  std::vector<ChunkInfo> n(3);
  for (std::uint32_t i = 0; i < 3; ++i) {
    n[i].chunk_id = i;
    n[i].dp_count = 10;
    n[i].payload_bytes = 100;
    n[i].cone_axis = {0.0f, -1.0f, 0.0f};
    n[i].cone_cos = 0.9f;
  }
  n[0].bounds_min = {0.0f, 0.0f, 0.0f};
  n[0].bounds_max = {4.0f, 0.1f, 1.0f};
  n[0].geometric_error = 1.0f;
  n[0].first_child = 1;
  n[0].child_count = 2;
  for (std::uint32_t i : {1u, 2u}) {
    n[i].level = 1;
    n[i].parent = 0;
    n[i].geometric_error = 0.01f;
    n[i].bounds_min = {2.0f * float(i - 1), 0.0f, 0.0f};
    n[i].bounds_max = {2.0f * float(i), 0.1f, 1.0f};
  }
  EXPECT_TRUE(check_hierarchy(n, 2).ok());
  return n;
}

TEST(ChunkScheduler, FarViewSendsOnlyTheRoot) {
  const auto nodes = two_level_tree();
  ChunkScheduler s(nodes);
  // 1 unit of error at 10,000 units and 500 px, 30 degrees: well under a pixel.
  protocol::View far = looking_at({2.0, -10000.0, 0.5}, {2.0, 0.0, 0.5});
  far.camera.z_far = 20000.0;
  s.set_view(far);
  EXPECT_EQ(s.needed_remaining(), 1u);
  EXPECT_EQ(drain(s), (std::vector<std::uint32_t>{0}));
  EXPECT_FALSE(s.all_handed_out());
  // Prefetch sends the rest after it.
  far.flags = protocol::k_view_prefetch;
  s.set_view(far);
  EXPECT_EQ(s.needed_remaining(), 0u);
  EXPECT_EQ(drain(s).size(), 2u);
  EXPECT_TRUE(s.all_handed_out());
}

TEST(ChunkScheduler, CloseViewSendsCoarseToFineAndNothingElse) {
  const auto nodes = two_level_tree();
  ChunkScheduler s(nodes);
  // Close enough to refine the root, both children in view: the root first, then its children.
  const protocol::View v = looking_at({2.0, -6.0, 0.5}, {2.0, 0.0, 0.5});
  s.set_view(v);
  const std::vector<std::uint32_t> fetch = s.selection().fetch;
  EXPECT_EQ(fetch, (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(s.needed_remaining(), 3u);
  EXPECT_EQ(drain(s), fetch);
  EXPECT_EQ(s.needed_remaining(), 0u);
  // A larger error budget keeps the root only: nothing more to send.
  protocol::View coarse = v;
  coarse.error_budget_pixels = 1e6f;
  s.set_view(coarse);
  EXPECT_EQ(s.selection().cut, (std::vector<std::uint32_t>{0}));
  EXPECT_EQ(s.needed_remaining(), 0u);
}

TEST(ChunkScheduler, DroppedNodesAreQueuedAgainByTheNextView) {
  const auto nodes = two_level_tree();
  ChunkScheduler s(nodes);
  const protocol::View v = looking_at({2.0, -6.0, 0.5}, {2.0, 0.0, 0.5});
  s.set_view(v);
  EXPECT_EQ(drain(s).size(), 3u);
  EXPECT_TRUE(s.all_handed_out());
  const std::uint32_t dropped[] = {2, 0, 77}; // 77: outside the table, ignored
  s.forget(dropped);
  EXPECT_FALSE(s.all_handed_out());
  EXPECT_FALSE(s.next().has_value()) << "not before a View asks again";
  s.set_view(v);
  EXPECT_EQ(s.needed_remaining(), 2u);
  EXPECT_EQ(drain(s), (std::vector<std::uint32_t>{0, 2}));
  EXPECT_EQ(s.handed_out(), 5u);
}

} // namespace
} // namespace dp::server
