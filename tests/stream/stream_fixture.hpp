// A teapot store in a temporary folder and an in-process server over it,
// for the stream tests. Everything on loopback, ports chosen by the kernel.
#pragma once

#include "catalog.hpp"
#include "server.hpp"

#include <dp/model_io.hpp>
#include <dp/net/receiver.hpp>
#include <dp/sampling.hpp>
#include <dp/store_builder.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

namespace dp::stream_test {

// Sampled once for the whole binary: a small teapot (32 chunks, 28,800 DPs),
// removed with its folder at exit.
inline const std::string& teapot_store_path() {
  struct TempStore {
    std::filesystem::path dir;
    std::string path;
    TempStore() {
      dir = std::filesystem::temp_directory_path() / ("dp_stream_tests_" + std::to_string(::getpid()));
      std::filesystem::create_directories(dir);
      SamplingParams params;
      params.grid = 30;
      SampledModel sampled = sample_model(builtin_model("teapot").value(), params).value();
      StoreContents contents = build_store_contents(sampled, "teapot", Codec::raw).value();
      path = (dir / "teapot.dps").string();
      EXPECT_TRUE(write_file_atomic(path, serialize_store(contents).value()).ok());
    }
    ~TempStore() {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  };
  static const TempStore store;
  return store.path;
}

class LogLines {
public:
  void add(const std::string& line) {
    std::lock_guard lock(mutex_);
    lines_.push_back(line);
  }
  std::vector<std::string> lines() const {
    std::lock_guard lock(mutex_);
    return lines_;
  }
  std::size_t count_containing(const std::string& text) const {
    std::size_t n = 0;
    for (const std::string& l : lines())
      if (l.find(text) != std::string::npos) ++n;
    return n;
  }
  std::string joined() const {
    std::string all;
    for (const std::string& l : lines()) all += l + "\n";
    return all;
  }

private:
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;
};

// A server on its own threads; stopped and joined on destruction.
class RunningServer {
public:
  explicit RunningServer(server::Limits limits = {}, std::uint16_t port = 0, int threads = 2,
                         const std::string& store_path = teapot_store_path(), const std::string& token = {}) {
    std::vector<std::pair<std::string, Store>> stores;
    stores.emplace_back(store_path, Store::open(store_path).value());
    catalog_ = std::make_unique<server::Catalog>(
        server::Catalog::from_stores(std::move(stores), [this](const std::string& l) { log.add(l); }).value());
    server::ServerOptions options;
    options.port = port;
    options.threads = threads;
    options.limits = limits;
    options.token = token;
    options.log = [this](const std::string& l) { log.add(l); };
    server_ = std::make_unique<server::Server>(*catalog_, options);
    const Status s = server_->listen();
    EXPECT_TRUE(s.ok()) << s.error().describe();
    thread_ = std::thread([this] { server_->run(); });
  }
  ~RunningServer() { stop(); }
  void stop() {
    if (!thread_.joinable()) return;
    server_->stop();
    thread_.join();
  }
  std::uint16_t port() const { return server_->port(); }
  const server::CatalogEntry& teapot() const { return *catalog_->find("teapot"); }

  LogLines log;

private:
  std::unique_ptr<server::Catalog> catalog_;
  std::unique_ptr<server::Server> server_;
  std::thread thread_;
};

inline net::ReceiverOptions receiver_options(std::uint16_t port, const std::string& model = "teapot") {
  net::ReceiverOptions o;
  o.port = port;
  o.model = model;
  o.agent = "dp_stream_tests";
  return o;
}

// Waits (bounded) until pred() holds; false on timeout.
template <class Pred>
bool wait_until(Pred pred, std::chrono::milliseconds timeout = std::chrono::milliseconds(20000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

} // namespace dp::stream_test
