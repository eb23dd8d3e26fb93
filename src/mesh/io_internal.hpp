// Helpers shared by the mesh readers and writers (src/mesh/io_*.cpp); not part of the public API.
// Errors go through the fail_* functions so every message has the same "file:line: defect" or
// "file: byte N: defect" shape.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "ricci/mesh/io.hpp"

namespace ricci::io_detail {

[[noreturn]] void fail(std::string_view name, std::string_view message);
[[noreturn]] void fail_at_line(std::string_view name, std::size_t line, std::string_view message);
[[noreturn]] void fail_at_byte(std::string_view name, std::size_t offset, std::string_view message);

// The whole file; throws IOError naming the path and the system's reason.
std::vector<char> load_file(const std::filesystem::path& path);

// A token for an error message: cut short and with unprintable bytes escaped, since the token
// may be binary garbage.
std::string quoted(std::string_view token);

enum class NumberStatus { ok, missing, not_a_number, out_of_range };
// The whole token must be the number (a leading '+' is allowed); "nan" and "inf" parse, so the
// caller can say the coordinate is not finite rather than not a number.
NumberStatus parse_double(std::string_view token, double& out);
NumberStatus parse_int(std::string_view token, long long& out);

bool is_finite(const Vec3& p);

// Skips a UTF-8 byte order mark, which some editors put in front of text files.
std::span<const char> strip_bom(std::span<const char> data);

// Whitespace-separated tokens of a text buffer with line numbers for error messages. Tokens
// never span lines; '#' starts a comment to the end of the line when comments are enabled.
class TextCursor {
 public:
  TextCursor(std::span<const char> data, std::string_view name, bool hash_comments);

  // The next token, crossing line ends and comments; empty at the end of the data.
  std::string_view next_token();
  // The next token on the current line; empty at the end of the line.
  std::string_view next_token_in_line();
  // Moves to the start of the next line.
  void skip_line();

  // Parses next_token() (or next_token_in_line()) as a number. `what` names the value in the
  // error when it is missing or not a number: a string, or a callable returning one so the hot
  // path formats nothing.
  template <typename What>
  double read_double(const What& what, bool in_line = false) {
    std::string_view token = in_line ? next_token_in_line() : next_token();
    double value = 0;
    const NumberStatus status = token.empty() ? NumberStatus::missing : parse_double(token, value);
    if (status != NumberStatus::ok) fail_number(status, token, describe(what), in_line);
    return value;
  }
  template <typename What>
  long long read_int(const What& what, bool in_line = false) {
    std::string_view token = in_line ? next_token_in_line() : next_token();
    long long value = 0;
    const NumberStatus status = token.empty() ? NumberStatus::missing : parse_int(token, value);
    if (status != NumberStatus::ok) fail_number(status, token, describe(what), in_line);
    return value;
  }
  [[noreturn]] void fail_number(NumberStatus status, std::string_view token, std::string_view what,
                                bool in_line) const;

  std::size_t line() const { return line_; }
  std::size_t offset() const { return static_cast<std::size_t>(p_ - begin_); }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  std::string_view name() const { return name_; }
  [[noreturn]] void fail(std::string_view message) const;

 private:
  template <typename What>
  static std::string describe(const What& what) {
    if constexpr (std::is_invocable_v<What>) {
      return what();
    } else {
      return std::string(what);
    }
  }
  void skip_blanks();  // spaces, tabs, CR and (if enabled) a comment, not the line end

  const char* begin_;
  const char* p_;
  const char* end_;
  std::string_view name_;
  std::size_t line_ = 1;
  bool hash_comments_;
};

// Reads fixed-size little- or big-endian values from a binary buffer, failing with the byte
// offset when the data runs out.
class BinaryCursor {
 public:
  BinaryCursor(std::span<const char> data, std::size_t offset, std::string_view name,
               bool big_endian);

  template <typename T>
  T read() {
    T value;
    std::memcpy(&value, p_, sizeof(T));
    p_ += sizeof(T);
    if (swap_) value = byteswap(value);
    return value;
  }
  // True when `bytes` more bytes are there; the caller then reads them with read().
  bool has(std::size_t bytes) const { return bytes <= remaining(); }
  void skip(std::size_t bytes) { p_ += bytes; }

  std::size_t offset() const { return static_cast<std::size_t>(p_ - begin_); }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  [[noreturn]] void fail(std::string_view message) const;

 private:
  template <typename T>
  static T byteswap(T value) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    std::memcpy(&value, bytes, sizeof(T));
    return value;
  }

  const char* begin_;
  const char* p_;
  const char* end_;
  std::string_view name_;
  bool swap_;
};

// Splits polygons into triangle fans from their first vertex as they are read, so a polygon is
// never stored, and counts what it did for the note.
class FanTriangulator {
 public:
  explicit FanTriangulator(std::vector<Triangle>& triangles) : triangles_(triangles) {}
  void begin_polygon() { count_ = 0; }
  void add_vertex(int vertex) {
    if (count_ == 0) {
      first_ = vertex;
    } else if (count_ >= 2) {
      triangles_.push_back({first_, previous_, vertex});
    }
    previous_ = vertex;
    ++count_;
  }
  // Call after the polygon's last vertex (the caller has checked it has at least three).
  void end_polygon() {
    if (count_ > 3) ++sizes_[count_];
  }
  std::size_t polygons_triangulated() const;
  // "fan-triangulated 784 polygons (4-gons: 784)", empty when there were none.
  std::string note() const;

 private:
  std::vector<Triangle>& triangles_;
  std::map<std::size_t, std::size_t> sizes_;  // polygon size -> count, sizes > 3 only
  std::size_t count_ = 0;
  int first_ = 0;
  int previous_ = 0;
};

// Checks what every reader must produce (at least one face) and fills in the bookkeeping.
void finish(ReadResult& result, const FanTriangulator& fans, std::string_view name);

}  // namespace ricci::io_detail
