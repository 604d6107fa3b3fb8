#include "io/bal_internal.h"

#include "io/path_order_internal.h"
#include "io/text_internal.h"
#include "navspace/core/error.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace navspace::internal {
namespace {

// What a token is, for messages: "the camera count", "observation 12 x", "camera 3 r1". Put
// into words only for an error (building the name of every token took about a third of the
// reading: 150,000 strings for the street map).
struct TokenName {
  const char* kind;
  long long index = -1;  // none below 0
  const char* field = nullptr;
  std::string str() const {
    std::string s = kind;
    if (index >= 0) s += " " + std::to_string(index);
    if (field != nullptr) s += std::string(" ") + field;
    return s;
  }
};

class BalParser {
 public:
  BalParser(const std::string& path, std::string_view text) : path_(path), tok_(text) {}

  long line() const { return tok_.line(); }

  long long Int(const TokenName& what, long long min_value, long long max_value) {
    const std::string_view t = Token(what);
    long long v = 0;
    if (!ParseIntToken(t, &v)) {
      throw InputError(path_, tok_.line(), what.str() + ": expected an integer, found " + Quote(t));
    }
    if (v < min_value || v > max_value) {
      throw InputError(path_, tok_.line(),
                       what.str() + " = " + std::to_string(v) + " is out of range [" +
                           std::to_string(min_value) + ", " + std::to_string(max_value) + "]");
    }
    return v;
  }

  double Real(const TokenName& what) {
    const std::string_view t = Token(what);
    double v = 0;
    if (!ParseDoubleToken(t, &v)) {
      throw InputError(path_, tok_.line(), what.str() + ": non-numeric token " + Quote(t));
    }
    if (!std::isfinite(v)) {
      throw InputError(path_, tok_.line(), what.str() + ": non-finite value " + Quote(t));
    }
    return v;
  }

  void ExpectEnd() {
    std::string_view t;
    if (tok_.Next(&t)) {
      throw InputError(path_, tok_.line(),
                       "unexpected data " + Quote(t) +
                           " after the last point (counts in the header too small?)");
    }
  }

 private:
  std::string_view Token(const TokenName& what) {
    std::string_view t;
    if (!tok_.Next(&t)) {
      throw InputError(path_, tok_.line(), "truncated BAL file: it ends before " + what.str());
    }
    return t;
  }

  const std::string& path_;
  Tokenizer tok_;
};

}  // namespace

Mat3 RodriguesToMatrix(const Vec3& r) {
  // stableNorm: the squared norm of a finite vector overflows beyond 1.3e154 (a fuzzed file).
  const double theta = r.stableNorm();
  if (theta < 1e-12) {
    Mat3 R = Mat3::Identity();
    R(0, 1) = -r.z();
    R(0, 2) = r.y();
    R(1, 0) = r.z();
    R(1, 2) = -r.x();
    R(2, 0) = -r.y();
    R(2, 1) = r.x();
    return R;
  }
  return Eigen::AngleAxisd(theta, r / theta).toRotationMatrix();
}

BalProblem ReadBal(const std::string& path) { return ParseBal(ReadWholeFile(path), path); }

BalProblem ParseBal(const std::string& text, const std::string& path) {
  if (Trim(text).empty()) throw InputError(path, 0, "empty file");
  BalParser p(path, text);
  constexpr long long kMaxCount = 2'000'000'000;  // observations and points index into int32
  const long long ncams = p.Int({"the camera count"}, 1, kMaxCount);
  const long long npoints = p.Int({"the point count"}, 1, kMaxCount);
  const long long nobs = p.Int({"the observation count"}, 0, kMaxCount);

  // Counts come from the file: bound reservations by what the file can hold (>= 2 bytes a number).
  const std::size_t cap = text.size() / 8 + 1;
  std::vector<std::pair<std::int32_t, std::int32_t>> obs;
  obs.reserve(std::min<std::size_t>(static_cast<std::size_t>(nobs), cap));
  for (long long k = 0; k < nobs; ++k) {
    const auto cam =
        static_cast<std::int32_t>(p.Int({"observation", k, "camera index"}, 0, ncams - 1));
    const auto pt =
        static_cast<std::int32_t>(p.Int({"observation", k, "point index"}, 0, npoints - 1));
    p.Real({"observation", k, "x"});
    p.Real({"observation", k, "y"});
    obs.emplace_back(cam, pt);
  }

  Points centres;
  std::vector<Mat3> R_body_to_map;
  centres.reserve(std::min<std::size_t>(static_cast<std::size_t>(ncams), cap));
  R_body_to_map.reserve(centres.capacity());
  static const char* const kNames[9] = {"r1", "r2", "r3", "t1", "t2", "t3", "f", "k1", "k2"};
  for (long long c = 0; c < ncams; ++c) {
    double v[9];
    for (int i = 0; i < 9; ++i) v[i] = p.Real({"camera", c, kNames[i]});
    const Mat3 R = RodriguesToMatrix(Vec3(v[0], v[1], v[2]));  // world -> camera
    const Vec3 t(v[3], v[4], v[5]);
    const Vec3 centre = -R.transpose() * t;
    if (!centre.allFinite()) {
      throw InputError(
          path, p.line(),
          "camera " + std::to_string(c) + ": its centre -R^T t is not finite (t too large)");
    }
    centres.push_back(centre);
    // Body frame in the convention every navspace trajectory uses (x right, y down, z forward):
    // BAL's camera frame (looks down -z, y up) is that frame turned half a turn about x.
    R_body_to_map.push_back(R.transpose() * Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal());
  }

  BalProblem problem;
  problem.points.points.reserve(std::min<std::size_t>(static_cast<std::size_t>(npoints), cap));
  for (long long i = 0; i < npoints; ++i) {
    const double x = p.Real({"point", i, "X"});
    const double y = p.Real({"point", i, "Y"});
    const double z = p.Real({"point", i, "Z"});
    problem.points.points.emplace_back(x, y, z);
  }
  p.ExpectEnd();

  problem.path_order = OrderAlongPath(centres);
  std::vector<std::int32_t> path_index(centres.size());
  problem.cameras.reserve(centres.size());
  for (std::size_t k = 0; k < problem.path_order.size(); ++k) {
    const int c = problem.path_order[k];
    path_index[c] = static_cast<std::int32_t>(k);
    Pose pose;
    pose.position = centres[c];
    pose.orientation = Eigen::Quaterniond(R_body_to_map[c]).normalized();
    pose.has_orientation = true;
    problem.cameras.push_back(pose);
  }
  problem.points.observations.reserve(obs.size());
  for (const auto& [cam, pt] : obs) problem.points.observations.push_back({path_index[cam], pt});
  return problem;
}

long LooksLikeBalWithBadHeader(std::string_view text) {
  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> tok;
  long header_line = 0;
  int observations = 0;
  while (lines.Next(&line) && observations < 50) {
    SplitWhitespace(line, &tok);
    if (tok.empty()) continue;
    if (header_line == 0) {
      header_line = lines.line_number();
      if (tok.size() == 4) return 0;  // then it is like the lines below it: no header at all
      continue;
    }
    long long cam = 0, pt = 0;
    double x = 0, y = 0;
    if (!(tok.size() == 4 && ParseIntToken(tok[0], &cam) && ParseIntToken(tok[1], &pt) &&
          cam >= 0 && pt >= 0 && ParseDoubleToken(tok[2], &x) && ParseDoubleToken(tok[3], &y))) {
      break;
    }
    ++observations;
  }
  // Observation lines follow: a real header would have been read by LooksLikeBal.
  return observations >= 3 && !LooksLikeBal(text) ? header_line : 0;
}

bool LooksLikeBal(std::string_view text) {
  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> tok;
  long long counts[3] = {0, 0, 0};
  bool have_header = false;
  while (lines.Next(&line)) {
    SplitWhitespace(line, &tok);
    if (tok.empty()) continue;  // dubrovnik files have a blank line after the header
    if (!have_header) {
      if (tok.size() != 3) return false;
      for (int i = 0; i < 3; ++i) {
        if (!ParseIntToken(tok[i], &counts[i]) || counts[i] < 0) return false;
      }
      if (counts[0] == 0 || counts[1] == 0) return false;
      have_header = true;
      continue;
    }
    if (counts[2] == 0) {
      // Camera parameters follow directly: one or more numbers per line.
      double v = 0;
      return ParseDoubleToken(tok[0], &v);
    }
    long long cam = 0, pt = 0;
    double x = 0, y = 0;
    return tok.size() == 4 && ParseIntToken(tok[0], &cam) && ParseIntToken(tok[1], &pt) &&
           cam >= 0 && cam < counts[0] && pt >= 0 && pt < counts[1] &&
           ParseDoubleToken(tok[2], &x) && ParseDoubleToken(tok[3], &y);
  }
  return false;
}

}  // namespace navspace::internal
