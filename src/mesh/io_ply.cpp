// Stanford PLY, ASCII and binary of either byte order. Only vertex x/y/z, face vertex index lists
// and tristrips are used; every other property and element is read past (binary records are
// walked, lists included) so the data after them stays aligned.
#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <optional>

#include "io_internal.hpp"
#include "ricci/error.hpp"
#include "ricci/mesh/io.hpp"

namespace ricci {

namespace {

using io_detail::BinaryCursor;
using io_detail::FanTriangulator;
using io_detail::NumberStatus;
using io_detail::TextCursor;

enum class PlyType { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

std::optional<PlyType> parse_type(std::string_view name) {
  if (name == "char" || name == "int8") return PlyType::int8;
  if (name == "uchar" || name == "uint8") return PlyType::uint8;
  if (name == "short" || name == "int16") return PlyType::int16;
  if (name == "ushort" || name == "uint16") return PlyType::uint16;
  if (name == "int" || name == "int32") return PlyType::int32;
  if (name == "uint" || name == "uint32") return PlyType::uint32;
  if (name == "float" || name == "float32") return PlyType::float32;
  if (name == "double" || name == "float64") return PlyType::float64;
  return std::nullopt;
}

std::size_t type_size(PlyType type) {
  switch (type) {
    case PlyType::int8:
    case PlyType::uint8:
      return 1;
    case PlyType::int16:
    case PlyType::uint16:
      return 2;
    case PlyType::int32:
    case PlyType::uint32:
    case PlyType::float32:
      return 4;
    case PlyType::float64:
      return 8;
  }
  return 0;
}

bool is_integer(PlyType type) {
  return type != PlyType::float32 && type != PlyType::float64;
}

// What the reader does with a property.
enum class Role { skip, x, y, z, indices };

struct Property {
  std::string name;
  PlyType type = PlyType::float32;  // the item type for a list
  bool is_list = false;
  PlyType count_type = PlyType::uint8;
  Role role = Role::skip;
};

enum class Kind { other, vertex, face, tristrips };

struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> properties;
  std::size_t line = 0;
  Kind kind = Kind::other;
};

enum class Encoding { ascii, binary_little_endian, binary_big_endian };

struct Header {
  Encoding encoding = Encoding::ascii;
  std::vector<Element> elements;
  std::size_t data_offset = 0;
};

Header parse_header(TextCursor& cursor) {
  Header header;
  if (cursor.next_token_in_line() != "ply") {
    cursor.fail("not a PLY file: the first line is not 'ply'");
  }
  cursor.skip_line();
  bool has_format = false;
  for (;;) {
    if (cursor.remaining() == 0) cursor.fail("file ends inside the header (no end_header line)");
    const std::string_view keyword = cursor.next_token_in_line();
    if (keyword.empty() || keyword == "comment" || keyword == "obj_info") {
      cursor.skip_line();
      continue;
    }
    if (keyword == "end_header") {
      if (!has_format) cursor.fail("header has no format line");
      cursor.skip_line();
      header.data_offset = cursor.offset();
      return header;
    }
    if (keyword == "format") {
      const std::string_view encoding = cursor.next_token_in_line();
      if (encoding == "ascii") {
        header.encoding = Encoding::ascii;
      } else if (encoding == "binary_little_endian") {
        header.encoding = Encoding::binary_little_endian;
      } else if (encoding == "binary_big_endian") {
        header.encoding = Encoding::binary_big_endian;
      } else {
        cursor.fail(fmt::format(
            "unknown format {} (expected ascii, binary_little_endian or binary_big_endian)",
            io_detail::quoted(encoding)));
      }
      if (const std::string_view version = cursor.next_token_in_line();
          version != "1.0" && version != "1") {
        cursor.fail(fmt::format("unsupported PLY version {}", io_detail::quoted(version)));
      }
      has_format = true;
    } else if (keyword == "element") {
      Element element;
      element.name = std::string(cursor.next_token_in_line());
      element.line = cursor.line();
      if (element.name.empty()) cursor.fail("element without a name");
      const std::string_view count = cursor.next_token_in_line();
      if (io_detail::parse_int(count, element.count) != NumberStatus::ok || element.count < 0) {
        cursor.fail(fmt::format("element {} has count {}, expected a non-negative integer",
                                io_detail::quoted(element.name), io_detail::quoted(count)));
      }
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) cursor.fail("property before any element");
      Property property;
      const std::string_view type = cursor.next_token_in_line();
      const auto parse = [&](std::string_view token) {
        const std::optional<PlyType> parsed = parse_type(token);
        if (!parsed) cursor.fail(fmt::format("unknown property type {}", io_detail::quoted(token)));
        return *parsed;
      };
      if (type == "list") {
        property.is_list = true;
        const std::string_view count_type = cursor.next_token_in_line();
        property.count_type = parse(count_type);
        if (!is_integer(property.count_type)) {
          cursor.fail(fmt::format("list count type {} is not an integer type",
                                  io_detail::quoted(count_type)));
        }
        property.type = parse(cursor.next_token_in_line());
      } else {
        property.type = parse(type);
      }
      property.name = std::string(cursor.next_token_in_line());
      if (property.name.empty()) cursor.fail("property without a name");
      header.elements.back().properties.push_back(std::move(property));
    } else {
      cursor.fail(
          fmt::format("unexpected header line starting with {}", io_detail::quoted(keyword)));
    }
    cursor.skip_line();
  }
}

// Finds the properties the reader needs and checks they are usable.
void assign_roles(Header& header, TextCursor& cursor) {
  bool has_vertex = false;
  bool has_faces = false;
  for (Element& element : header.elements) {
    const auto fail = [&](std::string_view message) {
      io_detail::fail_at_line(cursor.name(), element.line, message);
    };
    if (element.name == "vertex") {
      if (has_vertex) fail("second vertex element");
      has_vertex = true;
      element.kind = Kind::vertex;
      if (element.count > INT_MAX) {
        fail(fmt::format("vertex count {} is more than the {} this reader supports", element.count,
                         INT_MAX));
      }
      for (const auto& [axis, role] : {std::pair{"x", Role::x}, {"y", Role::y}, {"z", Role::z}}) {
        bool found = false;
        for (Property& property : element.properties) {
          if (property.name != axis) continue;
          if (property.is_list) fail(fmt::format("vertex property '{}' is a list", axis));
          property.role = role;
          found = true;
          break;
        }
        if (!found) fail(fmt::format("vertex element has no property '{}'", axis));
      }
    } else if (element.name == "face" || element.name == "tristrips") {
      if (has_faces) fail("more than one face or tristrips element");
      has_faces = true;
      element.kind = element.name == "face" ? Kind::face : Kind::tristrips;
      bool found = false;
      for (Property& property : element.properties) {
        if (property.name != "vertex_indices" && property.name != "vertex_index") continue;
        if (!property.is_list) fail(fmt::format("{} is not a list property", property.name));
        if (!is_integer(property.type)) {
          fail(fmt::format("{} has a non-integer item type", property.name));
        }
        property.role = Role::indices;
        found = true;
        break;
      }
      if (!found) {
        fail(fmt::format("{} element has no vertex_indices list property", element.name));
      }
    }
  }
  if (!has_vertex) cursor.fail("header has no vertex element");
  if (!has_faces) cursor.fail("no faces (the header has no face or tristrips element)");
}

// Decodes triangle strips: -1 restarts, orientation alternates, and the degenerate triangles
// that strips use to join runs are dropped.
class StripDecoder {
 public:
  explicit StripDecoder(std::vector<Triangle>& triangles) : triangles_(triangles) {}
  void restart() { length_ = 0; }
  void add(int vertex) {
    if (length_ >= 2) {
      const Triangle t = length_ % 2 == 0 ? Triangle{a_, b_, vertex} : Triangle{b_, a_, vertex};
      if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) {
        triangles_.push_back(t);
        ++emitted_;
      } else {
        ++degenerate_;
      }
    }
    a_ = b_;
    b_ = vertex;
    ++length_;
  }
  std::size_t emitted() const { return emitted_; }
  std::size_t degenerate() const { return degenerate_; }

 private:
  std::vector<Triangle>& triangles_;
  std::size_t length_ = 0;
  int a_ = 0;
  int b_ = 0;
  std::size_t emitted_ = 0;
  std::size_t degenerate_ = 0;
};

// The reader's state across elements.
struct Context {
  std::string_view name;
  long long num_vertices = 0;
  ReadResult& result;
  FanTriangulator fans;
  StripDecoder strips;
  std::size_t strip_count = 0;
};

const char* record_name(const Element& element) {
  switch (element.kind) {
    case Kind::vertex:
      return "vertex";
    case Kind::face:
      return "face";
    case Kind::tristrips:
      return "strip";
    case Kind::other:
      break;
  }
  return "record";
}

// The smallest number of bytes (binary) or values (ASCII) one record can take: a vertex index
// list of a face needs three entries.
std::size_t min_record(const Element& element, bool binary) {
  std::size_t total = 0;
  for (const Property& p : element.properties) {
    if (!p.is_list) {
      total += binary ? type_size(p.type) : 1;
    } else {
      total += binary ? type_size(p.count_type) : 1;
      if (p.role == Role::indices && element.kind == Kind::face) {
        total += 3 * (binary ? type_size(p.type) : 1);
      }
    }
  }
  return total;
}

// Handles one vertex index of a face or strip record; `fail` reports at the index's place.
template <typename Fail>
void add_index(Context& ctx, const Element& element, long long index, long long record,
               const Fail& fail) {
  if (element.kind == Kind::tristrips && index == -1) {
    ctx.strips.restart();
    return;
  }
  if (index < 0 || index >= ctx.num_vertices) {
    fail(fmt::format("{} {} has index {} but the file has {} vertices", record_name(element),
                     record, index, ctx.num_vertices));
  }
  if (element.kind == Kind::face) {
    ctx.fans.add_vertex(static_cast<int>(index));
  } else {
    ctx.strips.add(static_cast<int>(index));
  }
}

template <typename Fail>
void check_list_length(const Element& element, long long length, long long record,
                       const Property& property, const Fail& fail) {
  if (length < 0) {
    fail(fmt::format("{} {} has negative list length {} for '{}'", record_name(element), record,
                     length, property.name));
  }
  if (property.role == Role::indices && element.kind == Kind::face && length < 3) {
    fail(fmt::format("face {} has {} vertices, needs at least 3", record, length));
  }
}

void begin_record(Context& ctx, const Element& element) {
  if (element.kind == Kind::vertex) ctx.result.mesh.positions.emplace_back(Vec3::Zero());
  if (element.kind == Kind::face) ctx.fans.begin_polygon();
  if (element.kind == Kind::tristrips) {
    ctx.strips.restart();
    ++ctx.strip_count;
  }
}

template <typename Fail>
void end_record(Context& ctx, const Element& element, long long record, const Fail& fail) {
  if (element.kind == Kind::face) ctx.fans.end_polygon();
  if (element.kind == Kind::vertex) {
    const Vec3& p = ctx.result.mesh.positions[static_cast<std::size_t>(record)];
    if (!io_detail::is_finite(p)) {
      fail(fmt::format("vertex {} has a non-finite coordinate ({}, {}, {})", record, p.x(), p.y(),
                       p.z()));
    }
  }
}

// Reserves for the records that can fit in the bytes left, not for what the header claims: a
// truncated file or an absurd count then fails where the data runs out, and memory stays bounded
// by the file size.
void prepare(Context& ctx, const Element& element, std::size_t max_records) {
  const auto records = std::min(static_cast<std::size_t>(element.count), max_records);
  if (element.kind == Kind::vertex) ctx.result.mesh.positions.reserve(records);
  if (element.kind == Kind::face) ctx.result.mesh.triangles.reserve(records);
  if (element.kind == Kind::other && element.count > 0) {
    ctx.result.notes.push_back(
        fmt::format("skipped element '{}' ({} records)", element.name, element.count));
  }
}

template <typename T>
double load_double(BinaryCursor& c) {
  return static_cast<double>(c.read<T>());
}

double read_binary_double(BinaryCursor& c, PlyType type) {
  switch (type) {
    case PlyType::int8:
      return load_double<std::int8_t>(c);
    case PlyType::uint8:
      return load_double<std::uint8_t>(c);
    case PlyType::int16:
      return load_double<std::int16_t>(c);
    case PlyType::uint16:
      return load_double<std::uint16_t>(c);
    case PlyType::int32:
      return load_double<std::int32_t>(c);
    case PlyType::uint32:
      return load_double<std::uint32_t>(c);
    case PlyType::float32:
      return load_double<float>(c);
    case PlyType::float64:
      return c.read<double>();
  }
  return 0;
}

// Only for integer types (the header check guarantees it).
long long read_binary_int(BinaryCursor& c, PlyType type) {
  switch (type) {
    case PlyType::int8:
      return c.read<std::int8_t>();
    case PlyType::uint8:
      return c.read<std::uint8_t>();
    case PlyType::int16:
      return c.read<std::int16_t>();
    case PlyType::uint16:
      return c.read<std::uint16_t>();
    case PlyType::int32:
      return c.read<std::int32_t>();
    case PlyType::uint32:
      return c.read<std::uint32_t>();
    case PlyType::float32:
    case PlyType::float64:
      break;
  }
  return 0;
}

void read_binary_element(BinaryCursor& c, const Element& element, Context& ctx) {
  const std::size_t min_size = min_record(element, /*binary=*/true);
  if (min_size == 0 || element.count == 0) return;
  const std::size_t fitting = c.remaining() / min_size;
  prepare(ctx, element, fitting);
  bool has_list = false;
  for (const Property& p : element.properties) has_list = has_list || p.is_list;
  if (element.kind == Kind::other && !has_list) {
    if (static_cast<unsigned long long>(element.count) > fitting) {
      c.skip(fitting * min_size);
      c.fail(fmt::format("file ends inside record {} of {} of element '{}'", fitting, element.count,
                         element.name));
    }
    c.skip(static_cast<std::size_t>(element.count) * min_size);
    return;
  }

  std::vector<Vec3>& positions = ctx.result.mesh.positions;
  for (long long r = 0; r < element.count; ++r) {
    const std::size_t record_start = c.offset();
    const auto ends = [&] {
      c.fail(fmt::format("file ends inside {} {} of {}", record_name(element), r, element.count));
    };
    begin_record(ctx, element);
    for (const Property& p : element.properties) {
      if (!p.is_list) {
        if (!c.has(type_size(p.type))) ends();
        switch (p.role) {
          case Role::x:
          case Role::y:
          case Role::z:
            positions[static_cast<std::size_t>(r)][static_cast<int>(p.role) - 1] =
                read_binary_double(c, p.type);
            break;
          case Role::skip:
          case Role::indices:
            c.skip(type_size(p.type));
            break;
        }
        continue;
      }
      if (!c.has(type_size(p.count_type))) ends();
      const std::size_t count_offset = c.offset();
      const long long length = read_binary_int(c, p.count_type);
      const auto fail_at_count = [&](std::string_view message) {
        io_detail::fail_at_byte(ctx.name, count_offset, message);
      };
      check_list_length(element, length, r, p, fail_at_count);
      const std::size_t item = type_size(p.type);
      if (static_cast<unsigned long long>(length) > c.remaining() / item) ends();
      if (p.role != Role::indices) {
        c.skip(static_cast<std::size_t>(length) * item);
        continue;
      }
      for (long long k = 0; k < length; ++k) {
        const std::size_t index_offset = c.offset();
        add_index(ctx, element, read_binary_int(c, p.type), r, [&](std::string_view message) {
          io_detail::fail_at_byte(ctx.name, index_offset, message);
        });
      }
    }
    end_record(ctx, element, r, [&](std::string_view message) {
      io_detail::fail_at_byte(ctx.name, record_start, message);
    });
  }
}

void read_ascii_element(TextCursor& cursor, const Element& element, Context& ctx) {
  const std::size_t min_values = min_record(element, /*binary=*/false);
  if (min_values == 0 || element.count == 0) return;
  // Each value takes at least one character and one separator.
  prepare(ctx, element, (cursor.remaining() + 1) / (2 * min_values));
  std::vector<Vec3>& positions = ctx.result.mesh.positions;
  const auto fail = [&](std::string_view message) { cursor.fail(message); };
  for (long long r = 0; r < element.count; ++r) {
    const auto value = [&](const Property& p) {
      return [&] {
        return fmt::format("property '{}' of {} {} of {}", p.name, record_name(element), r,
                           element.count);
      };
    };
    begin_record(ctx, element);
    for (const Property& p : element.properties) {
      if (!p.is_list) {
        const double v = cursor.read_double(value(p));
        if (p.role == Role::x || p.role == Role::y || p.role == Role::z) {
          positions[static_cast<std::size_t>(r)][static_cast<int>(p.role) - 1] = v;
        }
        continue;
      }
      const long long length = cursor.read_int(value(p));
      check_list_length(element, length, r, p, fail);
      if (static_cast<unsigned long long>(length) > cursor.remaining()) {
        cursor.fail(fmt::format("{} {} claims {} list entries but only {} bytes remain",
                                record_name(element), r, length, cursor.remaining()));
      }
      for (long long k = 0; k < length; ++k) {
        if (p.role == Role::indices) {
          add_index(ctx, element, cursor.read_int(value(p)), r, fail);
        } else {
          cursor.read_double(value(p));
        }
      }
    }
    end_record(ctx, element, r, fail);
  }
}

}  // namespace

ReadResult read_ply(std::span<const char> data, std::string_view name) {
  ReadResult result;
  result.format = MeshFormat::ply;
  TextCursor cursor(data, name, /*hash_comments=*/false);
  Header header = parse_header(cursor);
  assign_roles(header, cursor);

  Context ctx{name, 0, result, FanTriangulator(result.mesh.triangles),
              StripDecoder(result.mesh.triangles)};
  for (const Element& element : header.elements) {
    if (element.kind == Kind::vertex) ctx.num_vertices = element.count;
  }

  if (header.encoding == Encoding::ascii) {
    for (const Element& element : header.elements) read_ascii_element(cursor, element, ctx);
  } else {
    BinaryCursor binary(data, header.data_offset, name,
                        header.encoding == Encoding::binary_big_endian);
    for (const Element& element : header.elements) read_binary_element(binary, element, ctx);
  }

  for (const Element& element : header.elements) {
    if (element.kind == Kind::face) result.input_faces += static_cast<std::size_t>(element.count);
  }
  if (ctx.strip_count > 0) {
    result.input_faces += ctx.strips.emitted();
    result.notes.push_back(fmt::format(
        "decoded {} triangle strips into {} triangles ({} degenerate joining triangles skipped)",
        ctx.strip_count, ctx.strips.emitted(), ctx.strips.degenerate()));
  }
  io_detail::finish(result, ctx.fans, name);
  return result;
}

}  // namespace ricci
