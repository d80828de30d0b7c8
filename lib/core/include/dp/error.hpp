// Named error codes and a small result type shared by every dpstream library.
//
// Every failure is an ErrorCode plus a human-readable message that names the
// input (file, line, chunk, field) and what is wrong. Nothing here throws.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <variant>

namespace dp {

enum class ErrorCode : std::uint16_t {
  ok = 0,
  io,                  // open, read, write, rename, mmap failed
  parse,               // malformed text input (model files)
  non_finite,          // NaN or Inf where a finite number is required
  invalid_argument,    // a parameter out of its documented range
  degenerate,          // geometry that cannot be given a finite frame
  bad_magic,           // not a file or frame of ours
  unsupported_version, // a format version this build cannot read
  truncated,           // fewer bytes than a length field promises
  out_of_range,        // an offset, length or count outside its bounds
  checksum_mismatch,   // stored and computed checksums differ
  unknown_codec,       // codec id this build does not know
  corrupt,             // internally inconsistent data
  unknown_type,        // a message or record type this build does not know
  too_large,           // a length over the limit the reader enforces
};

// A stable lowercase name for the code, e.g. "checksum_mismatch".
const char* error_code_name(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::ok;
  std::string message;

  // "checksum_mismatch: teapot.dps: chunk 7 ..."
  std::string describe() const;
};

// Either a value or an Error. Deliberately minimal: check ok(), then value().
template <class T>
class Result {
public:
  Result(T value) : data_(std::move(value)) {}
  Result(Error error) : data_(std::move(error)) {}

  bool ok() const { return data_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(data_); }
  const T& value() const& { return std::get<0>(data_); }
  T&& value() && { return std::get<0>(std::move(data_)); }
  const Error& error() const { return std::get<1>(data_); }

private:
  std::variant<T, Error> data_;
};

// Result<void>: success or an Error.
class Status {
public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}
  bool ok() const { return error_.code == ErrorCode::ok; }
  explicit operator bool() const { return ok(); }
  const Error& error() const { return error_; }

private:
  Error error_;
};

inline Error make_error(ErrorCode code, std::string message) {
  return Error{code, std::move(message)};
}

} // namespace dp
