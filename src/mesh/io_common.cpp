#include <fmt/format.h>

#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <system_error>

#include "io_internal.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"

namespace ricci {

namespace io_detail {

void fail(std::string_view name, std::string_view message) {
  throw FormatError(fmt::format("{}: {}", name, message));
}

void fail_at_line(std::string_view name, std::size_t line, std::string_view message) {
  throw FormatError(fmt::format("{}:{}: {}", name, line, message));
}

void fail_at_byte(std::string_view name, std::size_t offset, std::string_view message) {
  throw FormatError(fmt::format("{}: byte {}: {}", name, offset, message));
}

std::vector<char> load_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw FormatError(fmt::format("{}: cannot read: it is a directory", path.string()));
  }
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) {
    throw FormatError(fmt::format("{}: cannot read: not a regular file", path.string()));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IOError(fmt::format("{}: cannot open: {}", path.string(), std::strerror(errno)));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) {
    throw IOError(
        fmt::format("{}: cannot determine the size: {}", path.string(), std::strerror(errno)));
  }
  in.seekg(0, std::ios::beg);
  std::vector<char> data(static_cast<std::size_t>(size));
  if (!in.read(data.data(), size)) {
    throw IOError(fmt::format("{}: cannot read: {}", path.string(), std::strerror(errno)));
  }
  return data;
}

std::string quoted(std::string_view token) {
  constexpr std::size_t max_shown = 32;
  std::string out = "'";
  for (std::size_t i = 0; i < token.size() && i < max_shown; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += fmt::format("\\x{:02x}", c);
    }
  }
  if (token.size() > max_shown) out += "...";
  out += "'";
  return out;
}

namespace {

// from_chars rejects the '+' that some writers emit; a lone "+" must still fail.
template <class T>
NumberStatus parse_number(std::string_view token, T& out) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-') token.remove_prefix(1);
  const char* last = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), last, out);
  if (ec == std::errc::result_out_of_range) return NumberStatus::out_of_range;
  if (ec != std::errc() || ptr != last || token.empty()) return NumberStatus::not_a_number;
  return NumberStatus::ok;
}

}  // namespace

NumberStatus parse_double(std::string_view token, double& out) { return parse_number(token, out); }
NumberStatus parse_int(std::string_view token, long long& out) { return parse_number(token, out); }

bool is_finite(const Vec3& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

std::span<const char> strip_bom(std::span<const char> data) {
  if (data.size() >= 3 && static_cast<unsigned char>(data[0]) == 0xef &&
      static_cast<unsigned char>(data[1]) == 0xbb && static_cast<unsigned char>(data[2]) == 0xbf) {
    return data.subspan(3);
  }
  return data;
}

TextCursor::TextCursor(std::span<const char> data, std::string_view name, bool hash_comments)
    : begin_(data.data()),
      p_(data.data()),
      end_(data.data() + data.size()),
      name_(name),
      hash_comments_(hash_comments) {}

void TextCursor::skip_blanks() {
  while (p_ != end_) {
    const char c = *p_;
    if (c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f') {
      ++p_;
    } else if (c == '#' && hash_comments_) {
      const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
      p_ = nl ? static_cast<const char*>(nl) : end_;
    } else {
      return;
    }
  }
}

std::string_view TextCursor::next_token_in_line() {
  skip_blanks();
  const char* start = p_;
  while (p_ != end_) {
    const char c = *p_;
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f') break;
    if (c == '#' && hash_comments_) break;
    ++p_;
  }
  return {start, static_cast<std::size_t>(p_ - start)};
}

std::string_view TextCursor::next_token() {
  for (;;) {
    skip_blanks();
    if (p_ == end_) return {};
    if (*p_ != '\n') return next_token_in_line();
    ++p_;
    ++line_;
  }
}

void TextCursor::skip_line() {
  const void* nl = std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_));
  if (nl) {
    p_ = static_cast<const char*>(nl) + 1;
    ++line_;
  } else {
    p_ = end_;
  }
}

void TextCursor::fail_number(NumberStatus status, std::string_view token, std::string_view what,
                             bool in_line) const {
  switch (status) {
    case NumberStatus::missing:
      fail(fmt::format("{} ends where the {} was expected", in_line ? "line" : "file", what));
    case NumberStatus::out_of_range:
      fail(fmt::format("{} {} is out of range", what, quoted(token)));
    case NumberStatus::not_a_number:
    case NumberStatus::ok:
      break;
  }
  fail(fmt::format("{} is not a number: {}", what, quoted(token)));
}

void TextCursor::fail(std::string_view message) const {
  fail_at_line(name_, line_, message);
}

BinaryCursor::BinaryCursor(std::span<const char> data, std::size_t offset, std::string_view name,
                           bool big_endian)
    : begin_(data.data()),
      p_(data.data() + offset),
      end_(data.data() + data.size()),
      name_(name),
      swap_(big_endian != (std::endian::native == std::endian::big)) {}

void BinaryCursor::fail(std::string_view message) const {
  fail_at_byte(name_, offset(), message);
}

std::size_t FanTriangulator::polygons_triangulated() const {
  std::size_t total = 0;
  for (const auto& [size, count] : sizes_) total += count;
  return total;
}

std::string FanTriangulator::note() const {
  if (sizes_.empty()) return {};
  std::string detail;
  for (const auto& [size, count] : sizes_) {
    if (!detail.empty()) detail += ", ";
    detail += fmt::format("{}-gons: {}", size, count);
  }
  return fmt::format("fan-triangulated {} polygons ({})", polygons_triangulated(), detail);
}

void finish(ReadResult& result, const FanTriangulator& fans, std::string_view name) {
  if (result.mesh.triangles.empty()) fail(name, "no faces");
  result.polygons_triangulated = fans.polygons_triangulated();
  if (std::string note = fans.note(); !note.empty()) result.notes.push_back(std::move(note));
}

}  // namespace io_detail

const char* to_string(MeshFormat format) {
  switch (format) {
    case MeshFormat::obj:
      return "obj";
    case MeshFormat::off:
      return "off";
    case MeshFormat::ply:
      return "ply";
    case MeshFormat::stl:
      return "stl";
  }
  return "unknown";
}

MeshFormat format_from_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  if (ext == ".obj") return MeshFormat::obj;
  if (ext == ".off") return MeshFormat::off;
  if (ext == ".ply") return MeshFormat::ply;
  if (ext == ".stl") return MeshFormat::stl;
  throw FormatError(
      fmt::format("{}: unknown mesh file extension {} (supported: .obj, .off, .ply, .stl)",
                  path.string(), ext.empty() ? std::string("(none)") : io_detail::quoted(ext)));
}

ReadResult read_mesh_data(std::span<const char> data, MeshFormat format, std::string_view name) {
  switch (format) {
    case MeshFormat::obj:
      return read_obj(data, name);
    case MeshFormat::off:
      return read_off(data, name);
    case MeshFormat::ply:
      return read_ply(data, name);
    case MeshFormat::stl:
      return read_stl(data, name);
  }
  io_detail::fail(name, "unknown mesh format");
}

ReadResult read_mesh(const std::filesystem::path& path) {
  const MeshFormat format = format_from_extension(path);
  const std::vector<char> data = io_detail::load_file(path);
  return read_mesh_data(data, format, path.string());
}

}  // namespace ricci
