// The transfer side of HttpSource: libcurl's multi interface on one thread.
// What a response means is decided by http_response.hpp, what the store's
// bytes mean by the store library (parse_store_index) and the codecs; this
// file only moves bytes and keeps count of what is held.
#include <dp/bytes.hpp>
#include <dp/codec.hpp>
#include <dp/lod_select.hpp>
#include <dp/net/http_response.hpp>
#include <dp/net/http_source.hpp>
#include <dp/net/range_plan.hpp>
#include <dp/parallel.hpp>

#include <curl/curl.h>

#include <algorithm>
#include <cstring>
#include <list>
#include <mutex>
#include <thread>

namespace dp::net {
namespace {

using Clock = std::chrono::steady_clock;

void curl_init_once() {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

enum class Node : std::uint8_t { missing, in_flight, held, damaged };

} // namespace

struct HttpSource::Impl {
  // One request: the index (header and table), the header again after a
  // reconnect, or a run of nodes.
  enum class Kind { index, header_check, nodes };
  struct Transfer {
    Impl* impl = nullptr;
    CURL* easy = nullptr;
    Kind kind = Kind::nodes;
    std::uint64_t first = 0, last = 0; // bytes asked for, inclusive
    ChunkRange nodes;
    std::uint32_t next_node = 0; // the first node of `nodes` not yet complete
    std::string headers;
    bool headers_checked = false;
    std::optional<RangeCheck> refusal; // why the body was refused (the transfer aborted)
    std::vector<std::uint8_t> body;    // received and not yet consumed
    std::uint64_t consumed = 0;        // body bytes before body[0]
    char error[CURL_ERROR_SIZE] = {};
  };

  Impl(HttpSource& o, HttpSourceOptions opts) : owner(o), options(std::move(opts)), backoff(options.backoff_initial) {
    curl_init_once();
    multi = curl_multi_init();
    const long n = std::clamp(options.max_in_flight, 1, 64);
    options.max_in_flight = int(n);
    curl_multi_setopt(multi, CURLMOPT_MAX_HOST_CONNECTIONS, n);
    curl_multi_setopt(multi, CURLMOPT_MAX_TOTAL_CONNECTIONS, n);
    for (const std::string& h : options.headers) header_list = curl_slist_append(header_list, h.c_str());
  }
  ~Impl() {
    for (Transfer& t : transfers) release(t);
    curl_multi_cleanup(multi);
    curl_slist_free_all(header_list);
  }

  // ---- the loop ----

  void run() {
    while (!stopping.load()) {
      take_view();
      schedule();
      int running = 0;
      curl_multi_perform(multi, &running);
      int left = 0;
      while (CURLMsg* m = curl_multi_info_read(multi, &left))
        if (m->msg == CURLMSG_DONE) finished(m->easy_handle, m->data.result);
      const ReceiverState s = owner.state_;
      if (s == ReceiverState::failed || s == ReceiverState::complete) break;
      int wait_ms = 100;
      if (in_backoff())
        wait_ms = int(std::clamp<std::int64_t>(
            std::chrono::duration_cast<std::chrono::milliseconds>(retry_at - Clock::now()).count() + 1, 1, 100));
      curl_multi_poll(multi, nullptr, 0, wait_ms, nullptr);
    }
    for (Transfer& t : transfers) release(t);
    transfers.clear();
  }

  bool in_backoff() const { return Clock::now() < retry_at; }

  void schedule() {
    if (in_backoff() || owner.state_ == ReceiverState::failed) return;
    if (!index_done) {
      if (transfers.empty()) {
        const std::uint64_t from = index_bytes.size();
        const std::uint64_t to = index_need ? *index_need : options.first_request_bytes;
        add_transfer(Kind::index, from, to - 1, {});
      }
      return;
    }
    if (header_check_needed || header_check_running) {
      if (!header_check_running) {
        header_check_needed = false;
        header_check_running = true;
        add_transfer(Kind::header_check, 0, k_store_header_bytes - 1, {});
      }
      return;
    }
    if (int(transfers.size()) >= options.max_in_flight) return;
    // Ranges that spread what is still wanted over the requests in flight (a
    // small store still goes over several connections at once), within
    // [min_range_bytes, max_range_bytes].
    std::uint64_t wanted_bytes = 0;
    for (std::size_t i = 0; i < wanted.size(); ++i) wanted_bytes += wanted[i] ? index.chunks[i].payload_bytes : 0;
    const std::uint64_t cap = std::clamp<std::uint64_t>(wanted_bytes / std::uint64_t(options.max_in_flight),
                                                        std::min(options.min_range_bytes, options.max_range_bytes),
                                                        options.max_range_bytes);
    while (int(transfers.size()) < options.max_in_flight) {
      const std::optional<ChunkRange> r = next_range(index.chunks, plan, wanted, cursor, cap);
      if (!r) break;
      for (std::uint32_t i = r->first; i < r->end; ++i) node[i] = Node::in_flight, wanted[i] = 0;
      add_transfer(Kind::nodes, r->offset, r->offset + r->bytes - 1, *r);
    }
  }

  void add_transfer(Kind kind, std::uint64_t first, std::uint64_t last, ChunkRange nodes) {
    Transfer& t = transfers.emplace_back();
    t.impl = this;
    t.kind = kind;
    t.first = first;
    t.last = last;
    t.nodes = nodes;
    t.next_node = nodes.first;
    t.easy = curl_easy_init();
    const std::string range = std::to_string(first) + "-" + std::to_string(last);
    curl_easy_setopt(t.easy, CURLOPT_URL, options.url.c_str());
    curl_easy_setopt(t.easy, CURLOPT_RANGE, range.c_str()); // copied by libcurl
    curl_easy_setopt(t.easy, CURLOPT_HTTPHEADER, header_list);
    curl_easy_setopt(t.easy, CURLOPT_USERAGENT, options.agent.c_str());
    curl_easy_setopt(t.easy, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(t.easy, CURLOPT_FOLLOWLOCATION, 0L);
    curl_easy_setopt(t.easy, CURLOPT_CONNECTTIMEOUT_MS, long(options.connect_timeout.count()));
    curl_easy_setopt(t.easy, CURLOPT_LOW_SPEED_LIMIT, 1L);
    curl_easy_setopt(t.easy, CURLOPT_LOW_SPEED_TIME, long(options.stall_timeout.count()));
    curl_easy_setopt(t.easy, CURLOPT_ERRORBUFFER, t.error);
    curl_easy_setopt(t.easy, CURLOPT_HEADERFUNCTION, &Impl::on_header);
    curl_easy_setopt(t.easy, CURLOPT_HEADERDATA, &t);
    curl_easy_setopt(t.easy, CURLOPT_WRITEFUNCTION, &Impl::on_body);
    curl_easy_setopt(t.easy, CURLOPT_WRITEDATA, &t);
    curl_easy_setopt(t.easy, CURLOPT_PRIVATE, &t);
    curl_multi_add_handle(multi, t.easy);
    std::lock_guard lock(mutex);
    ++stats.requests;
  }

  void release(Transfer& t) {
    if (!t.easy) return;
    curl_multi_remove_handle(multi, t.easy);
    curl_easy_cleanup(t.easy);
    t.easy = nullptr;
  }

  // ---- libcurl's callbacks (on this thread, inside curl_multi_perform) ----

  static std::size_t on_header(char* data, std::size_t size, std::size_t n, void* user) {
    Transfer& t = *static_cast<Transfer*>(user);
    const std::size_t bytes = size * n;
    t.impl->count_bytes(bytes);
    // One byte past the limit is enough for parse_http_response to refuse the block.
    if (t.headers.size() <= k_max_http_header_bytes)
      t.headers.append(data, std::min(bytes, k_max_http_header_bytes + 1 - t.headers.size()));
    return bytes;
  }

  // Returning less than n aborts the transfer (CURLE_WRITE_ERROR): how a
  // refused response is not downloaded.
  static std::size_t on_body(char* data, std::size_t size, std::size_t n, void* user) {
    Transfer& t = *static_cast<Transfer*>(user);
    return t.impl->body(t, reinterpret_cast<const std::uint8_t*>(data), size * n) ? size * n : 0;
  }

  bool body(Transfer& t, const std::uint8_t* data, std::size_t n) {
    if (!t.headers_checked && !check_headers(t)) return false;
    count_bytes(n);
    if (t.consumed + t.body.size() + n > t.last - t.first + 1) {
      t.refusal = RangeCheck{RangeVerdict::refused, "more bytes than asked for (bytes " + std::to_string(t.first) + "-" +
                                                        std::to_string(t.last) + ")"};
      return false;
    }
    t.body.insert(t.body.end(), data, data + n);
    if (t.kind == Kind::nodes) consume_nodes(t);
    return true;
  }

  bool check_headers(Transfer& t) {
    t.headers_checked = true;
    Result<HttpResponse> r = parse_http_response(t.headers);
    if (!r) {
      t.refusal = RangeCheck{RangeVerdict::refused, r.error().describe()};
      return false;
    }
    RangeCheck c = check_range_response(r.value(), t.first, t.last, first_response ? std::optional(file_bytes) : std::nullopt);
    if (c.verdict != RangeVerdict::ok) {
      t.refusal = std::move(c);
      return false;
    }
    if (!first_response) {
      first_response = r.value();
      file_bytes = r.value().content_range->total;
    } else if (std::optional<std::string> changed = file_changed(*first_response, r.value())) {
      t.refusal = RangeCheck{RangeVerdict::refused, "the store changed on the server: " + *changed};
      return false;
    }
    if (t.kind == Kind::index) t.last = r.value().content_range->last; // cut at the end of a small file
    return true;
  }

  // Every node of the run whose payload is complete: verified and decoded
  // together on up to one thread per core (each node into its own slot; the
  // index is only read), then settled and queued in node order on this thread.
  void consume_nodes(Transfer& t) {
    std::vector<std::uint32_t> ready;
    std::vector<std::size_t> offset;
    std::size_t bytes = 0;
    for (std::uint32_t i = t.next_node; i < t.nodes.end; ++i) {
      const std::uint64_t size = index.chunks[i].payload_bytes;
      if (t.body.size() - bytes < size) break;
      ready.push_back(i), offset.push_back(bytes), bytes += std::size_t(size);
    }
    if (ready.empty()) return;
    const auto payload_of = [&](std::size_t k) {
      return std::span<const std::uint8_t>(t.body.data() + offset[k], index.chunks[ready[k]].payload_bytes);
    };
    decode_and_settle(ready, payload_of);
    t.body.erase(t.body.begin(), t.body.begin() + std::ptrdiff_t(bytes));
    t.consumed += bytes;
    t.next_node = ready.back() + 1;
  }

  // Nodes ids[k] with payloads payload_of(k): verified and decoded on up to
  // one thread per core, each into its own slot, then settled in order here.
  template <class PayloadOf>
  void decode_and_settle(const std::vector<std::uint32_t>& ids, const PayloadOf& payload_of) {
    std::vector<Checked> checked(ids.size());
    parallel_for(ids.size(), default_thread_count(),
                 [&](std::size_t k) { checked[k] = verify_and_decode(ids[k], payload_of(k)); });
    for (std::size_t k = 0; k < ids.size(); ++k) settle(ids[k], payload_of(k), std::move(checked[k]));
  }

  // A node's payload checked against its checksum and decoded: the chunk, or what is wrong with it.
  struct Checked {
    ReceivedChunk received;
    std::string damage;
  };

  Checked verify_and_decode(std::uint32_t i, std::span<const std::uint8_t> payload) const {
    const ChunkInfo& c = index.chunks[i];
    Checked out{ReceivedChunk{i, std::uint8_t(c.level), c, {}, {}, 0}, {}};
    if (checksum64(payload) != c.checksum)
      out.damage = "payload checksum mismatch (damaged on the server or by a cache)";
    else if (Status s = decode_chunk_payload(index.header, c, payload, out.received.dps); !s)
      out.damage = s.error().describe();
    return out;
  }

  void settle(std::uint32_t i, std::span<const std::uint8_t> payload, Checked checked) {
    const ChunkInfo& c = index.chunks[i];
    const std::string& damage = checked.damage;
    ReceivedChunk& received = checked.received;
    const std::string where = "node " + std::to_string(i) + " (level " + std::to_string(c.level) + ", bytes " +
                              std::to_string(c.payload_offset) + "-" + std::to_string(c.payload_offset + c.payload_bytes - 1) + ")";
    ++settled;
    {
      std::lock_guard lock(mutex);
      if (!damage.empty()) {
        node[i] = Node::damaged;
        stats.damaged.push_back(where + ": " + damage + "; skipped");
      } else {
        node[i] = Node::held;
        stats.payload_bytes += c.payload_bytes;
        ++stats.chunks_held;
        stats.dps_held += received.dps.size();
        if (!stats.seconds_to_first_chunk) stats.seconds_to_first_chunk = seconds();
      }
    }
    if (damage.empty()) {
      received.arrival = arrivals++;
      if (options.keep_payloads) received.payload.assign(payload.begin(), payload.end());
      owner.queue_.push(std::move(received));
    }
    record_views_done();
    if (settled == index.chunks.size()) finish_complete();
  }

  // ---- a transfer's end ----

  void finished(CURL* easy, CURLcode code) {
    auto it = std::find_if(transfers.begin(), transfers.end(), [&](const Transfer& t) { return t.easy == easy; });
    if (it == transfers.end()) return;
    Transfer& t = *it;
    long connects = 0;
    curl_easy_getinfo(t.easy, CURLINFO_NUM_CONNECTS, &connects);
    {
      std::lock_guard lock(mutex);
      stats.connections += std::uint32_t(connects);
    }
    if (code == CURLE_OK && !t.headers_checked) check_headers(t); // a response without a body
    const std::uint64_t asked = t.last - t.first + 1, got = t.consumed + t.body.size();
    if (t.refusal) {
      if (t.refusal->verdict == RangeVerdict::retry) lost(t.refusal->message);
      else fail(options.url + ": " + t.refusal->message);
    } else if (code != CURLE_OK) {
      lost(std::string(curl_easy_strerror(code)) + (t.error[0] ? std::string(": ") + t.error : std::string()));
    } else if (got < asked) {
      lost("the response ended after " + std::to_string(got) + " of " + std::to_string(asked) + " bytes");
    } else {
      succeeded(t);
    }
    // Nodes the transfer did not complete are wanted again.
    for (std::uint32_t i = t.next_node; i < t.nodes.end; ++i)
      if (node[i] == Node::in_flight) node[i] = Node::missing, wanted[i] = in_plan[i], cursor = 0;
    if (t.kind == Kind::header_check) header_check_running = false;
    release(t);
    transfers.erase(it);
  }

  void succeeded(Transfer& t) {
    failed_attempts = 0;
    backoff = options.backoff_initial;
    if (index_done && owner.state_ == ReceiverState::connecting) {
      owner.state_ = ReceiverState::streaming;
      owner.queue_.notify();
    }
    if (t.kind == Kind::index) return index_arrived(t);
    if (t.kind == Kind::header_check &&
        !std::equal(t.body.begin(), t.body.end(), index_bytes.begin(), index_bytes.begin() + k_store_header_bytes)) {
      std::uint64_t was = 0, now = 0;
      std::memcpy(&was, index_bytes.data() + k_store_header_bytes - 8, 8);
      std::memcpy(&now, t.body.data() + k_store_header_bytes - 8, 8);
      char text[96];
      std::snprintf(text, sizeof text, "header checksum %016llx, was %016llx", (unsigned long long)now,
                    (unsigned long long)was);
      fail(std::string("the store changed on the server: ") + text);
    }
  }

  void index_arrived(Transfer& t) {
    index_bytes.insert(index_bytes.end(), t.body.begin(), t.body.end());
    if (!index_need) {
      Result<std::uint64_t> need = store_index_bytes(index_bytes, options.url);
      if (!need) return fail(need.error().describe());
      index_need = need.value();
      if (*index_need > file_bytes)
        return fail(options.url + ": the header and table take " + std::to_string(*index_need) + " bytes, the file is " +
                    std::to_string(file_bytes));
      if (*index_need > index_bytes.size()) return; // schedule() asks for the rest of the table
    }
    Result<StoreIndex> parsed = parse_store_index(index_bytes, file_bytes, options.url);
    if (!parsed) return fail(parsed.error().describe());
    index = std::move(parsed.value());
    index_done = true;
    const std::size_t n = index.chunks.size();
    node.assign(n, Node::missing);
    wanted.assign(n, 0);
    in_plan.assign(n, 0);
    {
      std::lock_guard lock(mutex);
      info = protocol::ModelInfo{index.header, index.chunks};
      stats.seconds_to_model_info = seconds();
    }
    owner.state_ = ReceiverState::streaming;
    owner.queue_.notify();
    {
      std::lock_guard lock(mutex);
      view_dirty = true;
    }
    if (n == 0) return finish_complete();
    // The first range went past the table: the payloads it holds whole are not asked for again.
    std::vector<std::uint32_t> whole;
    for (std::uint32_t i = 0; i < n && index.chunks[i].payload_offset + index.chunks[i].payload_bytes <= index_bytes.size(); ++i)
      whole.push_back(i);
    decode_and_settle(whole, [&](std::size_t k) {
      const ChunkInfo& c = index.chunks[whole[k]];
      return std::span<const std::uint8_t>(index_bytes).subspan(c.payload_offset, c.payload_bytes);
    });
  }

  void lost(const std::string& why) {
    const std::string text = options.url + ": " + why;
    if (!options.reconnect) return fail(text + " (--reconnect retries)");
    std::lock_guard lock(mutex);
    stats.losses.push_back(text);
    if (in_backoff()) return; // one outage, several transfers: one attempt
    if (++failed_attempts > options.max_reconnects) {
      error = text + " (gave up after " + std::to_string(options.max_reconnects) + " retries)";
      owner.state_ = ReceiverState::failed;
      owner.queue_.notify();
      return;
    }
    retry_at = Clock::now() + backoff;
    backoff = std::min(backoff * 2, options.backoff_max);
    if (index_done) header_check_needed = true;
    owner.state_ = ReceiverState::connecting;
    owner.queue_.notify();
  }

  void fail(const std::string& why) {
    std::lock_guard lock(mutex);
    if (owner.state_ == ReceiverState::failed) return;
    error = why;
    owner.state_ = ReceiverState::failed;
    owner.queue_.notify();
  }

  // ---- views ----

  void take_view() {
    if (!index_done) return;
    std::optional<protocol::View> view;
    {
      std::lock_guard lock(mutex);
      if (!view_dirty || !latest_view) return;
      view = latest_view;
      view_dirty = false;
    }
    SelectionParams params;
    if (view->error_budget_pixels > 0.0f) params.sse_pixels = view->error_budget_pixels;
    const Selection sel = select_nodes(index.chunks, view->camera, std::max<std::uint32_t>(view->viewport_height, 1), params);
    plan = sel.fetch;
    std::fill(in_plan.begin(), in_plan.end(), 0);
    for (std::uint32_t i : plan) in_plan[i] = 1;
    if (view->flags & protocol::k_view_prefetch)
      for (std::uint32_t i = 0; i < index.chunks.size(); ++i)
        if (!in_plan[i]) plan.push_back(i), in_plan[i] = 1;
    for (std::size_t i = 0; i < node.size(); ++i) wanted[i] = in_plan[i] && node[i] == Node::missing;
    cursor = 0;
    views_waiting.push_back({{view->sequence, 0, 0, 0}, sel.fetch});
    record_views_done();
  }

  void record_views_done() {
    for (auto it = views_waiting.begin(); it != views_waiting.end();) {
      const bool done = std::all_of(it->second.begin(), it->second.end(),
                                    [&](std::uint32_t i) { return node[i] == Node::held || node[i] == Node::damaged; });
      if (!done) {
        ++it;
        continue;
      }
      {
        std::lock_guard lock(mutex);
        ViewDoneRecord r = it->first;
        r.bytes_received = stats.bytes_received;
        r.chunks_held = stats.chunks_held;
        r.seconds = seconds();
        stats.views_done.push_back(r);
      }
      it = views_waiting.erase(it);
      owner.queue_.notify();
    }
  }

  void finish_complete() {
    {
      std::lock_guard lock(mutex);
      stats.seconds_to_complete = seconds();
    }
    owner.state_ = ReceiverState::complete;
    owner.queue_.notify();
  }

  void count_bytes(std::size_t n) {
    std::lock_guard lock(mutex);
    stats.bytes_received += n;
  }

  double seconds() const { return std::chrono::duration<double>(Clock::now() - started).count(); }

  HttpSource& owner;
  HttpSourceOptions options;
  CURLM* multi = nullptr;
  curl_slist* header_list = nullptr;
  std::thread thread;
  std::atomic<bool> stopping{false};
  Clock::time_point started;
  std::list<Transfer> transfers; // stable addresses: libcurl holds pointers to them

  // The index, read once.
  std::vector<std::uint8_t> index_bytes;
  std::optional<std::uint64_t> index_need;
  bool index_done = false;
  StoreIndex index;
  std::optional<HttpResponse> first_response; // validators later responses must match
  std::uint64_t file_bytes = 0;

  // What is held and what is wanted, by node.
  std::vector<Node> node;
  std::vector<std::uint8_t> wanted, in_plan;
  std::vector<std::uint32_t> plan; // the latest view's fetch order
  std::size_t cursor = 0;          // into plan
  std::size_t settled = 0;         // nodes held or damaged
  std::uint32_t arrivals = 0;
  std::vector<std::pair<ViewDoneRecord, std::vector<std::uint32_t>>> views_waiting;

  // Retrying.
  int failed_attempts = 0;
  std::chrono::milliseconds backoff;
  Clock::time_point retry_at{};
  bool header_check_needed = false, header_check_running = false;

  mutable std::mutex mutex; // guards what other threads read or write: below
  std::optional<protocol::View> latest_view;
  bool view_dirty = false;
  std::optional<protocol::ModelInfo> info;
  std::string error;
  ReceiverStats stats;
};

HttpSource::HttpSource(HttpSourceOptions options) : impl_(std::make_unique<Impl>(*this, std::move(options))) {}

HttpSource::~HttpSource() { stop(); }

void HttpSource::start() {
  Impl& s = *impl_;
  if (s.thread.joinable()) return;
  s.started = Clock::now();
  s.thread = std::thread([&s] { s.run(); });
}

void HttpSource::send_view(const protocol::View& view) {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->latest_view = view;
    impl_->view_dirty = true;
  }
  curl_multi_wakeup(impl_->multi);
}

void HttpSource::stop() {
  Impl& s = *impl_;
  if (!s.thread.joinable()) return;
  s.stopping = true;
  curl_multi_wakeup(s.multi);
  s.thread.join();
  ReceiverState expected = ReceiverState::connecting;
  state_.compare_exchange_strong(expected, ReceiverState::stopped);
  expected = ReceiverState::streaming;
  state_.compare_exchange_strong(expected, ReceiverState::stopped);
  queue_.notify();
}

std::string HttpSource::error() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->error;
}

std::optional<protocol::ModelInfo> HttpSource::model_info() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->info;
}

ReceiverStats HttpSource::stats() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

} // namespace dp::net
