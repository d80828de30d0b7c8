#include <dp/net/cut_draw.hpp>

namespace dp::net {
namespace {

enum class Role : std::uint8_t { none, refined, cut };

struct Walk {
  std::span<const ChunkInfo> nodes;
  const std::vector<bool>& held;
  const Camera& camera;
  std::vector<Role> role;
  DrawSet out;

  // Held descendants of node i covering its visible part; false (nothing
  // added) when some visible leaf below is not covered.
  bool cover_below(std::uint32_t i) {
    const ChunkInfo& n = nodes[i];
    if (n.child_count == 0) return false;
    const std::size_t mark = out.nodes.size();
    for (std::uint32_t k = n.first_child; k < n.first_child + n.child_count; ++k) {
      if (!node_in_frustum(nodes[k], camera)) continue; // facing away is in the cut too (lod_select.hpp)
      if (held[k]) out.nodes.push_back(k);
      else if (!cover_below(k)) {
        out.nodes.resize(mark);
        return false;
      }
    }
    return true;
  }

  // Draws node i's region; false (nothing added) when it cannot be drawn whole.
  bool draw(std::uint32_t i) {
    if (role[i] == Role::cut) {
      if (held[i]) {
        out.nodes.push_back(i);
        return true;
      }
      return cover_below(i);
    }
    const ChunkInfo& n = nodes[i];
    const std::size_t mark = out.nodes.size();
    bool all = true;
    for (std::uint32_t k = n.first_child; all && k < n.first_child + n.child_count; ++k)
      if (role[k] != Role::none) all = draw(k);
    if (all) return true;
    out.nodes.resize(mark);
    if (!held[i]) return false;
    out.nodes.push_back(i);
    return true;
  }

  // Whether every cut node at or below i is held (then i is not wanted).
  bool cut_held(std::uint32_t i) const {
    if (role[i] == Role::cut) return held[i];
    const ChunkInfo& n = nodes[i];
    for (std::uint32_t k = n.first_child; k < n.first_child + n.child_count; ++k)
      if (role[k] != Role::none && !cut_held(k)) return false;
    return true;
  }
};

Walk make_walk(std::span<const ChunkInfo> nodes, const Selection& selection, const std::vector<bool>& held,
               const Camera& camera) {
  Walk w{nodes, held, camera, std::vector<Role>(nodes.size(), Role::none), {}};
  for (std::uint32_t i : selection.fetch) w.role[i] = Role::refined;
  for (std::uint32_t i : selection.cut) w.role[i] = Role::cut;
  return w;
}

} // namespace

DrawSet draw_set(std::span<const ChunkInfo> nodes, const Selection& selection, const std::vector<bool>& held,
                 const Camera& camera) {
  Walk w = make_walk(nodes, selection, held, camera);
  bool whole = true;
  for (std::uint32_t i : selection.fetch)
    if (nodes[i].parent == k_no_parent) whole &= w.draw(i);
  DrawSet out = std::move(w.out);
  for (std::uint32_t i : out.nodes) out.stand_ins += w.role[i] != Role::cut;
  out.whole = whole;
  out.final = whole && out.stand_ins == 0 && out.nodes.size() == selection.cut.size();
  return out;
}

std::vector<std::uint32_t> nodes_wanted(std::span<const ChunkInfo> nodes, const Selection& selection,
                                        const std::vector<bool>& held) {
  static const Camera unused{};
  const Walk w = make_walk(nodes, selection, held, unused);
  std::vector<std::uint32_t> out;
  for (std::uint32_t i : selection.fetch)
    if (!held[i] && !w.cut_held(i)) out.push_back(i);
  return out;
}

} // namespace dp::net
