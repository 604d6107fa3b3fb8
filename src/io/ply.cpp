// PLY reading (vertex positions) and writing (points, triangle meshes).
#include "navspace/io/ply.h"

#include "io/ply_internal.h"
#include "io/text_internal.h"
#include "navspace/core/error.h"
#include "navspace/io/atomic_file.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <optional>

namespace navspace {
namespace internal {
namespace {

enum class PlyEncoding { kAscii, kBinaryLittle, kBinaryBig };
enum class ScalarKind { kSigned, kUnsigned, kFloat };

struct ScalarType {
  const char* name = "";
  int size = 0;
  ScalarKind kind = ScalarKind::kSigned;
};

std::optional<ScalarType> LookUpType(std::string_view name) {
  static const ScalarType kTypes[] = {
      {"char", 1, ScalarKind::kSigned},     {"int8", 1, ScalarKind::kSigned},
      {"uchar", 1, ScalarKind::kUnsigned},  {"uint8", 1, ScalarKind::kUnsigned},
      {"short", 2, ScalarKind::kSigned},    {"int16", 2, ScalarKind::kSigned},
      {"ushort", 2, ScalarKind::kUnsigned}, {"uint16", 2, ScalarKind::kUnsigned},
      {"int", 4, ScalarKind::kSigned},      {"int32", 4, ScalarKind::kSigned},
      {"uint", 4, ScalarKind::kUnsigned},   {"uint32", 4, ScalarKind::kUnsigned},
      {"float", 4, ScalarKind::kFloat},     {"float32", 4, ScalarKind::kFloat},
      {"double", 8, ScalarKind::kFloat},    {"float64", 8, ScalarKind::kFloat},
  };
  for (const ScalarType& t : kTypes) {
    if (name == t.name) return t;
  }
  return std::nullopt;
}

struct PlyProperty {
  std::string name;
  ScalarType type;  // item type for lists
  bool is_list = false;
  ScalarType count_type;  // lists only
};

struct PlyElement {
  std::string name;
  long long count = 0;
  long line = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;
  long header_lines = 0;
};

bool HostIsLittleEndian() {
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

PlyHeader ParseHeader(const std::string& path, const std::string& data) {
  PlyHeader header;
  LineReader lines(data);
  std::string_view line;
  std::vector<std::string_view> tok;
  if (!lines.Next(&line) || Trim(line) != "ply") {
    throw InputError(path, 1, "not a PLY file: the first line is not 'ply'");
  }
  bool have_format = false;
  bool ended = false;
  std::size_t consumed = lines.offset();  // bytes through the current line's line end
  while (lines.Next(&line)) {
    consumed = lines.offset();
    const long n = lines.line_number();
    SplitWhitespace(line, &tok);
    if (tok.empty()) continue;
    const std::string_view key = tok[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == kPlyHeaderEnd) {
      ended = true;
      header.header_lines = n;
      break;
    }
    if (key == "format") {
      if (tok.size() != 3) throw InputError(path, n, "bad format line, expected 'format TYPE 1.0'");
      if (tok[1] == "ascii") {
        header.encoding = PlyEncoding::kAscii;
      } else if (tok[1] == "binary_little_endian") {
        header.encoding = PlyEncoding::kBinaryLittle;
      } else if (tok[1] == "binary_big_endian") {
        header.encoding = PlyEncoding::kBinaryBig;
      } else {
        throw InputError(path, n,
                         "unknown PLY format " + Quote(tok[1]) +
                             " (expected ascii, binary_little_endian or binary_big_endian)");
      }
      have_format = true;
      continue;
    }
    if (key == "element") {
      long long count = 0;
      if (tok.size() != 3 || !ParseIntToken(tok[2], &count) || count < 0) {
        throw InputError(path, n,
                         "bad element line, expected 'element NAME COUNT' with COUNT >= 0");
      }
      PlyElement e;
      e.name = std::string(tok[1]);
      e.count = count;
      e.line = n;
      header.elements.push_back(std::move(e));
      continue;
    }
    if (key == "property") {
      if (header.elements.empty()) throw InputError(path, n, "property before any element");
      PlyProperty p;
      if (tok.size() == 5 && tok[1] == "list") {
        const auto ct = LookUpType(tok[2]);
        const auto it = LookUpType(tok[3]);
        if (!ct || !it) throw InputError(path, n, "unknown type in list property");
        if (ct->kind == ScalarKind::kFloat)
          throw InputError(path, n, "list count type must be an integer type");
        p.is_list = true;
        p.count_type = *ct;
        p.type = *it;
        p.name = std::string(tok[4]);
      } else if (tok.size() == 3) {
        const auto t = LookUpType(tok[1]);
        if (!t) throw InputError(path, n, "unknown property type " + Quote(tok[1]));
        p.type = *t;
        p.name = std::string(tok[2]);
      } else {
        throw InputError(path, n,
                         "bad property line, expected 'property TYPE NAME' or "
                         "'property list COUNT_TYPE ITEM_TYPE NAME'");
      }
      for (const PlyProperty& q : header.elements.back().properties) {
        if (q.name == p.name) {
          throw InputError(path, n,
                           "property " + Quote(p.name) + " appears twice in element " +
                               Quote(header.elements.back().name));
        }
      }
      header.elements.back().properties.push_back(std::move(p));
      continue;
    }
    throw InputError(path, n, "unknown PLY header keyword " + Quote(key));
  }
  if (!ended) throw InputError(path, lines.line_number(), "PLY header has no 'end_header' line");
  if (!have_format) throw InputError(path, 2, "PLY header has no 'format' line");
  header.body_offset = consumed;
  return header;
}

// Reads one binary scalar of `type` at `p` (bounds checked by the caller) as double.
double ReadBinaryScalar(const char* p, const ScalarType& type, bool swap) {
  unsigned char b[8];
  std::memcpy(b, p, type.size);
  if (swap) std::reverse(b, b + type.size);
  switch (type.size) {
    case 1:
      return type.kind == ScalarKind::kSigned ? static_cast<double>(static_cast<signed char>(b[0]))
                                              : static_cast<double>(b[0]);
    case 2: {
      if (type.kind == ScalarKind::kSigned) {
        std::int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      std::uint16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case 4: {
      if (type.kind == ScalarKind::kFloat) {
        float v;
        std::memcpy(&v, b, 4);
        return v;
      }
      if (type.kind == ScalarKind::kSigned) {
        std::int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      std::uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    default: {
      double v;
      std::memcpy(&v, b, 8);
      return v;
    }
  }
}

struct VertexLayout {
  std::size_t element = 0;  // index into header.elements
  int x = -1, y = -1, z = -1;
};

VertexLayout FindVertexLayout(const std::string& path, const PlyHeader& header) {
  VertexLayout layout;
  bool found = false;
  for (std::size_t i = 0; i < header.elements.size(); ++i) {
    if (header.elements[i].name == "vertex") {
      layout.element = i;
      found = true;
      break;
    }
  }
  if (!found) throw InputError(path, 0, "PLY file has no 'vertex' element");
  const PlyElement& e = header.elements[layout.element];
  for (std::size_t j = 0; j < e.properties.size(); ++j) {
    const PlyProperty& p = e.properties[j];
    int* slot = p.name == "x"   ? &layout.x
                : p.name == "y" ? &layout.y
                : p.name == "z" ? &layout.z
                                : nullptr;
    if (slot == nullptr) continue;
    if (*slot >= 0)
      throw InputError(path, e.line, "vertex property '" + p.name + "' appears twice");
    if (p.is_list || p.type.kind != ScalarKind::kFloat) {
      throw InputError(path, e.line,
                       "vertex property '" + p.name + "' has type " +
                           (p.is_list ? std::string("list") : std::string(p.type.name)) +
                           "; expected float or double");
    }
    *slot = static_cast<int>(j);
  }
  if (layout.x < 0 || layout.y < 0 || layout.z < 0) {
    throw InputError(path, e.line, "vertex element lacks one of the properties x, y, z");
  }
  if (e.count == 0) throw InputError(path, e.line, "no points: the vertex element has 0 vertices");
  return layout;
}

Points ReadBinaryBody(const std::string& path, const std::string& data, const PlyHeader& header,
                      const VertexLayout& layout) {
  const bool file_little = header.encoding == PlyEncoding::kBinaryLittle;
  const bool swap = file_little != HostIsLittleEndian();
  std::size_t pos = header.body_offset;
  const std::size_t size = data.size();
  Points points;
  for (std::size_t ei = 0; ei <= layout.element; ++ei) {
    const PlyElement& e = header.elements[ei];
    const bool is_vertex = ei == layout.element;
    if (is_vertex) {
      // Never trust the count for the allocation: a corrupt header must not exhaust memory.
      points.reserve(static_cast<std::size_t>(
          std::min<long long>(e.count, static_cast<long long>(size / 12 + 1))));
    }
    // Each element takes at least this many bytes: a count the rest of the file cannot hold is
    // an error at once, and an element without properties is skipped whatever its count.
    std::size_t min_bytes = 0;
    for (const PlyProperty& p : e.properties)
      min_bytes += p.is_list ? p.count_type.size : p.type.size;
    if (min_bytes == 0) continue;
    if (static_cast<unsigned long long>(e.count) > (size - pos) / min_bytes) {
      throw InputError(path, e.line,
                       "truncated binary PLY: element " + Quote(e.name) + " declares " +
                           std::to_string(e.count) + " entries of at least " +
                           std::to_string(min_bytes) + " bytes, the file has " +
                           std::to_string(size - pos) + " bytes left");
    }
    for (long long k = 0; k < e.count; ++k) {
      double xyz[3] = {0, 0, 0};
      for (std::size_t j = 0; j < e.properties.size(); ++j) {
        const PlyProperty& p = e.properties[j];
        const auto truncated = [&]() {
          throw InputError(path, 0,
                           "truncated binary PLY: the data ends inside " + e.name + " " +
                               std::to_string(k) + " of " + std::to_string(e.count) +
                               " (file has " + std::to_string(size) + " bytes)");
        };
        if (p.is_list) {
          if (pos + p.count_type.size > size) truncated();
          const double c = ReadBinaryScalar(data.data() + pos, p.count_type, swap);
          pos += p.count_type.size;
          if (c < 0) {
            throw InputError(path, 0, e.name + " " + std::to_string(k) + ": negative list length");
          }
          const std::size_t bytes = static_cast<std::size_t>(c) * p.type.size;
          if (bytes > size - pos) truncated();
          pos += bytes;
        } else {
          if (pos + p.type.size > size) truncated();
          if (is_vertex) {
            const int jj = static_cast<int>(j);
            if (jj == layout.x || jj == layout.y || jj == layout.z) {
              xyz[jj == layout.x   ? 0
                  : jj == layout.y ? 1
                                   : 2] = ReadBinaryScalar(data.data() + pos, p.type, swap);
            }
          }
          pos += p.type.size;
        }
      }
      if (is_vertex) {
        if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) {
          throw InputError(path, 0,
                           "vertex " + std::to_string(k) + ": non-finite coordinate (" +
                               FormatNumber(xyz[0]) + ", " + FormatNumber(xyz[1]) + ", " +
                               FormatNumber(xyz[2]) + ")");
        }
        points.emplace_back(xyz[0], xyz[1], xyz[2]);
      }
    }
  }
  // The vertex element last: what follows it is data the header does not declare.
  if (layout.element + 1 == header.elements.size()) {
    std::size_t rest = pos;
    while (rest < size && (data[rest] == '\n' || data[rest] == '\r' || data[rest] == ' ')) ++rest;
    if (rest < size) {
      throw InputError(path, 0,
                       std::to_string(size - pos) + " bytes after the " +
                           std::to_string(points.size()) +
                           " vertices the header declares: a wrong vertex count?");
    }
  }
  return points;
}

Points ReadAsciiBody(const std::string& path, const std::string& data, const PlyHeader& header,
                     const VertexLayout& layout) {
  LineReader lines(std::string_view(data).substr(header.body_offset));
  std::string_view line;
  std::vector<std::string_view> tok;
  Points points;
  const auto line_no = [&]() { return header.header_lines + lines.line_number(); };
  for (std::size_t ei = 0; ei <= layout.element; ++ei) {
    const PlyElement& e = header.elements[ei];
    const bool is_vertex = ei == layout.element;
    for (long long k = 0; k < e.count; ++k) {
      bool got = false;
      while (lines.Next(&line)) {
        SplitWhitespace(line, &tok);
        if (!tok.empty()) {
          got = true;
          break;
        }
      }
      if (!got) {
        throw InputError(path, line_no(),
                         "truncated PLY: the file ends after " + std::to_string(k) + " of " +
                             std::to_string(e.count) + " " + e.name + " lines");
      }
      std::size_t t = 0;
      double xyz[3] = {0, 0, 0};
      for (std::size_t j = 0; j < e.properties.size(); ++j) {
        const PlyProperty& p = e.properties[j];
        std::size_t needed = 1;
        long long list_len = 0;
        if (p.is_list) {
          if (t >= tok.size() || !ParseIntToken(tok[t], &list_len) || list_len < 0) {
            throw InputError(
                path, line_no(),
                e.name + " " + std::to_string(k) + ": bad list length for '" + p.name + "'");
          }
          ++t;
          needed = static_cast<std::size_t>(list_len);
        }
        if (tok.size() - t < needed) {
          throw InputError(path, line_no(),
                           e.name + " " + std::to_string(k) + ": too few values (" +
                               std::to_string(tok.size()) + ") for its properties");
        }
        if (is_vertex && !p.is_list) {
          const int jj = static_cast<int>(j);
          if (jj == layout.x || jj == layout.y || jj == layout.z) {
            double v = 0;
            if (!ParseDoubleToken(tok[t], &v)) {
              throw InputError(path, line_no(),
                               "property '" + p.name + "': non-numeric token " + Quote(tok[t]));
            }
            if (!std::isfinite(v)) {
              throw InputError(path, line_no(),
                               "property '" + p.name + "': non-finite value " + Quote(tok[t]));
            }
            xyz[jj == layout.x ? 0 : jj == layout.y ? 1 : 2] = v;
          }
        }
        t += needed;
      }
      if (is_vertex) {
        if (t != tok.size()) {
          throw InputError(path, line_no(),
                           "vertex " + std::to_string(k) + " has " + std::to_string(tok.size()) +
                               " values, expected " + std::to_string(t));
        }
        points.emplace_back(xyz[0], xyz[1], xyz[2]);
      }
    }
  }
  // The vertex element last: a further data line is one the header does not declare.
  if (layout.element + 1 == header.elements.size()) {
    while (lines.Next(&line)) {
      SplitWhitespace(line, &tok);
      if (!tok.empty()) {
        throw InputError(path, line_no(),
                         "more data lines than the " + std::to_string(points.size()) +
                             " vertices the header declares");
      }
    }
  }
  return points;
}

}  // namespace

Points ReadPlyPoints(const std::string& path) {
  return ParsePlyPoints(ReadWholeFile(path, kPlyMagic, kPlyHeaderEnd), path);
}

Points ParsePlyPoints(const std::string& data, const std::string& path) {
  if (data.empty()) throw InputError(path, 0, "empty file");
  const PlyHeader header = ParseHeader(path, data);
  const VertexLayout layout = FindVertexLayout(path, header);
  return header.encoding == PlyEncoding::kAscii ? ReadAsciiBody(path, data, header, layout)
                                                : ReadBinaryBody(path, data, header, layout);
}

}  // namespace internal

namespace {

bool HostIsLittle() {
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

template <typename T>
void AppendLittle(std::string* out, T value) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (!HostIsLittle()) std::reverse(b, b + sizeof(T));
  out->append(reinterpret_cast<const char*>(b), sizeof(T));
}

void AppendNumber(std::string* out, double v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  NAVSPACE_DEMAND(ec == std::errc(), "to_chars failed");
  out->append(buf, ptr);
}

void CheckVertices(const std::string& path, const Points& pts,
                   const std::vector<std::array<uint8_t, 3>>* colors) {
  if (colors != nullptr && colors->size() != pts.size()) {
    throw InputError(path, 0,
                     "cannot write PLY: " + std::to_string(colors->size()) + " colours for " +
                         std::to_string(pts.size()) + " points");
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) {
      throw InputError(path, 0, "cannot write PLY: point " + std::to_string(i) + " is not finite");
    }
  }
}

std::string VertexHeader(std::size_t n, bool colors) {
  std::string h = "element vertex " + std::to_string(n) +
                  "\nproperty double x\nproperty double y\nproperty double z\n";
  if (colors) h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  return h;
}

void AppendBinaryVertices(std::string* out, const Points& pts,
                          const std::vector<std::array<uint8_t, 3>>* colors) {
  out->reserve(out->size() + pts.size() * (colors ? 27 : 24));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    AppendLittle(out, pts[i].x());
    AppendLittle(out, pts[i].y());
    AppendLittle(out, pts[i].z());
    if (colors) out->append(reinterpret_cast<const char*>((*colors)[i].data()), 3);
  }
}

void WriteAll(const std::string& path, const std::string& bytes) {
  AtomicFile file(path);
  file.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.Commit();
}

}  // namespace

void WritePlyPoints(const std::string& path, const Points& pts,
                    const std::vector<std::array<uint8_t, 3>>* colors, bool binary) {
  CheckVertices(path, pts, colors);
  std::string out = "ply\nformat ";
  out += binary ? "binary_little_endian 1.0\n" : "ascii 1.0\n";
  out += "comment written by navspace\n";
  out += VertexHeader(pts.size(), colors != nullptr);
  out += "end_header\n";
  if (binary) {
    AppendBinaryVertices(&out, pts, colors);
  } else {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      AppendNumber(&out, pts[i].x());
      out += ' ';
      AppendNumber(&out, pts[i].y());
      out += ' ';
      AppendNumber(&out, pts[i].z());
      if (colors) {
        for (int c = 0; c < 3; ++c) out += ' ' + std::to_string((*colors)[i][c]);
      }
      out += '\n';
    }
  }
  WriteAll(path, out);
}

void WritePlyMesh(const std::string& path, const Points& vertices,
                  const std::vector<std::array<int, 3>>& triangles,
                  const std::vector<std::array<uint8_t, 3>>* vertex_colors) {
  CheckVertices(path, vertices, vertex_colors);
  const long long n = static_cast<long long>(vertices.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int idx : triangles[t]) {
      if (idx < 0 || idx >= n) {
        throw InputError(path, 0,
                         "cannot write PLY mesh: triangle " + std::to_string(t) + " has index " +
                             std::to_string(idx) + ", valid range is [0, " + std::to_string(n) +
                             ")");
      }
    }
  }
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by navspace\n";
  out += VertexHeader(vertices.size(), vertex_colors != nullptr);
  out += "element face " + std::to_string(triangles.size()) +
         "\nproperty list uchar int vertex_indices\n";
  out += "end_header\n";
  AppendBinaryVertices(&out, vertices, vertex_colors);
  out.reserve(out.size() + triangles.size() * 13);
  for (const auto& tri : triangles) {
    out += static_cast<char>(3);
    for (int idx : tri) AppendLittle(&out, static_cast<std::int32_t>(idx));
  }
  WriteAll(path, out);
}

}  // namespace navspace
