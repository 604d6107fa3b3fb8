// The one io/ translation unit that includes PCL.
//
// The header is validated here before PCL sees the file: PCL 1.13.0 dereferences an empty field
// list (PCL issue #5854) and so crashes on a PCD without FIELDS, and it cannot name a line.
// ASCII bodies are parsed here too: PCL only warns about a short line or a non-numeric token and
// returns success with made-up values. Binary bodies go through pcl::io::loadPCDFile into a
// pcl::PCLPointCloud2, and x, y, z are copied out by their declared type rather than through
// pcl::PointXYZ: PointXYZ's field matching silently leaves x, y, z at zero when the file stores
// them as double, and would round doubles to float.
#include "io/pcd_internal.h"

#include "io/text_internal.h"
#include "navspace/core/error.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <exception>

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
        throw InputError(path, n, std::string(tok[0]) + ": expected positive integers, found " + Quote(tok[i]));
      }
      out->push_back(v);
    }
  };
  const auto one_int = [&](long n, long long min_value) {
    long long v = 0;
    if (tok.size() != 2 || !ParseIntToken(tok[1], &v) || v < min_value) {
      throw InputError(path, n, std::string(tok[0]) + ": expected one integer >= " + std::to_string(min_value));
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
      if (tok.size() != 2 || (tok[1] != "ascii" && tok[1] != "binary" && tok[1] != "binary_compressed")) {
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
  if (h.size.size() != h.fields.size() || h.type.size() != h.fields.size() || h.count.size() != h.fields.size()) {
    throw InputError(path, fields_line, "PCD header: FIELDS, SIZE, TYPE and COUNT have different lengths");
  }
  if (h.width < 0) throw InputError(path, h.data_line, "PCD header has no WIDTH");
  // Products of declared counts, checked against overflow: a header may declare anything.
  const auto product = [&](long long a, long long b, const char* what) {
    long long r = 0;
    if (__builtin_mul_overflow(a, b, &r)) {
      throw InputError(path, h.data_line, std::string("PCD header: ") + what + " overflows (" + std::to_string(a) +
                                              " x " + std::to_string(b) + "), more than any file holds");
    }
    return r;
  };
  const long long width_height = product(h.width, h.height, "WIDTH * HEIGHT");
  if (h.points < 0) h.points = width_height;
  if (h.points != width_height) {
    throw InputError(path, h.data_line, "PCD header: POINTS = " + std::to_string(h.points) +
                                            " but WIDTH * HEIGHT = " + std::to_string(width_height));
  }
  for (const char* axis : {"x", "y", "z"}) {
    bool found = false;
    for (std::size_t i = 0; i < h.fields.size(); ++i) {
      if (h.fields[i] != axis) continue;
      found = true;
      if (h.type[i] != "F" || (h.size[i] != 4 && h.size[i] != 8) || h.count[i] != 1) {
        throw InputError(path, fields_line, std::string("PCD field '") + axis + "' must be TYPE F, SIZE 4 or 8, COUNT 1");
      }
    }
    if (!found) throw InputError(path, fields_line, std::string("PCD file has no field '") + axis + "'");
  }
  if (h.points == 0) throw InputError(path, h.data_line, "no points: the PCD header declares 0 points");
  long long point_bytes = 0;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    if (__builtin_add_overflow(point_bytes, product(h.size[i], h.count[i], "SIZE * COUNT"), &point_bytes)) {
      throw InputError(path, fields_line, "PCD header: the point size overflows");
    }
  }
  const long long need = product(point_bytes, h.points, "the data size");
  const long long have = static_cast<long long>(text.size() - h.body_offset);
  if (h.data == "binary" && have < need) {
    throw InputError(path, 0, "truncated binary PCD: " + std::to_string(have) + " data bytes, " +
                                  std::to_string(need) + " needed for " + std::to_string(h.points) + " points");
  }
  if (h.data == "binary_compressed") {
    // Two sizes, then the LZF data: checked here, before PCL allocates what they declare.
    if (have < 8) throw InputError(path, 0, "truncated binary_compressed PCD: no size header after DATA");
    std::uint32_t sizes[2];
    std::memcpy(sizes, text.data() + h.body_offset, 8);
    if (static_cast<long long>(sizes[0]) > have - 8) {
      throw InputError(path, 0, "truncated binary_compressed PCD: " + std::to_string(sizes[0]) +
                                    " compressed bytes declared, " + std::to_string(have - 8) + " in the file");
    }
    if (static_cast<long long>(sizes[1]) != need) {
      throw InputError(path, 0, "binary_compressed PCD: " + std::to_string(sizes[1]) +
                                    " uncompressed bytes declared, the header's fields and points need " +
                                    std::to_string(need));
    }
  }
  return h;
}

double ReadField(const pcl::PCLPointCloud2& cloud, const pcl::PCLPointField& f, std::size_t i) {
  const std::uint8_t* p = cloud.data.data() + i * cloud.point_step + f.offset;
  if (f.datatype == pcl::PCLPointField::FLOAT64) {
    double v;
    std::memcpy(&v, p, sizeof(v));
    return v;
  }
  float v;
  std::memcpy(&v, p, sizeof(v));
  return v;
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
      throw InputError(path, n, "more data lines than the header's POINTS = " + std::to_string(h.points));
    }
    if (tok.size() != columns) {
      throw InputError(path, n, "point " + std::to_string(read) + " has " + std::to_string(tok.size()) +
                                    " values, the header declares " + std::to_string(columns));
    }
    for (std::size_t k = 0; k < tok.size(); ++k) {
      double v = 0;
      if (!ParseDoubleToken(tok[k], &v)) {
        throw InputError(path, n, "column " + std::to_string(k + 1) + ": non-numeric token " + Quote(tok[k]));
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
      throw InputError(path, n, "point " + std::to_string(read - 1) + " has an infinite coordinate");
    }
    result.points.push_back(p);
  }
  if (read < h.points) {
    throw InputError(path, h.data_line + lines.line_number(),
                     "truncated PCD: " + std::to_string(read) + " of " + std::to_string(h.points) + " points");
  }
  return result;
}

}  // namespace

PcdReadResult ReadPcdPoints(const std::string& path) { return ParsePcdPoints(ReadWholeFile(path), path); }

PcdReadResult ParsePcdPoints(const std::string& text, const std::string& path) {
  if (Trim(text).empty()) throw InputError(path, 0, "empty file");
  const PcdHeader header = ParsePcdHeader(path, text);  // throws on what PCL would crash on
  if (header.data == "ascii") {
    PcdReadResult result = ReadAsciiBody(path, text, header);
    if (result.points.empty()) {
      throw InputError(path, 0, "no points: the PCD file has " + std::to_string(header.points) + " points, " +
                                    std::to_string(result.dropped_nan) + " of them NaN");
    }
    return result;
  }

  // Binary bodies by PCL, from the bytes in memory (the sizes were checked above, so PCL reads
  // nothing beyond them).
  pcl::PCLPointCloud2 cloud;
  int status = -1;
  try {
    pcl::PCDReader reader;
    std::istringstream stream(text, std::ios::binary);
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0, data_type = 0;
    unsigned int data_idx = 0;
    status = reader.readHeader(stream, cloud, origin, orientation, version, data_type, data_idx);
    if (status == 0 && (data_type == 0 || data_idx != header.body_offset)) {
      throw InputError(path, 0, "PCL reads this PCD header differently (body at byte " + std::to_string(data_idx) +
                                    ", expected " + std::to_string(header.body_offset) + ")");
    }
    if (status == 0) {
      status = reader.readBodyBinary(reinterpret_cast<const unsigned char*>(text.data()), cloud, version,
                                     data_type == 2, data_idx);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, 0, std::string("PCL cannot read the PCD file: ") + e.what());
  }
  if (status < 0) {
    throw InputError(path, 0, "PCL cannot read the PCD file (status " + std::to_string(status) +
                                  "; see PCL's message above)");
  }
  const pcl::PCLPointField* xyz[3] = {nullptr, nullptr, nullptr};
  for (const auto& f : cloud.fields) {
    for (int a = 0; a < 3; ++a) {
      if (f.name == std::string(1, "xyz"[a]) &&
          (f.datatype == pcl::PCLPointField::FLOAT32 || f.datatype == pcl::PCLPointField::FLOAT64)) {
        xyz[a] = &f;
      }
    }
  }
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (xyz[0] == nullptr || xyz[1] == nullptr || xyz[2] == nullptr ||
      cloud.data.size() < n * cloud.point_step) {
    throw InputError(path, 0, "PCL returned a cloud without float x, y, z data");
  }
  PcdReadResult result;
  result.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p(ReadField(cloud, *xyz[0], i), ReadField(cloud, *xyz[1], i), ReadField(cloud, *xyz[2], i));
    if (p.hasNaN()) {
      ++result.dropped_nan;
      continue;
    }
    if (!p.allFinite()) throw InputError(path, 0, "point " + std::to_string(i) + " has an infinite coordinate");
    result.points.push_back(p);
  }
  if (result.points.empty()) {
    throw InputError(path, 0, "no points: the PCD file has " + std::to_string(n) + " points, " +
                                  std::to_string(result.dropped_nan) + " of them NaN");
  }
  return result;
}

}  // namespace navspace::internal
