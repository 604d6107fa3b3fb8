// PCD, read here without PCL: the header is validated line by line (PCL 1.13.0 dereferences an
// empty field list, PCL issue #5854, and cannot name a line), ASCII bodies parsed with line
// numbers (PCL only warns about a short line and returns made-up values), binary and
// binary_compressed (LZF) bodies decoded with every offset checked against the bytes the file
// holds (PCL's reader crashed on a fuzzed binary file). x, y, z keep their declared type, float
// or double. PCL's reader stays the reference in the tests.
#include "io/pcd_internal.h"

#include "io/text_internal.h"
#include "navspace/core/error.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <vector>

namespace navspace::internal {
namespace {

struct PcdHeader {
  std::vector<std::string> fields;
  std::vector<long long> size;
  std::vector<std::string> type;
  std::vector<long long> count;
  long long width = -1;
  long long height = 1;
  long long points = -1;
  std::string data;
  long data_line = 0;
  std::size_t body_offset = 0;
};

PcdHeader ParsePcdHeader(const std::string& path, const std::string& text) {
  PcdHeader h;
  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> tok;
  long fields_line = 0;
  const auto ints = [&](long n, std::vector<long long>* out) {
    out->clear();
    for (std::size_t i = 1; i < tok.size(); ++i) {
      long long v = 0;
      if (!ParseIntToken(tok[i], &v) || v <= 0) {
        throw InputError(
            path, n, std::string(tok[0]) + ": expected positive integers, found " + Quote(tok[i]));
      }
      out->push_back(v);
    }
  };
  const auto one_int = [&](long n, long long min_value) {
    long long v = 0;
    if (tok.size() != 2 || !ParseIntToken(tok[1], &v) || v < min_value) {
      throw InputError(
          path, n, std::string(tok[0]) + ": expected one integer >= " + std::to_string(min_value));
    }
    return v;
  };
  while (lines.Next(&line)) {
    const long n = lines.line_number();
    if (IsBlankOrComment(line)) continue;
    SplitWhitespace(line, &tok);
    const std::string key = ToLower(tok[0]);
    if (key == "version" || key == "viewpoint") continue;
    if (key == "fields") {
      h.fields.assign(tok.begin() + 1, tok.end());
      fields_line = n;
      for (std::size_t i = 0; i < h.fields.size(); ++i) {
        for (std::size_t j = 0; j < i; ++j) {
          // "_" names padding (PCL writes several); any other name twice is ambiguous.
          if (h.fields[i] == h.fields[j] && h.fields[i] != "_") {
            throw InputError(path, n, "FIELDS names " + Quote(h.fields[i]) + " twice");
          }
        }
      }
    } else if (key == "size") {
      ints(n, &h.size);
    } else if (key == "type") {
      h.type.assign(tok.begin() + 1, tok.end());
    } else if (key == "count") {
      ints(n, &h.count);
    } else if (key == "width") {
      h.width = one_int(n, 0);
    } else if (key == "height") {
      h.height = one_int(n, 0);
    } else if (key == "points") {
      h.points = one_int(n, 0);
    } else if (key == "data") {
      if (tok.size() != 2 ||
          (tok[1] != "ascii" && tok[1] != "binary" && tok[1] != "binary_compressed")) {
        throw InputError(path, n, "DATA must be ascii, binary or binary_compressed");
      }
      h.data = std::string(tok[1]);
      h.data_line = n;
      h.body_offset = lines.offset();  // through the DATA line's line end
      break;
    } else {
      throw InputError(path, n, "not a PCD header line: unknown keyword " + Quote(tok[0]));
    }
  }
  if (h.data.empty()) throw InputError(path, lines.line_number(), "PCD header has no DATA line");
  if (h.fields.empty()) throw InputError(path, h.data_line, "PCD header has no FIELDS");
  if (h.count.empty()) h.count.assign(h.fields.size(), 1);
  if (h.size.size() != h.fields.size() || h.type.size() != h.fields.size() ||
      h.count.size() != h.fields.size()) {
    throw InputError(path, fields_line,
                     "PCD header: FIELDS, SIZE, TYPE and COUNT have different lengths");
  }
  if (h.width < 0) throw InputError(path, h.data_line, "PCD header has no WIDTH");
  // Products of declared counts, checked against overflow: a header may declare anything.
  const auto product = [&](long long a, long long b, const char* what) {
    long long r = 0;
    if (__builtin_mul_overflow(a, b, &r)) {
      throw InputError(path, h.data_line,
                       std::string("PCD header: ") + what + " overflows (" + std::to_string(a) +
                           " x " + std::to_string(b) + "), more than any file holds");
    }
    return r;
  };
  const long long width_height = product(h.width, h.height, "WIDTH * HEIGHT");
  if (h.points < 0) h.points = width_height;
  if (h.points != width_height) {
    throw InputError(path, h.data_line,
                     "PCD header: POINTS = " + std::to_string(h.points) +
                         " but WIDTH * HEIGHT = " + std::to_string(width_height));
  }
  for (const char* axis : {"x", "y", "z"}) {
    bool found = false;
    for (std::size_t i = 0; i < h.fields.size(); ++i) {
      if (h.fields[i] != axis) continue;
      found = true;
      if (h.type[i] != "F" || (h.size[i] != 4 && h.size[i] != 8) || h.count[i] != 1) {
        throw InputError(
            path, fields_line,
            std::string("PCD field '") + axis + "' must be TYPE F, SIZE 4 or 8, COUNT 1");
      }
    }
    if (!found)
      throw InputError(path, fields_line, std::string("PCD file has no field '") + axis + "'");
  }
  if (h.points == 0)
    throw InputError(path, h.data_line, "no points: the PCD header declares 0 points");
  long long point_bytes = 0;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    if (__builtin_add_overflow(point_bytes, product(h.size[i], h.count[i], "SIZE * COUNT"),
                               &point_bytes)) {
      throw InputError(path, fields_line, "PCD header: the point size overflows");
    }
  }
  const long long need = product(point_bytes, h.points, "the data size");
  const long long have = static_cast<long long>(text.size() - h.body_offset);
  if (h.data == "binary" && have < need) {
    throw InputError(path, 0,
                     "truncated binary PCD: " + std::to_string(have) + " data bytes, " +
                         std::to_string(need) + " needed for " + std::to_string(h.points) +
                         " points");
  }
  if (h.data == "binary_compressed") {
    // Two sizes, then the LZF data: checked here, before PCL allocates what they declare.
    if (have < 8)
      throw InputError(path, 0, "truncated binary_compressed PCD: no size header after DATA");
    std::uint32_t sizes[2];
    std::memcpy(sizes, text.data() + h.body_offset, 8);
    if (static_cast<long long>(sizes[0]) > have - 8) {
      throw InputError(path, 0,
                       "truncated binary_compressed PCD: " + std::to_string(sizes[0]) +
                           " compressed bytes declared, " + std::to_string(have - 8) +
                           " in the file");
    }
    if (static_cast<long long>(sizes[1]) != need) {
      throw InputError(path, 0,
                       "binary_compressed PCD: " + std::to_string(sizes[1]) +
                           " uncompressed bytes declared, the header's fields and points need " +
                           std::to_string(need));
    }
  }
  return h;
}

// LZF decompression (the format of liblzf, which PCL's binary_compressed uses), every read and
// write bounds-checked: exactly `out_size` bytes must come out of `in_size` bytes.
void LzfDecompress(const std::string& path, const unsigned char* in, std::size_t in_size,
                   unsigned char* out, std::size_t out_size) {
  const auto bad = [&](const char* what) {
    throw InputError(path, 0,
                     std::string("binary_compressed PCD: corrupt LZF data (") + what + ")");
  };
  std::size_t ip = 0, op = 0;
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // a literal run of ctrl + 1 bytes
      const std::size_t len = ctrl + 1;
      if (ip + len > in_size) bad("a literal run past the end of the input");
      if (op + len > out_size) bad("more output than declared");
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
      continue;
    }
    std::size_t len = ctrl >> 5;  // a back reference
    if (len == 7) {
      if (ip >= in_size) bad("a length past the end of the input");
      len += in[ip++];
    }
    if (ip >= in_size) bad("an offset past the end of the input");
    const std::size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
    len += 2;
    if (back > op) bad("a reference before the start of the output");
    if (op + len > out_size) bad("more output than declared");
    for (std::size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];  // may overlap itself
  }
  if (op != out_size) bad("less output than declared");
}

PcdReadResult ReadAsciiBody(const std::string& path, const std::string& text, const PcdHeader& h) {
  std::size_t xyz_column[3] = {0, 0, 0};
  std::size_t columns = 0;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      if (h.fields[i] == std::string(1, "xyz"[a])) xyz_column[a] = columns;
    }
    columns += static_cast<std::size_t>(h.count[i]);
  }
  PcdReadResult result;
  LineReader lines(std::string_view(text).substr(h.body_offset));
  std::string_view line;
  std::vector<std::string_view> tok;
  long long read = 0;
  while (lines.Next(&line)) {
    const long n = h.data_line + lines.line_number();
    SplitWhitespace(line, &tok);
    if (tok.empty()) continue;
    if (read == h.points) {
      throw InputError(path, n,
                       "more data lines than the header's POINTS = " + std::to_string(h.points));
    }
    if (tok.size() != columns) {
      throw InputError(path, n,
                       "point " + std::to_string(read) + " has " + std::to_string(tok.size()) +
                           " values, the header declares " + std::to_string(columns));
    }
    for (std::size_t k = 0; k < tok.size(); ++k) {
      double v = 0;
      if (!ParseDoubleToken(tok[k], &v)) {
        throw InputError(
            path, n, "column " + std::to_string(k + 1) + ": non-numeric token " + Quote(tok[k]));
      }
    }
    Vec3 p;
    for (int a = 0; a < 3; ++a) ParseDoubleToken(tok[xyz_column[a]], &p[a]);
    ++read;
    if (p.hasNaN()) {
      ++result.dropped_nan;
      continue;
    }
    if (!p.allFinite()) {
      throw InputError(path, n,
                       "point " + std::to_string(read - 1) + " has an infinite coordinate");
    }
    result.points.push_back(p);
  }
  if (read < h.points) {
    throw InputError(
        path, h.data_line + lines.line_number(),
        "truncated PCD: " + std::to_string(read) + " of " + std::to_string(h.points) + " points");
  }
  return result;
}

}  // namespace

PcdReadResult ReadPcdPoints(const std::string& path) {
  return ParsePcdPoints(ReadWholeFile(path, {}, kPcdHeaderEnd), path);
}

PcdReadResult ParsePcdPoints(const std::string& text, const std::string& path) {
  if (Trim(text).empty()) throw InputError(path, 0, "empty file");
  const PcdHeader header = ParsePcdHeader(path, text);  // throws on what PCL would crash on
  if (header.data == "ascii") {
    PcdReadResult result = ReadAsciiBody(path, text, header);
    if (result.points.empty()) {
      throw InputError(path, 0,
                       "no points: the PCD file has " + std::to_string(header.points) +
                           " points, " + std::to_string(result.dropped_nan) + " of them NaN");
    }
    return result;
  }

  // Binary bodies decoded here, from the bytes in memory (sizes checked by the header parse):
  // binary is point after point; binary_compressed is LZF of the fields one after the other
  // (all of the first field, then all of the second, ...), as PCL writes it.
  std::size_t field_offset[3] = {0, 0, 0}, field_size[3] = {0, 0, 0}, point_bytes = 0;
  std::vector<std::size_t> offsets(header.fields.size());
  for (std::size_t i = 0; i < header.fields.size(); ++i) {
    offsets[i] = point_bytes;
    for (int k = 0; k < 3; ++k) {
      if (header.fields[i] == std::string(1, "xyz"[k])) {
        field_offset[k] = i;
        field_size[k] = static_cast<std::size_t>(header.size[i]);
      }
    }
    point_bytes += static_cast<std::size_t>(header.size[i] * header.count[i]);
  }
  const std::size_t n = static_cast<std::size_t>(header.points);
  const unsigned char* body =
      reinterpret_cast<const unsigned char*>(text.data()) + header.body_offset;
  std::vector<unsigned char> unpacked;
  // Where coordinate k of point i starts.
  std::function<const unsigned char*(int, std::size_t)> at;
  if (header.data == "binary") {
    at = [&](int k, std::size_t i) { return body + i * point_bytes + offsets[field_offset[k]]; };
  } else {
    std::uint32_t sizes[2];
    std::memcpy(sizes, body, 8);
    unpacked.resize(sizes[1]);
    LzfDecompress(path, body + 8, sizes[0], unpacked.data(), unpacked.size());
    std::vector<std::size_t> starts(header.fields.size());
    std::size_t start = 0;
    for (std::size_t f = 0; f < header.fields.size(); ++f) {
      starts[f] = start;
      start += n * static_cast<std::size_t>(header.size[f] * header.count[f]);
    }
    at = [&, starts](int k, std::size_t i) {
      return unpacked.data() + starts[field_offset[k]] + i * field_size[k];
    };
  }
  PcdReadResult result;
  result.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 p;
    for (int k = 0; k < 3; ++k) {
      if (field_size[k] == 8) {
        std::memcpy(&p[k], at(k, i), 8);
      } else {
        float v;
        std::memcpy(&v, at(k, i), 4);
        p[k] = v;
      }
    }
    if (p.hasNaN()) {
      ++result.dropped_nan;
      continue;
    }
    if (!p.allFinite())
      throw InputError(path, 0, "point " + std::to_string(i) + " has an infinite coordinate");
    result.points.push_back(p);
  }
  if (result.points.empty()) {
    throw InputError(path, 0,
                     "no points: the PCD file has " + std::to_string(n) + " points, " +
                         std::to_string(result.dropped_nan) + " of them NaN");
  }
  return result;
}

}  // namespace navspace::internal
