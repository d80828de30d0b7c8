// Writes the generated seed corpora into DIR/<target>/ (argv[1]), in each
// fuzz target's input format: model_bpt and model_obj (the built-in models
// written as .bpt and as OBJ Bezier surfaces), chunk_decoder (valid chunks of
// every fuzzed codec), store (whole small stores, as they are and marked for
// resealing) and session (client conversations, framed by the target and as
// raw bytes).
// Seeds that are easier to write by hand are committed in tests/fuzz/corpus_*.
#include <dp/camera.hpp>
#include <dp/clip_table.hpp>
#include <dp/codec.hpp>
#include <dp/model_io.hpp>
#include <dp/protocol/messages.hpp>
#include <dp/sampling.hpp>
#include <dp/hierarchy.hpp>
#include <dp/store_builder.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Bytes = std::vector<std::uint8_t>;

int g_written = 0;

void write_seed(const std::filesystem::path& dir, const std::string& name, const Bytes& bytes) {
  std::filesystem::create_directories(dir);
  std::ofstream f(dir / name, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  if (!f) {
    std::fprintf(stderr, "dp_fuzz_seeds: cannot write %s\n", (dir / name).c_str());
    std::exit(1);
  }
  ++g_written;
}

dp::SampledModel sampled(const char* model, int grid) {
  dp::SamplingParams params;
  params.grid = grid;
  dp::Result<dp::SampledModel> s = dp::sample_model(dp::builtin_model(model).value(), params);
  if (!s) {
    std::fprintf(stderr, "dp_fuzz_seeds: %s\n", s.error().describe().c_str());
    std::exit(1);
  }
  return std::move(s.value());
}

template <class T> T checked(dp::Result<T> r, const std::string& what) {
  if (!r) {
    std::fprintf(stderr, "dp_fuzz_seeds: %s: %s\n", what.c_str(), r.error().describe().c_str());
    std::exit(1);
  }
  return std::move(r.value());
}

Bytes text_bytes(const std::ostringstream& text) {
  const std::string s = text.str();
  return Bytes(s.begin(), s.end());
}

// The built-in models are .bpt files (Bezier, w = 1): written back out as .bpt
// (u index slowest) and as OBJ (control vertices u fastest, per the OBJ spec).
void model_seeds(const std::filesystem::path& bpt_dir, const std::filesystem::path& obj_dir) {
  for (const std::string& name : dp::builtin_model_names()) {
    const dp::Model model = checked(dp::builtin_model(name), name);
    std::ostringstream bpt, obj;
    bpt.precision(17);
    obj.precision(17);
    bpt << model.patches.size() << "\n";
    int base = 1;
    for (const dp::Patch& p : model.patches) {
      bpt << p.degree_u << " " << p.degree_v << "\n";
      for (const glm::dvec4& c : p.control) bpt << c.x << " " << c.y << " " << c.z << "\n";
      for (int j = 0; j < p.count_v; ++j)
        for (int i = 0; i < p.count_u; ++i) {
          const glm::dvec4& c = p.control[std::size_t(i * p.count_v + j)];
          obj << "v " << c.x << " " << c.y << " " << c.z << "\n";
        }
      obj << "cstype bezier\ndeg " << p.degree_u << " " << p.degree_v << "\nsurf 0 1 0 1";
      for (int k = 0; k < p.count_u * p.count_v; ++k) obj << " " << base + k;
      obj << "\nparm u 0 1\nparm v 0 1\nend\n";
      base += p.count_u * p.count_v;
    }
    write_seed(bpt_dir, name + ".bpt", text_bytes(bpt));
    write_seed(obj_dir, name + ".obj", text_bytes(obj));
  }
}

void chunk_decoder_seeds(const std::filesystem::path& dir) {
  // In fuzz_chunk_decoder's selector order.
  const dp::Codec codecs[] = {dp::Codec::raw, dp::Codec::dpq, dp::Codec::meshopt, dp::Codec::dpq_fast};
  for (const char* model : {"teapot", "sphere8", "geomdl_surface01"})
    for (int grid : {2, 5, 9, 30}) // 30: dense enough for dpq's row predictors
      for (int c = 0; c < 4; ++c) {
        const dp::SampledModel s = sampled(model, grid);
        dp::StoreHeader header;
        header.codec = codecs[c];
        header.epsilon = 0.1;
        header.delta = 0.05;
        header.bounds_min = s.patch_first.empty() ? glm::dvec3(0.0) : glm::dvec3(-2.0);
        header.bounds_max = glm::dvec3(2.0);
        if (dp::codec_has_dpq_params(header.codec)) header.dpq = dp::dpq_params_for(4.0);
        const std::span<const dp::DifferentialPoint> chunk(s.dps.data(), s.patch_first[1]);
        // The codec's bytes alone (store 1.3), and at grid 9 also with the clip side table (1.4, selector bit 7).
        for (const bool clip_table : {false, true}) {
          if (clip_table && grid != 9) continue;
          header.version_minor = clip_table ? dp::k_clip_table_store_minor : std::uint16_t(dp::k_clip_table_store_minor - 1);
          const std::string name = std::string(model) + "_" + std::to_string(grid) + "_" + dp::codec_name(codecs[c]) +
                                   (clip_table ? "_clip_table" : "");
          const Bytes payload = checked(dp::encode_chunk_payload(header, chunk), name);
          Bytes seed = {std::uint8_t(c | (clip_table ? 0x80 : 0)), std::uint8_t(chunk.size() & 0xFF), std::uint8_t(chunk.size() >> 8)};
          seed.insert(seed.end(), payload.begin(), payload.end());
          write_seed(dir, name, seed);
        }
      }
}

void store_seeds(const std::filesystem::path& dir) {
  for (const char* model : {"sphere8", "teapot"})
    for (dp::Codec codec : {dp::Codec::raw, dp::Codec::dpq, dp::Codec::meshopt, dp::Codec::dpq_fast}) {
      const std::string name = std::string(model) + "_" + dp::codec_name(codec);
      const dp::StoreContents contents = checked(dp::build_store_contents(sampled(model, 2), model, codec), name);
      const Bytes file = checked(dp::serialize_store(contents), name);
      for (std::uint8_t reseal : {0, 1}) {
        Bytes seed = {reseal};
        seed.insert(seed.end(), file.begin(), file.end());
        write_seed(dir, name + (reseal ? "_reseal" : ""), seed);
      }
    }
  // Hierarchies (format 1.3): a small patch model's levels and a patch-free
  // DP set's, so mutations reach the node table's rules; and a 1.2 store.
  dp::HierarchyParams params;
  params.target_node_dps = 16;
  params.max_node_dps = 32;
  params.levels = 3;
  params.min_sampling_grid = 2;
  params.check_grid_multiple = 1;
  dp::SamplingParams sp;
  sp.grid = 8;
  const dp::Hierarchy patches =
      checked(dp::build_patch_hierarchy(dp::builtin_model("sphere8").value(), sp, {}, params), "sphere8 hierarchy");
  const dp::SampledModel cloud = sampled("sphere8", 4);
  const dp::Hierarchy points = checked(
      dp::build_dp_set_hierarchy(cloud.dps, cloud.epsilon, cloud.delta, cloud.origin, params), "dp set hierarchy");
  for (const auto& [name, h] : {std::pair{"sphere8_levels", &patches}, std::pair{"dp_set_levels", &points}})
    for (dp::Codec codec : {dp::Codec::raw, dp::Codec::dpq}) {
      const Bytes file = checked(dp::serialize_store(checked(dp::hierarchy_store_contents(*h, "h", codec), name)), name);
      Bytes seed = {1};
      seed.insert(seed.end(), file.begin(), file.end());
      write_seed(dir, std::string(name) + "_" + dp::codec_name(codec) + "_reseal", seed);
    }
  dp::StoreContents old = checked(dp::build_store_contents(sampled("sphere8", 2), "sphere8", dp::Codec::dpq), "1.2");
  old.header.version_minor = 2;
  const Bytes file = checked(dp::serialize_store(old), "1.2");
  Bytes seed = {1};
  seed.insert(seed.end(), file.begin(), file.end());
  write_seed(dir, "sphere8_dpq_format12_reseal", seed);
}

// fuzz_session's framed mode: type, 16-bit length, payload (the frame around
// it is added by the target); and its raw mode: the frames as they are.
void session_seed(const std::filesystem::path& dir, const std::string& name,
                  const std::vector<dp::protocol::Message>& conversation) {
  Bytes framed = {0x00}, raw = {0x80}; // reads of 61 bytes: the session streams between them
  for (const dp::protocol::Message& m : conversation) {
    const Bytes frame = dp::protocol::encode(m);
    raw.insert(raw.end(), frame.begin(), frame.end());
    const std::size_t n = frame.size() - dp::protocol::k_frame_overhead_bytes;
    framed.push_back(std::uint8_t(dp::protocol::message_type(m)));
    framed.push_back(std::uint8_t(n & 0xFF));
    framed.push_back(std::uint8_t(n >> 8));
    framed.insert(framed.end(), frame.begin() + dp::protocol::k_frame_header_bytes,
                  frame.begin() + dp::protocol::k_frame_header_bytes + n);
  }
  write_seed(dir, name + "_framed", framed);
  write_seed(dir, name + "_raw", raw);
}

void session_seeds(const std::filesystem::path& dir) {
  using namespace dp::protocol;
  const Hello hello{k_protocol_major, k_protocol_minor, 1u << 16, "seed", "", {}};
  View front;
  front.sequence = 1;
  front.viewport_width = front.viewport_height = 256;
  dp::camera_for_view("front", glm::dvec3(-1.0), glm::dvec3(1.0), 1.0, front.camera);
  View prefetch = front;
  prefetch.sequence = 2;
  prefetch.flags = k_view_prefetch;
  session_seed(dir, "stream_all", {hello, ListModels{}, OpenModel{"sphere8", {}}, prefetch, Bye{"done"}});
  session_seed(dir, "views_and_cancel", {hello, OpenModel{"nothing", {}}, OpenModel{"sphere8", {0, 3}}, front,
                                         Cancel{{2}}, Cancel{{}}, prefetch, ListModels{}});
  // Protocol 4.1: nodes dropped by the client, sent again by the next View.
  session_seed(dir, "views_and_dropped", {hello, OpenModel{"sphere8", {}}, front, Dropped{{0, 2, 999}}, Dropped{{}},
                                          front, Bye{"done"}});
  session_seed(dir, "before_hello", {ListModels{}, hello});
  session_seed(dir, "bad_version", {Hello{k_protocol_major + 1, 0, 1u << 16, "future", "", {}}});
  session_seed(dir, "view_before_open", {hello, front});
  session_seed(dir, "open_twice", {hello, OpenModel{"sphere8", {}}, OpenModel{"sphere8", {}}});
  // A token this server (none needed) ignores, and a Hello of the previous major version.
  session_seed(dir, "hello_with_token", {Hello{k_protocol_major, k_protocol_minor, 1u << 16, "seed", "a-T0ken", {}},
                                         OpenModel{"sphere8", {}}, prefetch, Bye{"done"}});
  session_seed(dir, "previous_version", {Hello{k_protocol_major - 1, 0, 1u << 16, "old", "", {}}, ListModels{}});
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: dp_fuzz_seeds DIR\n");
    return 1;
  }
  const std::filesystem::path dir = argv[1];
  model_seeds(dir / "model_bpt", dir / "model_obj");
  chunk_decoder_seeds(dir / "chunk_decoder");
  store_seeds(dir / "store");
  session_seeds(dir / "session");
  std::printf("dp_fuzz_seeds: %d seeds in %s\n", g_written, argv[1]);
  return 0;
}
