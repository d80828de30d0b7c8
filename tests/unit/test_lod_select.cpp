// The selection of a hierarchy's cut (lod_select.hpp): a far camera draws
// the root level only; a close-up draws fine nodes in view and nothing behind
// the camera; nodes facing away stay in the cut unrefined, after their siblings (the
// back of an open surface shows through its openings); every root-to-leaf
// path crosses the cut once unless outside the frustum; the budget holds; coarse comes before fine in the fetch order.
#include <dp/hierarchy.hpp>
#include <dp/lod_select.hpp>
#include <dp/model_builder.hpp>
#include <dp/model_io.hpp>
#include <dp/store_builder.hpp>

#include <glm/geometric.hpp>

#include <gtest/gtest.h>

#include <algorithm>

namespace dp {
namespace {

const std::vector<ChunkInfo>& teapot_nodes() {
  static const std::vector<ChunkInfo> nodes = [] {
    BuildOptions options;
    options.sampling.grid = 48;
    options.hierarchy = true;
    options.hierarchy_params.target_node_dps = 256;
    options.hierarchy_params.max_node_dps = 512;
    Result<BuiltStore> b = build_store(builtin_model("teapot").value(), options);
    EXPECT_TRUE(b.ok());
    return b.value().contents.chunks;
  }();
  return nodes;
}

std::uint32_t levels(std::span<const ChunkInfo> nodes) { return nodes.empty() ? 0 : nodes.back().level + 1u; }

glm::dvec3 lo(std::span<const ChunkInfo> n) {
  glm::dvec3 m(1e300);
  for (const ChunkInfo& c : n) m = glm::min(m, glm::dvec3(c.bounds_min));
  return m;
}
glm::dvec3 hi(std::span<const ChunkInfo> n) {
  glm::dvec3 m(-1e300);
  for (const ChunkInfo& c : n) m = glm::max(m, glm::dvec3(c.bounds_max));
  return m;
}

Camera view(const char* name, double distance_fraction = 1.0) {
  const auto& n = teapot_nodes();
  Camera c;
  EXPECT_TRUE(camera_for_view(name, lo(n), hi(n), 4.0 / 3.0, c));
  c.eye = c.target + distance_fraction * (c.eye - c.target);
  fit_depth_range(c, lo(n), hi(n));
  return c;
}

bool culled(const ChunkInfo& c, const Camera& camera) {
  return box_outside_frustum(make_frustum(camera), glm::dvec3(c.bounds_min), glm::dvec3(c.bounds_max));
}

bool faces_away(const ChunkInfo& c, const Camera& camera) {
  return cone_faces_away(glm::dvec3(c.bounds_min), glm::dvec3(c.bounds_max), glm::dvec3(c.cone_axis), c.cone_cos,
                         camera.eye);
}

// On every root-to-leaf path: exactly one cut node, or none and a culled node.
void expect_cover(const Selection& s, const Camera& camera) {
  const auto& n = teapot_nodes();
  std::vector<bool> in_cut(n.size(), false);
  for (std::uint32_t i : s.cut) in_cut[i] = true;
  for (std::uint32_t leaf = 0; leaf < n.size(); ++leaf) {
    if (n[leaf].child_count != 0) continue;
    int on_path = 0;
    bool any_culled = false;
    for (std::uint32_t i = leaf;; i = n[i].parent) {
      on_path += in_cut[i];
      any_culled |= culled(n[i], camera);
      if (n[i].parent == k_no_parent) break;
    }
    if (on_path == 0) {
      EXPECT_TRUE(any_culled) << "leaf " << leaf << " is neither drawn nor culled";
    }
    EXPECT_LE(on_path, 1) << "leaf " << leaf << " drawn twice";
  }
}

TEST(LodSelect, FarCameraSelectsTheRootLevelOnly) {
  const auto& n = teapot_nodes();
  ASSERT_GE(levels(n), 3u);
  const Camera far = view("three-quarter", 200.0);
  const Selection s = select_nodes(n, far, 600, {});
  ASSERT_FALSE(s.cut.empty());
  for (std::uint32_t i : s.cut) EXPECT_EQ(n[i].level, 0) << i;
  EXPECT_EQ(s.fetch, s.cut);
  EXPECT_LE(s.worst_error_pixels, 1.0);
  expect_cover(s, far);
}

TEST(LodSelect, CloseUpSelectsFineNodesInViewAndNothingBehind) {
  const auto& n = teapot_nodes();
  const Camera close = view("front", 0.2);
  const Selection s = select_nodes(n, close, 600, {});
  const glm::dvec3 forward = glm::normalize(close.target - close.eye);
  bool finest = false;
  for (std::uint32_t i : s.cut) {
    finest |= n[i].level + 1u == levels(n);
    EXPECT_FALSE(culled(n[i], close)) << i;
    // Some of the box lies in front of the eye.
    const glm::dvec3 a(n[i].bounds_min), b(n[i].bounds_max);
    double front = -1e300;
    for (int k = 0; k < 8; ++k) {
      const glm::dvec3 corner(k & 1 ? b.x : a.x, k & 2 ? b.y : a.y, k & 4 ? b.z : a.z);
      front = std::max(front, glm::dot(corner - close.eye, forward));
    }
    EXPECT_GT(front, 0.0) << i;
  }
  EXPECT_TRUE(finest) << "a close-up reaches the finest level";
  // Fewer nodes than the finest level holds: the part out of view is left out.
  const LevelRange leaves = level_range(n, levels(n) - 1);
  std::size_t leaves_in_cut = 0;
  for (std::uint32_t i : s.cut) leaves_in_cut += n[i].level + 1u == levels(n);
  EXPECT_LT(leaves_in_cut, leaves.end - leaves.first);
  expect_cover(s, close);
}

TEST(LodSelect, NodesFacingAwayStayInTheCutUnrefinedAfterTheirSiblings) {
  const auto& n = teapot_nodes();
  for (const char* name : {"front", "three-quarter", "left"}) {
    const Camera c = view(name, 0.5);
    const Selection s = select_nodes(n, c, 600, {});
    std::vector<int> at(n.size(), -1);
    for (std::size_t k = 0; k < s.fetch.size(); ++k) at[s.fetch[k]] = int(k);
    int away = 0;
    for (std::uint32_t i : s.fetch) {
      if (!faces_away(n[i], c) || n[i].parent == k_no_parent) continue;
      // Never below a node that faces away: such a node is not refined.
      const ChunkInfo& p = n[n[i].parent];
      EXPECT_FALSE(faces_away(p, c)) << name << " node " << i;
      // Right after its siblings that face the eye: together, within the
      // parent's child count.
      int first = at[i];
      for (std::uint32_t k = p.first_child; k < p.first_child + p.child_count; ++k)
        if (at[k] >= 0) {
          if (!faces_away(n[k], c)) {
            EXPECT_LT(at[k], at[i]) << name << " node " << i;
          }
          first = std::min(first, at[k]);
        }
      EXPECT_LT(at[i] - first, int(p.child_count)) << name << " node " << i;
    }
    for (std::uint32_t i : s.cut) away += faces_away(n[i], c);
    EXPECT_GT(away, 0) << name << ": a view of a whole teapot has nodes on its far side";
  }
}

TEST(LodSelect, CutCoversEveryRegionFromEveryView) {
  const auto& n = teapot_nodes();
  for (const char* name : {"front", "back", "top", "three-quarter"})
    for (double d : {0.3, 1.0, 4.0})
      for (double sse : {0.5, 1.0, 4.0}) {
        const Camera c = view(name, d);
        SelectionParams p;
        p.sse_pixels = sse;
        const Selection s = select_nodes(n, c, 1080, p);
        expect_cover(s, c);
        // A node left unrefined is within the threshold (leaves cannot be refined).
        for (std::uint32_t i : s.cut)
          if (n[i].child_count > 0 && !s.budget_limited) {
            EXPECT_LE(projected_error_pixels(n[i], c, 1080), sse) << name << " " << d << " node " << i;
          }
        // Parents come before their children in the fetch order.
        std::vector<int> at(n.size(), -1);
        for (std::size_t k = 0; k < s.fetch.size(); ++k) at[s.fetch[k]] = int(k);
        for (std::uint32_t i : s.fetch)
          if (n[i].parent != k_no_parent) {
            EXPECT_LT(at[n[i].parent], at[i]) << "node " << i;
          }
      }
}

TEST(LodSelect, BudgetIsRespectedAndThresholdOrdersDetail) {
  const auto& n = teapot_nodes();
  const Camera c = view("three-quarter", 3.0);
  SelectionParams fine;
  fine.sse_pixels = 0.25;
  const Selection all = select_nodes(n, c, 1080, fine);
  SelectionParams coarse;
  coarse.sse_pixels = 16;
  const Selection fewer = select_nodes(n, c, 1080, coarse);
  EXPECT_LT(fewer.dps, all.dps);
  SelectionParams budget = fine;
  budget.max_dps = (fewer.dps + all.dps) / 2;
  const Selection limited = select_nodes(n, c, 1080, budget);
  EXPECT_LE(limited.dps, budget.max_dps);
  EXPECT_TRUE(limited.budget_limited);
  expect_cover(limited, c);
  budget.max_dps = 0;
  budget.max_bytes = (fewer.bytes + all.bytes) / 2;
  const Selection by_bytes = select_nodes(n, c, 1080, budget);
  EXPECT_LE(by_bytes.bytes, budget.max_bytes);
  std::uint64_t dps = 0, bytes = 0;
  for (std::uint32_t i : by_bytes.cut) {
    dps += n[i].dp_count;
    bytes += n[i].payload_bytes;
  }
  EXPECT_EQ(dps, by_bytes.dps);
  EXPECT_EQ(bytes, by_bytes.bytes);
}

TEST(LodSelect, SingleLevelStoreSelectsItsVisibleChunks) {
  SamplingParams sp;
  sp.grid = 8;
  const SampledModel s = sample_model(builtin_model("teapot").value(), sp).value();
  const StoreContents contents = build_store_contents(s, "teapot", Codec::raw).value();
  Camera c;
  ASSERT_TRUE(camera_for_view("front", contents.header.bounds_min, contents.header.bounds_max, 4.0 / 3.0, c));
  const Selection sel = select_nodes(contents.chunks, c, 600, {});
  std::size_t visible = 0;
  for (const ChunkInfo& chunk : contents.chunks) visible += !culled(chunk, c);
  EXPECT_GT(visible, 0u);
  EXPECT_EQ(sel.cut.size(), visible);
  EXPECT_EQ(sel.fetch, sel.cut);
  // Looking away from the model: nothing is behind the camera in the cut.
  Camera away = c;
  away.target = c.eye + (c.eye - c.target);
  EXPECT_TRUE(select_nodes(contents.chunks, away, 600, {}).cut.empty());
}

} // namespace
} // namespace dp
