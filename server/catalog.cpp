#include "catalog.hpp"


#include <cstdlib>
#include <filesystem>
#include <system_error>

#include <sys/mman.h>
#include <unistd.h>

namespace dp::server {

namespace fs = std::filesystem;

Status CatalogEntry::chunk_intact(std::uint32_t chunk) const {
  std::atomic<std::uint8_t>& state = chunk_state[chunk];
  std::uint8_t known = state.load(std::memory_order_relaxed);
  if (known == 0) {
    // Two sessions may check the same chunk at once: both get the same answer.
    known = store.view().verify_chunk(chunk) ? 1 : 2;
    state.store(known, std::memory_order_relaxed);
  }
  if (known == 1) return {};
  return store.view().verify_chunk(chunk); // the named error, only on the rare damaged path
}

void CatalogEntry::release_pages(std::span<const std::uint8_t> bytes) const {
  if (bytes.empty()) return;
  static const std::uintptr_t page = std::uintptr_t(::sysconf(_SC_PAGESIZE));
  // Only pages wholly inside the range: a neighbour's pages may still be on their way out.
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(bytes.data()) + page - 1) & ~(page - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(bytes.data()) + bytes.size()) & ~(page - 1);
  // Read-only file pages: dropping them loses nothing, a later read faults them back in.
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_DONTNEED);
}

protocol::ModelInfo model_info_of(const StoreView& view) {
  protocol::ModelInfo info;
  info.header = view.header();
  info.chunks.assign(view.chunks().begin(), view.chunks().end());
  for (ChunkInfo& c : info.chunks) c.payload_offset = 0; // meaningless off the file
  return info;
}

Status Catalog::add(std::string path, Store store) {
  const StoreView& view = store.view();
  const std::string& name = view.header().model_name;
  if (entries_.count(name))
    return make_error(ErrorCode::invalid_argument,
                      path + ": model '" + name + "' is already served from " + entries_.at(name)->path);
  auto entry = std::make_unique<CatalogEntry>(CatalogEntry{std::move(path), std::move(store), {}, {}, {}, {}});
  const StoreView& v = entry->store.view();
  entry->chunk_state = std::make_unique<std::atomic<std::uint8_t>[]>(v.chunks().size()); // value-initialised: 0
  std::uint64_t payload_bytes = 0;
  for (const ChunkInfo& c : v.chunks()) payload_bytes += c.payload_bytes;
  entry->summary = {name, std::uint32_t(v.header().codec), v.header().dp_count, v.header().chunk_count,
                    payload_bytes};
  protocol::ModelInfo info = model_info_of(v);
  entry->model_info_frame = std::make_shared<const std::vector<std::uint8_t>>(protocol::encode(info));
  entry->model_info_packed_frame =
      std::make_shared<const std::vector<std::uint8_t>>(protocol::encode(protocol::PackedModelInfo{std::move(info)}));
  entries_.emplace(name, std::move(entry));
  return {};
}

void Catalog::finish() {
  protocol::ModelList list;
  for (const auto& [name, entry] : entries_) list.models.push_back(entry->summary);
  model_list_frame_ = std::make_shared<const std::vector<std::uint8_t>>(protocol::encode(list));
}

Result<Catalog> Catalog::open_root(const std::string& root, const Log& log) {
  std::error_code ec;
  fs::directory_iterator it(root, ec);
  if (ec) return make_error(ErrorCode::io, root + ": cannot list: " + ec.message());
  std::vector<fs::path> paths;
  for (const fs::directory_entry& e : it)
    if (e.is_regular_file(ec) && e.path().extension() == ".dps") paths.push_back(e.path());
  std::sort(paths.begin(), paths.end()); // the first of duplicate names wins, reproducibly
  Catalog catalog;
  for (const fs::path& p : paths) {
    Result<Store> store = Store::open(p.string());
    if (!store) {
      log("skipping " + store.error().describe());
      continue;
    }
    if (Status s = catalog.add(p.string(), std::move(store).value()); !s) log("skipping " + s.error().describe());
  }
  if (catalog.entries_.empty()) return make_error(ErrorCode::io, root + ": no usable .dps store");
  catalog.finish();
  return catalog;
}

Result<Catalog> Catalog::from_stores(std::vector<std::pair<std::string, Store>> stores, const Log& log) {
  Catalog catalog;
  for (auto& [path, store] : stores)
    if (Status s = catalog.add(path, std::move(store)); !s) log("skipping " + s.error().describe());
  if (catalog.entries_.empty()) return make_error(ErrorCode::invalid_argument, "no usable store");
  catalog.finish();
  return catalog;
}

const CatalogEntry* Catalog::find(const std::string& name) const {
  const auto it = entries_.find(name);
  return it == entries_.end() ? nullptr : it->second.get();
}


} // namespace dp::server
