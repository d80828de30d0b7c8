#include <dp/bytes.hpp>
#include <dp/store.hpp>
#include <dp/clip_table.hpp>
#include <dp/store_note.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <type_traits>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dp {
namespace {

// A table entry's field, a vec3 as three floats.
template <class T>
void put_field(ByteWriter& w, const T& v) {
  if constexpr (std::is_same_v<T, glm::vec3>)
    for (int k = 0; k < 3; ++k) w.put(v[k]);
  else
    w.put(v);
}
template <class T>
void get_field(ByteReader& r, T& v) {
  if constexpr (std::is_same_v<T, glm::vec3>)
    for (int k = 0; k < 3; ++k) r.get(v[k]);
  else
    r.get(v);
}

} // namespace

namespace {

constexpr char k_magic[8] = {'D', 'P', 'S', 'T', 'O', 'R', 'E', '\0'};
constexpr std::size_t k_header_checksum_offset = k_store_header_bytes - 8;

std::string sys_error() { return std::strerror(errno); }

} // namespace

const char* codec_name(Codec codec) {
  switch (codec) {
  case Codec::raw: return "raw";
  case Codec::dpq: return "dpq";
  case Codec::draco: return "draco";
  case Codec::meshopt: return "meshopt";
  case Codec::dpq_fast: return "dpq-fast";
  }
  return "unknown";
}

Result<Codec> parse_codec(std::string_view name) {
  for (Codec c : {Codec::raw, Codec::dpq, Codec::draco, Codec::meshopt, Codec::dpq_fast})
    if (name == codec_name(c)) return c;
  return make_error(ErrorCode::unknown_codec,
                    "unknown codec '" + std::string(name) + "' (available: raw, dpq, draco, meshopt, dpq-fast)");
}

Status validate_epsilon_delta(double epsilon, double delta) {
  if (!(epsilon > 0.0 && epsilon <= 1.0))
    return make_error(ErrorCode::out_of_range, "epsilon " + std::to_string(epsilon) + " is outside (0, 1]");
  if (!(delta > 0.0 && delta <= k_store_max_delta))
    return make_error(ErrorCode::out_of_range,
                      "delta " + std::to_string(delta) + " is outside (0, 1e30] model units");
  return {};
}

void describe_chunk(std::span<const DifferentialPoint> dps, ChunkInfo& info) {
  info.dp_count = std::uint32_t(dps.size());
  if (dps.empty()) {
    info.bounds_min = info.bounds_max = glm::vec3(0.0f);
    info.cone_axis = glm::vec3(0.0f, 0.0f, 1.0f);
    info.cone_cos = -1.0f;
    return;
  }
  glm::vec3 lo = dps[0].position, hi = dps[0].position;
  glm::dvec3 sum(0.0);
  for (const DifferentialPoint& dp : dps) {
    lo = glm::min(lo, dp.position);
    hi = glm::max(hi, dp.position);
    sum += glm::dvec3(dp.normal);
  }
  info.bounds_min = lo;
  info.bounds_max = hi;
  const double len = glm::length(sum);
  if (!(len > 1e-6 * double(dps.size()))) {
    info.cone_axis = glm::vec3(0.0f, 0.0f, 1.0f);
    info.cone_cos = -1.0f;
    return;
  }
  const glm::dvec3 axis = sum / len;
  double min_cos = 1.0;
  for (const DifferentialPoint& dp : dps) min_cos = std::fmin(min_cos, glm::dot(axis, glm::dvec3(dp.normal)));
  info.cone_axis = glm::vec3(axis);
  // Round outward so float rounding of the axis never excludes a normal.
  info.cone_cos = float(std::fmax(-1.0, min_cos - 1e-5));
}

Result<std::vector<std::uint8_t>> serialize_store(const StoreContents& contents) {
  const StoreHeader& h = contents.header;
  if (contents.chunks.size() != contents.payloads.size())
    return make_error(ErrorCode::invalid_argument, "chunk and payload counts differ");
  if (contents.chunks.size() > k_store_max_chunks)
    return make_error(ErrorCode::out_of_range, "too many chunks: " + std::to_string(contents.chunks.size()));
  if (h.model_name.size() >= k_store_model_name_bytes)
    return make_error(ErrorCode::invalid_argument, "model name longer than 63 bytes");
  if (Status s = validate_epsilon_delta(h.epsilon, h.delta); !s) return s.error();
  std::uint64_t dp_count = 0;
  for (const ChunkInfo& c : contents.chunks) dp_count += c.dp_count;

  const std::uint64_t table_offset = k_store_header_bytes;
  const std::size_t entry_bytes = store_chunk_entry_bytes(h.version_minor);
  const std::uint64_t table_bytes = contents.chunks.size() * entry_bytes;
  std::vector<std::uint8_t> table;
  table.reserve(table_bytes);
  ByteWriter tw(table);
  std::uint64_t offset = table_offset + table_bytes;
  const bool hierarchy = h.version_minor >= 3;
  if (hierarchy) {
    if (Status s = check_hierarchy(contents.chunks, h.level_count); !s) return s.error();
  } else if (h.level_count != 1 || !check_hierarchy(contents.chunks, 1).ok()) {
    return make_error(ErrorCode::invalid_argument, "format 1." + std::to_string(h.version_minor) + " has no hierarchy");
  }
  for (std::size_t i = 0; i < contents.chunks.size(); ++i) {
    const std::vector<std::uint8_t>& payload = contents.payloads[i];
    ChunkInfo c = contents.chunks[i];
    c.flags = 0;
    c.payload_offset = offset;
    c.payload_bytes = payload.size();
    c.checksum = checksum64(payload);
    if (c.epsilon == 0.0) c.epsilon = h.epsilon;
    if (c.delta == 0.0) c.delta = h.delta;
    if (hierarchy && (!(c.epsilon > 0.0 && c.epsilon <= 1.0) || !(c.delta > 0.0) || !std::isfinite(c.delta)))
      return make_error(ErrorCode::invalid_argument, "chunk " + std::to_string(i) + ": epsilon or delta out of range");
    const std::size_t entry_start = table.size();
    for_each_chunk_field([&](const char*, bool, const auto& field) { put_field(tw, field); }, c);
    table.resize(entry_start + entry_bytes);
    if (!hierarchy) // older minors: reserved zeros after the common fields
      std::fill(table.begin() + std::ptrdiff_t(entry_start + k_store_chunk_common_bytes), table.end(), 0);
    offset += payload.size();
  }

  std::vector<std::uint8_t> file;
  file.reserve(offset);
  ByteWriter w(file);
  for (char c : k_magic) w.put(std::uint8_t(c));
  w.put(h.version_major);
  w.put(h.version_minor);
  w.put(std::uint32_t(k_store_header_bytes));
  w.put(std::uint32_t(h.codec));
  w.put(std::uint32_t(contents.chunks.size()));
  w.put(dp_count);
  w.put(h.patch_count);
  w.put(std::uint32_t(entry_bytes));
  w.put(h.epsilon);
  w.put(h.delta);
  for (int k = 0; k < 3; ++k) w.put(h.bounds_min[k]);
  for (int k = 0; k < 3; ++k) w.put(h.bounds_max[k]);
  w.put(table_offset);
  w.put(table_bytes);
  w.put(checksum64(table));
  w.put_fixed_string(h.model_name, k_store_model_name_bytes);
  const DpqParams none{};
  if (!codec_has_dpq_params(h.codec) && !(h.dpq == none))
    return make_error(ErrorCode::invalid_argument, "dpq parameters set for codec " + std::string(codec_name(h.codec)));
  if (codec_has_dpq_params(h.codec)) {
    if (Status s = validate_dpq_params(h.dpq); !s) return s.error();
  }
  w.put(h.dpq.position_step);
  w.put(h.dpq.frame_step);
  w.put(h.dpq.curvature_floor);
  if (!std::isfinite(h.origin.x) || !std::isfinite(h.origin.y) || !std::isfinite(h.origin.z))
    return make_error(ErrorCode::invalid_argument, "origin is not finite");
  // Older minors are written too (a streamed 1.1 store is rebuilt byte for
  // byte); their reserved zeros are where the origin goes, so only origin 0 fits.
  if (h.version_major != k_store_version_major || h.version_minor > k_store_version_minor)
    return make_error(ErrorCode::unsupported_version, "cannot write format " + std::to_string(h.version_major) + "." +
                                                          std::to_string(h.version_minor) + ", this build writes " +
                                                          std::to_string(k_store_version_major) + ".0 to " +
                                                          std::to_string(k_store_version_major) + "." +
                                                          std::to_string(k_store_version_minor));
  if (h.version_minor < 2 && h.origin != glm::dvec3(0.0))
    return make_error(ErrorCode::invalid_argument, "format 1." + std::to_string(h.version_minor) + " has no origin");
  for (int k = 0; k < 3; ++k) w.put(h.origin[k]);
  if (hierarchy) w.put(h.level_count);
  w.put_zeros(k_header_checksum_offset - w.size()); // reserved
  w.put(checksum64(std::span(file.data(), k_header_checksum_offset)));
  w.put_bytes(table);
  for (const auto& payload : contents.payloads) w.put_bytes(payload);
  if (!contents.note.empty()) {
    Result<std::vector<std::uint8_t>> note = encode_store_note(contents.note);
    if (!note) return note.error();
    w.put_bytes(note.value());
  }
  return file;
}

Status write_file_atomic(const std::string& path, std::span<const std::uint8_t> bytes) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string tmpl = (dir / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) return make_error(ErrorCode::io, path + ": cannot create a temporary file in " + dir.string() + ": " + sys_error());
  auto fail = [&](const std::string& what) {
    const std::string err = sys_error();
    ::close(fd);
    ::unlink(tmpl.c_str());
    return Status(make_error(ErrorCode::io, path + ": " + what + ": " + err));
  };
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("write failed");
    }
    done += std::size_t(n);
  }
  if (::fchmod(fd, 0644) != 0) return fail("chmod failed");
  if (::fsync(fd) != 0) return fail("fsync failed");
  if (::close(fd) != 0) {
    const std::string err = sys_error();
    ::unlink(tmpl.c_str());
    return make_error(ErrorCode::io, path + ": close failed: " + err);
  }
  if (::rename(tmpl.c_str(), path.c_str()) != 0) {
    const std::string err = sys_error();
    ::unlink(tmpl.c_str());
    return make_error(ErrorCode::io, path + ": rename failed: " + err);
  }
  // Make the rename durable too.
  if (const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY); dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return {};
}

namespace {

// The header's fields beyond StoreHeader: where the table lies and its checksum.
struct HeaderParse {
  StoreHeader header;
  std::uint32_t entry_bytes = 0;
  std::uint64_t table_offset = 0, table_bytes = 0, table_checksum = 0;
};

// The header, from the first bytes of a store (at least k_store_header_bytes
// of them, else a named error): every check of the header alone.
Result<HeaderParse> parse_header(std::span<const std::uint8_t> bytes, const std::string& source) {
  auto err = [&](ErrorCode code, const std::string& what) { return make_error(code, source + ": " + what); };
  if (bytes.size() < k_store_header_bytes)
    return err(bytes.size() >= 8 && std::memcmp(bytes.data(), k_magic, 8) == 0 ? ErrorCode::truncated
                                                                               : ErrorCode::bad_magic,
               "file is " + std::to_string(bytes.size()) + " bytes, shorter than the " +
                   std::to_string(k_store_header_bytes) + "-byte header");
  if (std::memcmp(bytes.data(), k_magic, 8) != 0) return err(ErrorCode::bad_magic, "not a .dps store (bad magic)");
  HeaderParse p;
  StoreHeader& h = p.header;
  ByteReader r(bytes.subspan(8, k_store_header_bytes - 8));
  std::uint32_t header_bytes = 0, codec = 0, chunk_count = 0;
  r.get(h.version_major);
  r.get(h.version_minor);
  if (h.version_major != k_store_version_major)
    return err(ErrorCode::unsupported_version, "format version " + std::to_string(h.version_major) + "." +
                                                   std::to_string(h.version_minor) + ", this build reads " +
                                                   std::to_string(k_store_version_major) + ".x");
  std::uint64_t stored_header_checksum = 0;
  std::memcpy(&stored_header_checksum, bytes.data() + k_header_checksum_offset, 8);
  if (checksum64(bytes.subspan(0, k_header_checksum_offset)) != stored_header_checksum)
    return err(ErrorCode::checksum_mismatch, "header checksum mismatch (the header is damaged)");
  r.get(header_bytes);
  r.get(codec);
  r.get(chunk_count);
  r.get(h.dp_count);
  r.get(h.patch_count);
  r.get(p.entry_bytes);
  r.get(h.epsilon);
  r.get(h.delta);
  for (int k = 0; k < 3; ++k) r.get(h.bounds_min[k]);
  for (int k = 0; k < 3; ++k) r.get(h.bounds_max[k]);
  r.get(p.table_offset);
  r.get(p.table_bytes);
  r.get(p.table_checksum);
  r.get_fixed_string(k_store_model_name_bytes, h.model_name);
  r.get(h.dpq.position_step);
  r.get(h.dpq.frame_step);
  r.get(h.dpq.curvature_floor);
  if (h.version_minor >= 2)
    for (int k = 0; k < 3; ++k) r.get(h.origin[k]);
  if (h.version_minor >= 3) r.get(h.level_count);
  if (r.failed()) return err(ErrorCode::corrupt, "header fields overrun the header");
  if (header_bytes != k_store_header_bytes || p.entry_bytes != store_chunk_entry_bytes(h.version_minor))
    return err(ErrorCode::corrupt, "unexpected header or chunk entry size");
  if (codec > std::uint32_t(Codec::dpq_fast)) return err(ErrorCode::unknown_codec, "codec id " + std::to_string(codec));
  h.codec = Codec(codec);
  if (codec_has_dpq_params(h.codec)) {
    if (Status s = validate_dpq_params(h.dpq); !s) return err(s.error().code, "header: " + s.error().message);
  } else if (!(h.dpq == DpqParams{})) {
    return err(ErrorCode::corrupt, "codec parameters set for codec " + std::string(codec_name(h.codec)));
  }
  h.chunk_count = chunk_count;
  if (!std::isfinite(h.origin.x) || !std::isfinite(h.origin.y) || !std::isfinite(h.origin.z))
    return err(ErrorCode::out_of_range, "origin is not finite");
  if (Status s = validate_epsilon_delta(h.epsilon, h.delta); !s) return err(s.error().code, s.error().message);
  if (chunk_count > k_store_max_chunks) return err(ErrorCode::out_of_range, "chunk count " + std::to_string(chunk_count));
  if (p.table_offset != k_store_header_bytes || p.table_bytes != std::uint64_t(chunk_count) * p.entry_bytes)
    return err(ErrorCode::corrupt, "chunk table offset or length inconsistent with the chunk count");
  return p;
}

// The chunk table (the bytes from table_offset, at least table_bytes of
// them) of a file of file_bytes bytes: every entry checked, payload ranges
// against file_bytes. Returns where the last payload ends.
Result<std::uint64_t> parse_table(std::span<const std::uint8_t> table, const HeaderParse& p, std::uint64_t file_bytes,
                                  const std::string& source, std::vector<ChunkInfo>& chunks) {
  auto err = [&](ErrorCode code, const std::string& what) { return make_error(code, source + ": " + what); };
  const StoreHeader& h = p.header;
  table = table.subspan(0, p.table_bytes);
  if (checksum64(table) != p.table_checksum) return err(ErrorCode::checksum_mismatch, "chunk table checksum mismatch");
  ByteReader t(table);
  chunks.resize(h.chunk_count);
  std::uint64_t dp_total = 0;
  std::uint64_t expect_offset = p.table_offset + p.table_bytes;
  for (std::uint32_t i = 0; i < h.chunk_count; ++i) {
    ChunkInfo& c = chunks[i];
    const ByteReader entry_start = t;
    for_each_chunk_field([&](const char*, bool, auto& field) { get_field(t, field); }, c);
    if (h.version_minor < 3) {
      // Older entries: the common fields, then reserved bytes, read as one level.
      c = ChunkInfo{c.chunk_id, c.patch_id, c.dp_count, c.flags, c.bounds_min, c.bounds_max,
                    c.cone_axis, c.cone_cos, c.payload_offset, c.payload_bytes, c.checksum};
      c.epsilon = h.epsilon;
      c.delta = h.delta;
      t = entry_start;
      t.skip(p.entry_bytes);
    }
    const std::string name = "chunk " + std::to_string(i);
    if (!(c.epsilon > 0.0 && c.epsilon <= 1.0) || !(c.delta > 0.0) || !std::isfinite(c.delta))
      return err(ErrorCode::out_of_range, name + ": epsilon or delta out of range");
    if (c.payload_offset != expect_offset)
      return err(ErrorCode::corrupt, name + ": payload offset " + std::to_string(c.payload_offset) +
                                         " is not where the previous payload ends (" +
                                         std::to_string(expect_offset) + ")");
    if (c.payload_bytes > file_bytes || c.payload_offset > file_bytes - c.payload_bytes)
      return err(ErrorCode::truncated, name + ": payload [" + std::to_string(c.payload_offset) + ", +" +
                                           std::to_string(c.payload_bytes) + ") runs past the end of the file (" +
                                           std::to_string(file_bytes) + " bytes)");
    if (c.dp_count > k_store_max_chunk_dps)
      return err(ErrorCode::out_of_range, name + ": " + std::to_string(c.dp_count) + " DPs, more than a chunk may hold (" +
                                              std::to_string(k_store_max_chunk_dps) + ")");
    if (Status s = check_payload_holds(h.codec, c.dp_count, c.payload_bytes, h.version_minor); !s)
      return err(s.error().code, name + ": " + s.error().message);
    expect_offset += c.payload_bytes;
    dp_total += c.dp_count;
  }
  if (dp_total != h.dp_count)
    return err(ErrorCode::corrupt, "chunks hold " + std::to_string(dp_total) + " DPs, the header says " +
                                       std::to_string(h.dp_count));
  if (h.level_count < 1 || h.level_count > k_store_max_levels)
    return err(ErrorCode::out_of_range, "level count " + std::to_string(h.level_count));
  if (Status s = check_hierarchy(chunks, h.level_count); !s) return err(s.error().code, s.error().message);
  return expect_offset;
}

// The table must lie within the first `available` bytes (all of them for a whole file).
Status check_table_within(const HeaderParse& p, std::uint64_t available, const std::string& what,
                          const std::string& source) {
  if (p.table_bytes > available - p.table_offset)
    return make_error(ErrorCode::truncated, source + ": chunk table runs past the end of the " + what + " (" +
                                                std::to_string(available) + " bytes)");
  return {};
}

} // namespace

Result<StoreView> StoreView::parse(std::span<const std::uint8_t> bytes, std::string source) {
  Result<HeaderParse> p = parse_header(bytes, source);
  if (!p) return p.error();
  if (Status s = check_table_within(p.value(), bytes.size(), "file", source); !s) return s.error();
  StoreView view;
  view.bytes_ = bytes;
  view.source_ = source;
  view.header_ = p.value().header;
  Result<std::uint64_t> end = parse_table(bytes.subspan(p.value().table_offset), p.value(), bytes.size(), source, view.chunks_);
  if (!end) return end.error();
  const std::uint64_t expect_offset = end.value();
  if (expect_offset < bytes.size()) {
    Result<std::string> note = decode_store_note(bytes.subspan(expect_offset), source);
    if (!note) return note.error();
    view.note_ = std::move(note.value());
    return view;
  }
  if (expect_offset != bytes.size())
    return make_error(expect_offset < bytes.size() ? ErrorCode::corrupt : ErrorCode::truncated,
                      source + ": file is " + std::to_string(bytes.size()) + " bytes, the chunk table accounts for " +
                          std::to_string(expect_offset));
  return view;
}

Result<std::uint64_t> store_index_bytes(std::span<const std::uint8_t> first_bytes, const std::string& source) {
  Result<HeaderParse> p = parse_header(first_bytes, source);
  if (!p) return p.error();
  return p.value().table_offset + p.value().table_bytes;
}

Result<StoreIndex> parse_store_index(std::span<const std::uint8_t> first_bytes, std::uint64_t file_bytes,
                                     const std::string& source) {
  Result<HeaderParse> p = parse_header(first_bytes, source);
  if (!p) return p.error();
  if (Status s = check_table_within(p.value(), file_bytes, "file", source); !s) return s.error();
  if (Status s = check_table_within(p.value(), first_bytes.size(), "bytes read", source); !s) return s.error();
  StoreIndex index;
  index.header = p.value().header;
  Result<std::uint64_t> end = parse_table(first_bytes.subspan(p.value().table_offset), p.value(), file_bytes, source, index.chunks);
  if (!end) return end.error();
  index.payloads_end = end.value();
  return index;
}

std::span<const std::uint8_t> StoreView::payload(std::size_t i) const {
  const ChunkInfo& c = chunks_.at(i);
  return bytes_.subspan(c.payload_offset, c.payload_bytes);
}

Status check_hierarchy(std::span<const ChunkInfo> chunks, std::uint32_t level_count) {
  auto bad = [](std::size_t i, const std::string& what) {
    return Status(make_error(ErrorCode::corrupt, "chunk " + std::to_string(i) + ": hierarchy: " + what));
  };
  if (level_count < 1 || level_count > k_store_max_levels)
    return make_error(ErrorCode::out_of_range, "level count " + std::to_string(level_count) + " outside 1.." +
                                                   std::to_string(k_store_max_levels));
  if (chunks.empty() && level_count > 1) return make_error(ErrorCode::corrupt, "a hierarchy without nodes");
  const std::uint64_t n = chunks.size();
  std::uint64_t children = 0, non_roots = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    const ChunkInfo& c = chunks[i];
    if (c.level >= level_count) return bad(i, "level " + std::to_string(c.level) + " of " + std::to_string(level_count));
    if (i > 0 && c.level < chunks[i - 1].level) return bad(i, "the table is not sorted by level");
    if (!std::isfinite(c.geometric_error) || !(c.geometric_error >= 0.0f))
      return bad(i, "geometric error not finite and non-negative");
    if ((c.level == 0) != (c.parent == k_no_parent)) return bad(i, "a root is exactly a node of level 0");
    if (c.parent != k_no_parent) {
      ++non_roots;
      if (c.parent >= i) return bad(i, "parent " + std::to_string(c.parent) + " not before its child");
      const ChunkInfo& p = chunks[c.parent];
      if (p.level + 1 != c.level) return bad(i, "parent not one level coarser");
      if (i < p.first_child || i >= std::uint64_t(p.first_child) + p.child_count)
        return bad(i, "not among its parent's children");
      if (c.geometric_error > p.geometric_error) return bad(i, "geometric error larger than its parent's");
    }
    const bool leaf_level = c.level + 1u == level_count;
    if (leaf_level != (c.child_count == 0)) return bad(i, "children exactly on every level but the finest");
    if (c.child_count == 0 && c.first_child != 0) return bad(i, "first child set without children");
    if (c.child_count > 0 && (c.first_child <= i || std::uint64_t(c.first_child) + c.child_count > n))
      return bad(i, "children outside the table");
    children += c.child_count;
  }
  // Every non-root lies in its parent's range, and the ranges count as many
  // children as there are non-roots: each child range holds its own children only.
  if (children != non_roots)
    return make_error(ErrorCode::corrupt, "hierarchy: child ranges count " + std::to_string(children) +
                                              " children, the table has " + std::to_string(non_roots));
  return {};
}

LevelRange level_range(std::span<const ChunkInfo> chunks, std::uint32_t level) {
  const auto lo = std::partition_point(chunks.begin(), chunks.end(), [&](const ChunkInfo& c) { return c.level < level; });
  const auto hi = std::partition_point(lo, chunks.end(), [&](const ChunkInfo& c) { return c.level <= level; });
  return {std::uint32_t(lo - chunks.begin()), std::uint32_t(hi - chunks.begin())};
}

Status check_payload_holds(Codec codec, std::uint64_t dp_count, std::uint64_t payload_bytes,
                           std::uint16_t version_minor) {
  if (dp_count > k_store_max_chunk_dps)
    return make_error(ErrorCode::out_of_range, std::to_string(dp_count) + " DPs, more than a chunk may hold (" +
                                                   std::to_string(k_store_max_chunk_dps) + ")");
  const bool table = version_minor >= k_clip_table_store_minor;
  const std::uint64_t raw = dp_count * k_raw_dp_bytes, table_min = table ? k_clip_table_min_bytes : 0;
  const std::uint64_t table_max = table ? k_clip_table_min_bytes + dp_count * k_clip_table_entry_max_bytes : 0;
  const bool fits = codec == Codec::raw ? payload_bytes >= raw + table_min && payload_bytes <= raw + table_max
                                        : dp_count <= k_dpq_max_dps_per_byte * payload_bytes + 64;
  if (!fits)
    return make_error(ErrorCode::corrupt, std::string("a ") + codec_name(codec) + " payload of " +
                                              std::to_string(payload_bytes) + " bytes cannot hold " +
                                              std::to_string(dp_count) + " DPs");
  return {};
}

Status StoreView::verify_chunk(std::size_t i) const {
  if (i >= chunks_.size())
    return make_error(ErrorCode::out_of_range, source_ + ": no chunk " + std::to_string(i));
  if (checksum64(payload(i)) != chunks_[i].checksum)
    return make_error(ErrorCode::checksum_mismatch, source_ + ": chunk " + std::to_string(i) + " (patch " +
                                                        std::to_string(chunks_[i].patch_id) +
                                                        "): payload checksum mismatch");
  return {};
}


Result<Store> Store::open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return make_error(ErrorCode::io, path + ": cannot open: " + sys_error());
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string e = sys_error();
    ::close(fd);
    return make_error(ErrorCode::io, path + ": stat failed: " + e);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return make_error(ErrorCode::io, path + ": not a regular file");
  }
  Store store;
  store.size_ = std::size_t(st.st_size);
  if (store.size_ > 0) {
    void* map = ::mmap(nullptr, store.size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (map == MAP_FAILED) {
      const std::string e = sys_error();
      ::close(fd);
      return make_error(ErrorCode::io, path + ": mmap failed: " + e);
    }
    store.map_ = map;
  }
  ::close(fd);
  Result<StoreView> view =
      StoreView::parse(std::span(static_cast<const std::uint8_t*>(store.map_), store.size_), path);
  if (!view) return view.error();
  store.view_ = std::make_unique<StoreView>(std::move(view).value());
  return store;
}

Store::Store(Store&& other) noexcept
    : map_(std::exchange(other.map_, nullptr)), size_(std::exchange(other.size_, 0)), view_(std::move(other.view_)) {}

Store& Store::operator=(Store&& other) noexcept {
  if (this != &other) {
    if (map_) ::munmap(map_, size_);
    map_ = std::exchange(other.map_, nullptr);
    size_ = std::exchange(other.size_, 0);
    view_ = std::move(other.view_);
  }
  return *this;
}

Store::~Store() {
  if (map_) ::munmap(map_, size_);
}

} // namespace dp
