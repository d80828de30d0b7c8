// The models a server offers: every .dps store in a folder, memory-mapped once
// and shared read-only by all sessions, looked up by the model name in the
// store's header (a name never becomes a path).
#pragma once

#include <dp/protocol/messages.hpp>
#include <dp/store.hpp>

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace dp::server {

struct CatalogEntry {
  std::string path;
  Store store;
  protocol::ModelSummary summary;
  // The ModelInfo frame, encoded once for every session that opens the model.
  std::shared_ptr<const std::vector<std::uint8_t>> model_info_frame;
  std::shared_ptr<const std::vector<std::uint8_t>> model_info_packed_frame; // PackedModelInfo (protocol 4.2)

  std::span<const ChunkInfo> chunks() const { return store.view().chunks(); }
  std::span<const std::uint8_t> payload(std::uint32_t chunk) const { return store.view().payload(chunk); }
  // Drops the mapping's pages over `bytes` from this process's resident set
  // (they stay in the page cache and fault back in when read again), so the
  // server's memory does not grow with the size of what it has sent.
  void release_pages(std::span<const std::uint8_t> bytes) const;
  // Whether chunk's payload still matches its checksum. A store can be
  // damaged on disk after it was opened (or before: opening checks only the
  // header and table), and a damaged chunk must not reach a client as if it
  // were good. Checked once per chunk, on first send, and remembered, so the
  // cost is one extra pass over each payload for the server's lifetime.
  Status chunk_intact(std::uint32_t chunk) const;
  // Per chunk: 0 not checked yet, 1 intact, 2 damaged. Sessions on other threads share it.
  std::unique_ptr<std::atomic<std::uint8_t>[]> chunk_state;
};

class Catalog {
public:
  using Log = std::function<void(const std::string&)>;

  // Every regular *.dps file directly in `root`. Stores that fail to open and
  // duplicate model names are logged and skipped; no usable store is an error.
  static Result<Catalog> open_root(const std::string& root, const Log& log);
  // The built-in teapot, its store built into `cache_dir` on first use as
  // `dpbuild teapot` builds it (builtin_teapot.cpp: links dp::builder).
  static Result<Catalog> builtin_teapot(const std::string& cache_dir, const Log& log);
  // An already opened store (for tests and tools).
  static Result<Catalog> from_stores(std::vector<std::pair<std::string, Store>> stores, const Log& log);

  const CatalogEntry* find(const std::string& name) const;
  std::shared_ptr<const std::vector<std::uint8_t>> model_list_frame() const { return model_list_frame_; }
  std::size_t size() const { return entries_.size(); }

private:
  Status add(std::string path, Store store);
  void finish();
  std::map<std::string, std::unique_ptr<CatalogEntry>> entries_;
  std::shared_ptr<const std::vector<std::uint8_t>> model_list_frame_;
};

// The ModelInfo message describing a store.
protocol::ModelInfo model_info_of(const StoreView& view);

// $XDG_CACHE_HOME/dpstream, else $HOME/.cache/dpstream, else ./.dpstream-cache.
std::string default_cache_dir();

} // namespace dp::server
