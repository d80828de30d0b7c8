// PLY reader: header, then each element's instances as ASCII lines or binary
// records of either byte order.
#include "fan.hpp"

#include <dp/mesh_io.hpp>
#include <dp/text_scan.hpp>

#include <algorithm>
#include <bit>
#include <cstring>
#include <optional>

namespace dp {
namespace {

using text::byte_error;
using text::line_error;

enum class Format { ascii, binary_le, binary_be };
enum class Scalar { i8, u8, i16, u16, i32, u32, f32, f64 };

struct Property {
  std::string name;
  Scalar type = Scalar::f32;
  bool is_list = false;
  Scalar count_type = Scalar::u8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
  std::size_t body = 0; // byte offset of the first body byte
  int body_line = 0;    // lines before the body
};

std::optional<Scalar> scalar_named(std::string_view t) {
  if (t == "char" || t == "int8") return Scalar::i8;
  if (t == "uchar" || t == "uint8") return Scalar::u8;
  if (t == "short" || t == "int16") return Scalar::i16;
  if (t == "ushort" || t == "uint16") return Scalar::u16;
  if (t == "int" || t == "int32") return Scalar::i32;
  if (t == "uint" || t == "uint32") return Scalar::u32;
  if (t == "float" || t == "float32") return Scalar::f32;
  if (t == "double" || t == "float64") return Scalar::f64;
  return std::nullopt;
}

std::size_t scalar_size(Scalar s) {
  switch (s) {
  case Scalar::i8: case Scalar::u8: return 1;
  case Scalar::i16: case Scalar::u16: return 2;
  case Scalar::i32: case Scalar::u32: case Scalar::f32: return 4;
  case Scalar::f64: return 8;
  }
  return 1;
}

bool is_integer(Scalar s) { return s != Scalar::f32 && s != Scalar::f64; }

// One "property ..." line into the last element.
std::string parse_property(const std::vector<std::string_view>& t, Element& e) {
  Property p;
  if (t.size() == 5 && t[1] == "list") {
    const auto ct = scalar_named(t[2]), it = scalar_named(t[3]);
    if (!ct || !it) return "unknown type in list property";
    if (!is_integer(*ct)) return "a list count must be an integer type";
    p = Property{std::string(t[4]), *it, true, *ct};
  } else if (t.size() == 3) {
    const auto st = scalar_named(t[1]);
    if (!st) return "unknown property type '" + std::string(t[1]) + "'";
    p = Property{std::string(t[2]), *st, false, Scalar::u8};
  } else {
    return "expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'";
  }
  e.properties.push_back(p);
  return {};
}

// One header line after "ply"; sets done at end_header.
std::string header_line(const std::vector<std::string_view>& t, Header& h, bool& seen_format, bool& done) {
  if (t[0] == "comment" || t[0] == "obj_info") return {};
  if (t[0] == "format") {
    if (t.size() != 3 || t[2] != "1.0") return "expected 'format ascii|binary_little_endian|binary_big_endian 1.0'";
    if (t[1] == "ascii") h.format = Format::ascii;
    else if (t[1] == "binary_little_endian") h.format = Format::binary_le;
    else if (t[1] == "binary_big_endian") h.format = Format::binary_be;
    else return "unknown format '" + std::string(t[1]) + "'";
    seen_format = true;
    return {};
  }
  if (t[0] == "element") {
    std::uint64_t n = 0;
    if (t.size() != 3 || !text::parse_count(t[2], n)) return "expected 'element NAME COUNT'";
    h.elements.push_back(Element{std::string(t[1]), n, {}});
    return {};
  }
  if (t[0] == "property") {
    if (h.elements.empty()) return "property before any element";
    return parse_property(t, h.elements.back());
  }
  if (t[0] == "end_header") {
    if (!seen_format) return "end_header before a format line";
    done = true;
    return {};
  }
  return "unknown header keyword '" + std::string(t[0]) + "'";
}

Result<Header> parse_header(std::string_view bytes, std::string_view source) {
  if (bytes.substr(0, 4) != "ply\n" && bytes.substr(0, 5) != "ply\r\n")
    return byte_error(ErrorCode::bad_magic, source, 0, "not a PLY file (no 'ply' line)");
  text::LineReader lines(bytes);
  std::vector<std::string_view> t;
  lines.next(t, 0);
  Header h;
  bool seen_format = false, done = false;
  while (!done) {
    if (!lines.next(t, 0)) return make_error(ErrorCode::truncated, std::string(source) + ": header has no end_header");
    if (t.empty()) continue;
    if (std::string what = header_line(t, h, seen_format, done); !what.empty())
      return line_error(source, lines.line(), what);
  }
  // No newline after end_header puts the reader one past the end: clamp, so no offset exceeds the size.
  h.body = std::min(lines.offset(), bytes.size());
  h.body_line = lines.line();
  return h;
}

// Where the vertex and face data go while an element is read.
struct Targets {
  int x = -1, y = -1, z = -1, nx = -1, ny = -1, nz = -1; // property slots of the vertex element
  int faces = -1;                                        // list slot of the face element
};

Targets find_targets(const Element& e) {
  Targets t;
  for (int i = 0; i < static_cast<int>(e.properties.size()); ++i) {
    const Property& p = e.properties[static_cast<std::size_t>(i)];
    if (p.is_list) {
      if (p.name == "vertex_indices" || p.name == "vertex_index") t.faces = i;
      continue;
    }
    if (p.name == "x") t.x = i;
    if (p.name == "y") t.y = i;
    if (p.name == "z") t.z = i;
    if (p.name == "nx") t.nx = i;
    if (p.name == "ny") t.ny = i;
    if (p.name == "nz") t.nz = i;
  }
  return t;
}

// Reads the scalars of a body, ASCII or binary, remembering where it is.
class Body {
public:
  Body(std::string_view bytes, const Header& h, std::string_view source)
      : bytes_(bytes), format_(h.format), pos_(h.body), source_(source), lines_(bytes, h.body), line_base_(h.body_line) {}

  // ASCII: the next instance's line. Binary: nothing to do.
  std::optional<Error> begin_instance() {
    if (format_ != Format::ascii) return std::nullopt;
    if (!lines_.next_nonempty(tokens_, 0))
      return make_error(ErrorCode::truncated, std::string(source_) + ": body ends early (line " + std::to_string(line()) + ")");
    next_token_ = 0;
    return std::nullopt;
  }
  std::optional<Error> end_instance() {
    if (format_ == Format::ascii && next_token_ != tokens_.size())
      return line_error(source_, line(), "expected " + std::to_string(next_token_) + " values, got " + std::to_string(tokens_.size()));
    return std::nullopt;
  }
  std::optional<Error> read(Scalar s, double& out) {
    return format_ == Format::ascii ? read_text(s, out) : read_binary(s, out);
  }
  std::size_t bytes_left() const {
    return format_ == Format::ascii ? lines_.bytes_left() : bytes_.size() - pos_;
  }
  std::optional<Error> trailing() const {
    if (format_ != Format::ascii && pos_ != bytes_.size())
      return byte_error(ErrorCode::corrupt, source_, pos_, std::to_string(bytes_.size() - pos_) + " bytes after the last element");
    return std::nullopt;
  }
  int line() const { return line_base_ + lines_.line(); }
  std::size_t offset() const { return pos_; }
  bool ascii() const { return format_ == Format::ascii; }

private:
  std::optional<Error> read_text(Scalar s, double& out) {
    if (next_token_ >= tokens_.size()) return line_error(source_, line(), "too few values on the line");
    const std::string_view tok = tokens_[next_token_++];
    if (!text::parse_finite(tok, out)) return line_error(source_, line(), "'" + std::string(tok) + "' is not a finite number");
    if (is_integer(s) && out != std::floor(out)) return line_error(source_, line(), "'" + std::string(tok) + "' is not an integer");
    return std::nullopt;
  }
  std::optional<Error> read_binary(Scalar s, double& out);

  std::string_view bytes_;
  Format format_;
  std::size_t pos_;
  std::string_view source_;
  text::LineReader lines_;
  int line_base_;
  std::vector<std::string_view> tokens_;
  std::size_t next_token_ = 0;
};

template <class T>
T load(const char* p, bool big) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (big != (std::endian::native == std::endian::big))
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

std::optional<Error> Body::read_binary(Scalar s, double& out) {
  const std::size_t n = scalar_size(s);
  if (bytes_.size() - pos_ < n) return byte_error(ErrorCode::truncated, source_, pos_, "file ends inside a value");
  const char* p = bytes_.data() + pos_;
  const bool big = format_ == Format::binary_be;
  switch (s) {
  case Scalar::i8: out = static_cast<std::int8_t>(*p); break;
  case Scalar::u8: out = static_cast<std::uint8_t>(*p); break;
  case Scalar::i16: out = load<std::int16_t>(p, big); break;
  case Scalar::u16: out = load<std::uint16_t>(p, big); break;
  case Scalar::i32: out = load<std::int32_t>(p, big); break;
  case Scalar::u32: out = load<std::uint32_t>(p, big); break;
  case Scalar::f32: out = load<float>(p, big); break;
  case Scalar::f64: out = load<double>(p, big); break;
  }
  if (!std::isfinite(out)) return byte_error(ErrorCode::non_finite, source_, pos_, "value is not finite");
  pos_ += n;
  return std::nullopt;
}

// The fewest bytes (binary) or lines (ASCII) one instance can take.
std::size_t min_instance_size(const Element& e, bool ascii) {
  if (ascii) return 2;
  std::size_t n = 0;
  for (const Property& p : e.properties) n += scalar_size(p.is_list ? p.count_type : p.type);
  return n;
}

struct ReadState {
  PointSet set;
  std::vector<std::int64_t> polygon;
};

// One instance of element e.
std::optional<Error> read_instance(Body& body, const Element& e, const Targets& t, bool is_vertex, ReadState& st,
                                   std::string_view source) {
  if (auto err = body.begin_instance()) return err;
  glm::dvec3 pos{0.0}, nor{0.0};
  for (int i = 0; i < static_cast<int>(e.properties.size()); ++i) {
    const Property& p = e.properties[static_cast<std::size_t>(i)];
    double v = 0;
    const std::size_t at = body.offset();
    if (auto err = body.read(p.is_list ? p.count_type : p.type, v)) return err;
    if (!p.is_list) {
      if (is_vertex) {
        if (i == t.x) pos.x = v; else if (i == t.y) pos.y = v; else if (i == t.z) pos.z = v;
        else if (i == t.nx) nor.x = v; else if (i == t.ny) nor.y = v; else if (i == t.nz) nor.z = v;
      }
      continue;
    }
    if (v < 0 || v > static_cast<double>(body.bytes_left()))
      return body.ascii() ? line_error(source, body.line(), "list length " + std::to_string(v) + " is impossible")
                          : byte_error(ErrorCode::out_of_range, source, at, "list length " + std::to_string(v) + " is impossible");
    const auto len = static_cast<std::size_t>(v);
    const bool keep = !is_vertex && i == t.faces;
    if (keep) st.polygon.clear();
    for (std::size_t k = 0; k < len; ++k) {
      double idx = 0;
      if (auto err = body.read(p.type, idx)) return err;
      if (keep) st.polygon.push_back(idx >= -1e18 && idx <= 1e18 ? static_cast<std::int64_t>(idx) : -1);
    }
    if (keep) {
      if (std::string what = mesh_detail::add_polygon(st.set, st.polygon); !what.empty())
        return body.ascii() ? line_error(source, body.line(), what) : byte_error(ErrorCode::out_of_range, source, at, what);
    }
  }
  if (auto err = body.end_instance()) return err;
  if (is_vertex) {
    st.set.positions.push_back(pos);
    if (t.nx >= 0 && t.ny >= 0 && t.nz >= 0) st.set.normals.push_back(nor);
  }
  return std::nullopt;
}

std::optional<Error> read_element(Body& body, const Element& e, ReadState& st, std::string_view source) {
  const Targets t = find_targets(e);
  const bool is_vertex = e.name == "vertex";
  if (is_vertex && (t.x < 0 || t.y < 0 || t.z < 0))
    return make_error(ErrorCode::parse, std::string(source) + ": element vertex has no x, y and z properties");
  if (e.name == "face" && t.faces < 0)
    return make_error(ErrorCode::parse, std::string(source) + ": element face has no vertex_indices list");
  const std::size_t min = min_instance_size(e, body.ascii());
  if (min == 0) {
    if (e.count > 0)
      return make_error(ErrorCode::parse, std::string(source) + ": element " + e.name + " has no properties");
    return std::nullopt; // no properties and no instances: nothing to read
  }
  if (e.count > body.bytes_left() / min || (is_vertex && e.count > 0xFFFFFFFFull))
    return make_error(ErrorCode::truncated, std::string(source) + ": element " + e.name + " promises " +
                                                std::to_string(e.count) + " instances, more than the file holds");
  if (is_vertex) st.set.positions.reserve(e.count);
  for (std::uint64_t i = 0; i < e.count; ++i)
    if (auto err = read_instance(body, e, t, is_vertex, st, source)) return err;
  return std::nullopt;
}

} // namespace

Result<PointSet> parse_ply(std::string_view bytes, std::string_view source) {
  Result<Header> header = parse_header(bytes, source);
  if (!header) return header.error();
  const Header& h = header.value();
  bool vertex_seen = false;
  for (const Element& e : h.elements) {
    if (e.name == "face" && !vertex_seen)
      return make_error(ErrorCode::parse, std::string(source) + ": element face comes before element vertex");
    // A second vertex element could differ in its normals (one normal per point
    // or none) and would renumber the face indices: refused, not merged.
    if (e.name == "vertex" && vertex_seen)
      return make_error(ErrorCode::parse, std::string(source) + ": more than one element vertex");
    vertex_seen = vertex_seen || e.name == "vertex";
  }
  if (!vertex_seen) return make_error(ErrorCode::parse, std::string(source) + ": no vertex element");
  Body body(bytes, h, source);
  ReadState st;
  for (const Element& e : h.elements)
    if (auto err = read_element(body, e, st, source)) return *err;
  if (auto err = body.trailing()) return *err;
  return std::move(st.set);
}

} // namespace dp
