// The catalog of dpserve without --root: the built-in teapot, built into a
// cache folder on first use with dpbuild's default pipeline. On its own so
// the server library links only the store and the protocol; this file brings
// in dp::builder (the surface evaluator, the simplifier and the codecs).
#include "catalog.hpp"

#include <dp/model_builder.hpp>
#include <dp/model_io.hpp>

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace dp::server {

namespace fs = std::filesystem;

Result<Catalog> Catalog::builtin_teapot(const std::string& cache_dir, const Log& log) {
  const std::string path = (fs::path(cache_dir) / "teapot.dps").string();
  Result<Store> store = Store::open(path);
  // A cache from before the default became simplified dpq held a raw store, and one from before the
  // hierarchy became the default a single level: both rebuilt.
  if (!store || store.value().view().header().model_name != "teapot" || store.value().view().header().codec != Codec::dpq ||
      store.value().view().header().level_count < 2) {
    std::error_code ec;
    fs::create_directories(cache_dir, ec);
    if (ec) return make_error(ErrorCode::io, cache_dir + ": cannot create the cache folder: " + ec.message());
    log("building the built-in teapot into " + path);
    Result<Model> model = builtin_model("teapot");
    if (!model) return model.error();
    // What `dpbuild teapot` writes: sampled, simplified, dpq.
    Result<BuiltStore> built = build_store(model.value(), BuildOptions{});
    if (!built) return built.error();
    Result<std::vector<std::uint8_t>> bytes = serialize_store(built.value().contents);
    if (!bytes) return bytes.error();
    if (Status s = write_file_atomic(path, bytes.value()); !s) return s.error();
    store = Store::open(path);
    if (!store) return store.error();
  }
  std::vector<std::pair<std::string, Store>> stores;
  stores.emplace_back(path, std::move(store).value());
  return from_stores(std::move(stores), log);
}

std::string default_cache_dir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return (fs::path(xdg) / "dpstream").string();
  if (const char* home = std::getenv("HOME"); home && *home) return (fs::path(home) / ".cache" / "dpstream").string();
  return ".dpstream-cache";
}

} // namespace dp::server
