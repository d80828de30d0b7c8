// The .dps store: a versioned, checksummed, self-describing container of DP
// chunks, read through a memory map.
//
// Layout (little-endian, format version 1.4):
//   header      256 bytes: magic "DPSTORE\0", version, codec, counts, epsilon,
//               delta, model bounds, table offset/length/checksum, model
//               name (bytes 128..191), codec parameters (bytes 192..215: the
//               dpq position step, frame step and curvature floor as float64,
//               all zero for other codecs; 1.0 files have zeros there), the
//               origin (bytes 216..239: three float64, finite; added in 1.2),
//               the level count (bytes 240..243, uint32; added in 1.3),
//               reserved zeros, header checksum (XXH3 of bytes 0..247)
//   chunk table chunk_count entries of 112 bytes (96 before 1.3): chunk id,
//               patch id, DP count, bounds, normal cone, payload offset and
//               length, payload checksum (80 bytes; then 16 reserved zeros
//               before 1.3), then the node's level, child count, first child,
//               parent, geometric error, epsilon and delta (1.3)
//   payloads    one per chunk, in table order; from 1.4 each ends with the
//               chunk's edge-clip table (clip_table.hpp) after the codec's bytes
//   note        optional, after the last payload (store_note.hpp)
//
// The hierarchy (1.3): every chunk is a node of a level-of-detail tree.
// Level 0 is the coarsest; every node of level l < level_count - 1 has
// children, all of level l + 1, contiguous in the table from first_child;
// the table is sorted by level, so the payloads run coarse to fine. A
// node's DPs cover its region of the surface at its level; its children
// together cover the same region at the next, finer level (refinement by
// replacement), so any cut of the tree (a set of nodes with exactly one node
// on every root-to-leaf path) covers the surface, and each level taken whole
// does. geometric_error is the node's error for the selection, in model
// units: at least how far the node's DPs stand from the surface, and, in
// stores built with a shading reference (hierarchy.hpp, HierarchyParams::
// normal_error_reference), at least their half-width where their shading
// normals stray from the surface's; it never grows from a node to its children.
// A node's epsilon and delta are those its DPs were made with (coarser levels
// use larger ones); decoders recompute the rectangle widths with them.
// 1.0 to 1.2 stores read as one level: every chunk a root and a leaf, with
// the header's epsilon and delta.
// A reader validates the header, the table checksum and every offset and
// length before touching a payload; payload checksums are checked on decode
// (or all at once by verify_all()). Writers write a temporary file in the
// target directory, fsync it and rename it into place.
//
// Every position in the store (DPs, model and chunk bounds) is relative to the
// origin: world = origin + position, so float32 positions keep their
// precision however far from the world origin the model lies. 1.0 and 1.1
// files are read with origin 0 (their positions are world positions, and
// those bytes are reserved zeros there).
#pragma once

#include <dp/differential_point.hpp>
#include <dp/dpq_params.hpp>
#include <dp/error.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dp {

inline constexpr std::uint16_t k_store_version_major = 1;
inline constexpr std::uint16_t k_store_version_minor = 4;
inline constexpr std::size_t k_store_header_bytes = 256;
inline constexpr std::size_t k_store_chunk_entry_bytes = 112;
inline constexpr std::size_t k_store_chunk_entry_bytes_1_2 = 96; // formats 1.0 to 1.2
// The table entry size of a format minor version.
inline constexpr std::size_t store_chunk_entry_bytes(std::uint16_t minor) {
  return minor >= 3 ? k_store_chunk_entry_bytes : k_store_chunk_entry_bytes_1_2;
}
inline constexpr std::size_t k_store_model_name_bytes = 64;
inline constexpr std::uint32_t k_store_max_chunks = 1u << 24;
// At most this many DPs in one chunk (bounds what decoding one chunk allocates).
inline constexpr std::uint32_t k_store_max_chunk_dps = 1u << 24;
// A dpq DP costs at least 0.2 bits, so a dpq payload of B bytes holds at most
// 64 B + 64 DPs; a table claiming more is refused before anything is allocated.
inline constexpr std::uint64_t k_dpq_max_dps_per_byte = 64;
// At most this many levels in a hierarchy (1.3); a single-level store has 1.
inline constexpr std::uint32_t k_store_max_levels = 32;
// ChunkInfo::parent of a root node.
inline constexpr std::uint32_t k_no_parent = 0xffffffffu;

// Chunk codecs (codec.hpp, a layer above the store, encodes and decodes any of them).
enum class Codec : std::uint32_t {
  raw = 0,     // the paper's 62-byte DP, lossless
  dpq = 1,     // quantized, predicted, range-coded (codec_dpq.hpp)
  draco = 2,   // baseline: Draco point cloud (codec_draco.hpp)
  meshopt = 3, // baseline: meshoptimizer vertex codec + filters, then zstd (codec_meshopt.hpp)
  dpq_fast = 4, // dpq's fast profile: dpq's quantization and prediction, zstd byte planes (codec_dpq.hpp)
};

// Whether a codec's header carries dpq parameters (DpqParams): dpq and dpq_fast.
inline bool codec_has_dpq_params(Codec codec) { return codec == Codec::dpq || codec == Codec::dpq_fast; }

const char* codec_name(Codec codec);
Result<Codec> parse_codec(std::string_view name);

// The simplification parameters every header carries: epsilon in (0, 1] and
// delta (model units) in (0, k_store_max_delta]. Decoders size each DP's
// rectangle from delta in float, so a finite double beyond float's range
// would decode as an infinite half width: refused here, once, for the store
// reader, the writer and the wire.
inline constexpr double k_store_max_delta = 1e30;
Status validate_epsilon_delta(double epsilon, double delta);

struct StoreHeader {
  std::uint16_t version_major = k_store_version_major;
  std::uint16_t version_minor = k_store_version_minor;
  Codec codec = Codec::raw;
  std::uint32_t chunk_count = 0;
  std::uint64_t dp_count = 0;
  std::uint32_t patch_count = 0;
  double epsilon = 0, delta = 0;
  glm::dvec3 bounds_min{0.0}, bounds_max{0.0}; // relative to origin
  std::string model_name; // at most 63 bytes
  DpqParams dpq;          // codec dpq only; all zero otherwise
  glm::dvec3 origin{0.0}; // world position of the DPs' frame (SampledModel::origin)
  std::uint32_t level_count = 1; // levels of the hierarchy (1.3); 1 for older stores
};

struct ChunkInfo {
  std::uint32_t chunk_id = 0;
  std::uint32_t patch_id = 0;
  std::uint32_t dp_count = 0;
  std::uint32_t flags = 0; // the table entry's flags word: none defined yet, written 0
  glm::vec3 bounds_min{0.0f}, bounds_max{0.0f}; // relative to the store's origin
  // Every normal n of the chunk has dot(n, cone_axis) >= cone_cos; cone_cos = -1
  // means no restriction.
  glm::vec3 cone_axis{0.0f, 0.0f, 1.0f};
  float cone_cos = -1.0f;
  std::uint64_t payload_offset = 0;
  std::uint64_t payload_bytes = 0;
  std::uint64_t checksum = 0;
  // The node's place in the hierarchy (format 1.3; see the layout above).
  // Older stores read as level 0, no children, no parent, error 0.
  std::uint16_t level = 0;
  std::uint16_t child_count = 0;
  std::uint32_t first_child = 0;        // table index of the first child; 0 without children
  std::uint32_t parent = k_no_parent;   // table index of the parent node
  float geometric_error = 0.0f;         // model units, >= 0, finite (the selection's error, above)
  // The node's epsilon and delta (0: the header's, filled in on write and read).
  double epsilon = 0.0, delta = 0.0;
};

// Whether a payload of payload_bytes bytes can hold dp_count DPs of the
// codec: exactly 62 bytes each for raw; for the others at most
// k_dpq_max_dps_per_byte DPs a byte (plus 64), and never more than
// k_store_max_chunk_dps. Lets a reader refuse a count before allocating for it.
Status check_payload_holds(Codec codec, std::uint64_t dp_count, std::uint64_t payload_bytes,
                           std::uint16_t version_minor = k_store_version_minor);

// ChunkInfo's fields, in the order of the store's table entry and of the
// wire's ModelInfo entry, each with its name: the table writer and reader,
// the ModelInfo encoder and decoder and ModelInfo's equality all run over
// this list, so a field added to ChunkInfo is added here, once.
// f(name, file_only, field of each info...) for every field, the fields of
// all `infos` side by side (two for a comparison); file_only fields (the
// flags and the payload offset) exist in the store's table alone.
template <class F, class... Infos>
void for_each_chunk_field(F&& f, Infos&... infos) {
  f("chunk_id", false, infos.chunk_id...);
  f("patch_id", false, infos.patch_id...);
  f("dp_count", false, infos.dp_count...);
  f("flags", true, infos.flags...);
  f("bounds_min", false, infos.bounds_min...);
  f("bounds_max", false, infos.bounds_max...);
  f("cone_axis", false, infos.cone_axis...);
  f("cone_cos", false, infos.cone_cos...);
  f("payload_offset", true, infos.payload_offset...);
  f("payload_bytes", false, infos.payload_bytes...);
  f("checksum", false, infos.checksum...);
  f("level", false, infos.level...);
  f("child_count", false, infos.child_count...);
  f("first_child", false, infos.first_child...);
  f("parent", false, infos.parent...);
  f("geometric_error", false, infos.geometric_error...);
  f("epsilon", false, infos.epsilon...);
  f("delta", false, infos.delta...);
}

// The number of bytes for_each_chunk_field's fields take in a 1.3 entry up to
// (not including) the hierarchy fields, which older entries leave zero.
inline constexpr std::size_t k_store_chunk_common_bytes = 80;

// Whether the chunks form a valid hierarchy of level_count levels (the rules
// of the layout above): a named error for the first broken rule. A store
// with level_count 1 must have every chunk a root and a leaf.
Status check_hierarchy(std::span<const ChunkInfo> chunks, std::uint32_t level_count);

// The table indices of the chunks of one level, in table order (a
// contiguous range, the table being sorted by level).
struct LevelRange {
  std::uint32_t first = 0, end = 0;
};
LevelRange level_range(std::span<const ChunkInfo> chunks, std::uint32_t level);

// Bounds and normal cone of a set of DPs (fills those ChunkInfo fields only).
void describe_chunk(std::span<const DifferentialPoint> dps, ChunkInfo& info);

// What a writer needs: the header (counts are filled in from the chunks) and
// one encoded payload per chunk.
struct StoreContents {
  StoreHeader header;
  std::vector<ChunkInfo> chunks;                   // offsets and checksums filled in on write
  std::vector<std::vector<std::uint8_t>> payloads; // payloads[i] belongs to chunks[i]
  std::string note; // empty: none; else written as the note section (store_note.hpp)
};

// Serialises contents into one byte buffer (the whole file).
Result<std::vector<std::uint8_t>> serialize_store(const StoreContents& contents);

// Writes atomically: temporary file beside `path`, fsync, rename. On any
// failure the temporary is removed and an existing file at `path` is untouched.
Status write_file_atomic(const std::string& path, std::span<const std::uint8_t> bytes);

// A validated view of store bytes (memory-mapped or in memory). Does not own them.
class StoreView {
public:
  // Validates header and table; `source` names the input in error messages.
  static Result<StoreView> parse(std::span<const std::uint8_t> bytes, std::string source);

  const StoreHeader& header() const { return header_; }
  std::span<const ChunkInfo> chunks() const { return chunks_; }
  std::span<const std::uint8_t> bytes() const { return bytes_; }
  // The payload bytes of chunk i (range validated at parse, checksum not checked).
  std::span<const std::uint8_t> payload(std::size_t i) const;
  Status verify_chunk(std::size_t i) const;
  // Decoding a chunk is the codec's job: decode_chunk() in codec.hpp.
  const std::string& source() const { return source_; }
  // The note section's text (validated at parse); empty when the file has none.
  const std::string& note() const { return note_; }

private:
  std::span<const std::uint8_t> bytes_;
  StoreHeader header_;
  std::string note_;
  std::vector<ChunkInfo> chunks_;
  std::string source_;
};

// For a reader that fetches a store's bytes itself (HTTP range requests):
// the header and the chunk table, with every check StoreView::parse makes of
// them, the payload ranges checked against the file's size. Payload
// checksums are the reader's to check as payloads arrive (checksum64 of the
// payload against ChunkInfo::checksum); a note after the payloads is not read.
struct StoreIndex {
  StoreHeader header;
  std::vector<ChunkInfo> chunks;
  std::uint64_t payloads_end = 0; // where the last payload ends: at most the file's size
};

// How many of a store's first bytes hold its header and chunk table, from
// those first bytes (at least k_store_header_bytes of them): the header is
// validated, checksum included; a named error otherwise.
Result<std::uint64_t> store_index_bytes(std::span<const std::uint8_t> first_bytes, const std::string& source);

// The index of a store of file_bytes bytes from its first bytes, which must
// hold the whole table (store_index_bytes() of them, or more).
Result<StoreIndex> parse_store_index(std::span<const std::uint8_t> first_bytes, std::uint64_t file_bytes,
                                     const std::string& source);

// A store file mapped read-only. Movable, not copyable; unmaps on destruction.
class Store {
public:
  static Result<Store> open(const std::string& path);
  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const StoreView& view() const { return *view_; }
  std::uint64_t file_bytes() const { return size_; }

private:
  Store() = default;
  void* map_ = nullptr;
  std::size_t size_ = 0;
  std::unique_ptr<StoreView> view_;
};

} // namespace dp
