#include "io/text_internal.h"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace navspace::internal {
namespace {

std::ifstream OpenForReading(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path, 0, "is a directory, expected a file");
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw InputError(
        path, 0,
        std::string("cannot open file: ") + (err != 0 ? std::strerror(err) : "unknown error"));
  }
  return in;
}

constexpr bool IsSeparator(char c) {
  return c == ' ' || c == '\t' || c == ',' || c == '\r' || c == '\v' || c == '\f';
}
constexpr bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

// A byte class as a table, for the loops over every byte of a file (the tokenizer's and the
// number lines': a sixth of reading a BAL problem went to testing bytes one comparison at a time).
// Made at compile time: no initialisation order to depend on.
template <bool (*kIs)(char)>
struct ByteClass {
  bool in[256] = {};
  constexpr ByteClass() {
    for (int c = 0; c < 256; ++c) in[c] = kIs(static_cast<char>(c));
  }
  bool operator()(char c) const { return in[static_cast<unsigned char>(c)]; }
};
constexpr ByteClass<IsSpace> kIsSpace;
constexpr ByteClass<IsSeparator> kIsSeparator;

// Every format read here starts with a line (a header or data) ending within this many bytes.
constexpr std::size_t kMaxFirstLine = std::size_t{16} << 20;

// Without a branch (bitwise, not short-circuit), so AnyControlByte's loop vectorises.
bool IsControlByte(char c) {
  const unsigned char u = static_cast<unsigned char>(c);
  return ((u < 0x20) & (u != '\t') & (u != '\n') & (u != '\r')) | (u == 0x7f);
}

// Whether any of the n bytes at p is a control byte: one pass without a branch a byte (a loop
// the compiler vectorises; a search stopping at the first took an eighth of reading a text map).
bool AnyControlByte(const char* p, std::size_t n) {
  unsigned any = 0;
  for (std::size_t i = 0; i < n; ++i) any |= static_cast<unsigned>(IsControlByte(p[i]));
  return any != 0;
}

// InputError naming the line of the first control byte (not tab, CR or LF) in text[begin, end),
// if there is one. Lines are counted only then.
void CheckControlBytes(const std::string& path, std::string_view text, std::size_t begin,
                       std::size_t end, const char* where = "the text") {
  // Blocks of 4 KiB, each searched byte by byte only where it holds one.
  constexpr std::size_t kBlock = 4096;
  std::size_t at = begin;
  while (at < end && !AnyControlByte(text.data() + at, std::min(kBlock, end - at))) at += kBlock;
  if (at >= end) return;
  const auto bad = std::find_if(text.begin() + static_cast<std::ptrdiff_t>(at),
                                text.begin() + static_cast<std::ptrdiff_t>(end), IsControlByte);
  if (bad == text.begin() + static_cast<std::ptrdiff_t>(end)) return;
  const long line = 1 + static_cast<long>(std::count(text.begin(), bad, '\n'));
  char hex[8];
  std::snprintf(hex, sizeof(hex), "0x%02x", static_cast<unsigned char>(*bad));
  throw InputError(path, line,
                   std::string("control byte ") + hex + " in " + where +
                       ": binary or random data, not a map file of this format");
}

std::string FormatBytes(std::uint64_t bytes) {
  char buf[32];
  if (bytes >= (std::uint64_t{1} << 30)) {
    std::snprintf(buf, sizeof(buf), "%.1f GiB", static_cast<double>(bytes) / (1 << 30));
  } else {
    std::snprintf(buf, sizeof(buf), "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
  }
  return buf;
}

// Checks the start of a file before the rest is read: the file begins with `magic` where one
// is given, and its first 64 KiB (up to `text_until` where given: a binary format's header end)
// hold no control bytes. Random data fails at once: its first line is often short enough to
// pass alone, its first 64 KiB never.
void CheckStart(const std::string& path, std::string_view start, std::string_view magic,
                std::string_view text_until) {
  if (!magic.empty() && !start.empty() && start.substr(0, magic.size()) != magic) {
    std::string name(magic);
    for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    throw InputError(
        path, 1, "not a " + name + " file (it does not begin with '" + std::string(magic) + "')");
  }
  const char* where = text_until.empty() ? "the text" : "the header";
  if (text_until == "\n") {
    // The format is not known yet: only a PLY or PCD header may be followed by binary data. A
    // start that holds neither header's end is text all through.
    const std::size_t end =
        std::min(start.find(kPlyHeaderEnd), start.find(std::string(kPcdHeaderEnd) + " "));
    if (end == std::string_view::npos) {
      where = "the text";
    } else {
      start = start.substr(0, end);
    }
  } else if (!text_until.empty()) {
    start = start.substr(0, start.find(text_until));
  }
  CheckControlBytes(path, start, 0, start.size(), where);
}

}  // namespace

std::string ReadWholeFile(const std::string& path, std::string_view magic,
                          std::string_view text_until) {
  constexpr std::size_t kStart = std::size_t{1} << 16;  // checked before the rest is read
  std::ifstream in = OpenForReading(path);
  std::string data;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size > 0) {
    const std::size_t first = std::min(static_cast<std::size_t>(size), kStart);
    data.resize(first);
    in.read(data.data(), static_cast<std::streamsize>(first));
    if (static_cast<std::size_t>(in.gcount()) != first) {
      throw InputError(path, 0, "cannot read file (read error)");
    }
    CheckStart(path, data, magic, text_until);
    if (static_cast<std::uint64_t>(size) > kMaxMapFileBytes) {
      throw InputError(path, 0,
                       "the file has " + FormatBytes(static_cast<std::uint64_t>(size)) +
                           ", beyond the " + FormatBytes(kMaxMapFileBytes) +
                           " navspace reads (about 1e8 points as text): thin the cloud first "
                           "(a voxel grid), or split the map");
    }
    data.resize(static_cast<std::size_t>(size));
    // The rest in chunks; a text format is checked chunk by chunk as it arrives, so a file that
    // turns into zeros or binary after a valid start (a sparse or truncated copy) is refused
    // where that begins, before gigabytes are read.
    constexpr std::size_t kChunk = std::size_t{16} << 20;
    for (std::size_t at = first; at < data.size();) {
      const std::size_t n = std::min(kChunk, data.size() - at);
      in.read(data.data() + at, static_cast<std::streamsize>(n));
      if (static_cast<std::size_t>(in.gcount()) != n) {
        throw InputError(path, 0, "cannot read file (read error)");
      }
      if (text_until.empty()) CheckControlBytes(path, data, at, at + n);
      at += n;
    }
  } else {
    // Not seekable (a pipe or a device) or empty: read what is there, up to kMaxStreamBytes
    // (/dev/zero never ends).
    constexpr std::size_t kMaxStreamBytes = std::size_t{1} << 30;
    in.clear();  // the failed seek on a pipe set failbit; nothing was consumed
    char buf[1 << 16];
    bool line_seen = false, start_checked = false;
    while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
      data.append(buf, static_cast<std::size_t>(in.gcount()));
      if (start_checked && text_until.empty()) {
        CheckControlBytes(path, data, data.size() - static_cast<std::size_t>(in.gcount()),
                          data.size());
      }
      if (!start_checked && data.size() >= kStart) {
        CheckStart(path, data, magic, text_until);
        start_checked = true;
      }
      // A stream without a line end in its first 16 MiB (/dev/zero) is no file of ours, and
      // need not be read to 1 GiB to know.
      if (!line_seen && data.size() >= kMaxFirstLine) {
        if (data.find_first_of("\r\n") == std::string::npos) {
          throw InputError(path, 1,
                           "no line end in the first 16 MiB of a stream (a pipe or device): not "
                           "a map file?");
        }
        line_seen = true;
      }
      if (data.size() > kMaxStreamBytes) {
        throw InputError(path, 0,
                         "more than 1 GiB read from a stream without an end (a pipe or device): "
                         "not a map file?");
      }
    }
  }
  if (in.bad()) throw InputError(path, 0, "cannot read file (read error)");
  if (size <= 0)
    CheckStart(path, data, magic, text_until);  // a stream shorter than the check's window
  return data;
}

std::string ReadFilePrefix(const std::string& path, std::size_t max_bytes, bool* truncated,
                           const std::string& format_option) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec) &&
      !std::filesystem::is_directory(path, ec)) {
    throw InputError(
        path, 0,
        "is a pipe or device: its format cannot be told by content without consuming it; "
        "pass the format explicitly (" +
            format_option + ")");
  }
  std::ifstream in = OpenForReading(path);
  std::string data;
  // At least max_bytes, and more where no line has ended yet (an ORB-SLAM keyframe line can be
  // longer than the prefix), up to kMaxFirstLine.
  std::size_t want = max_bytes;
  while (true) {
    const std::size_t have = data.size();
    data.resize(want);
    in.read(data.data() + have, static_cast<std::streamsize>(want - have));
    data.resize(have + static_cast<std::size_t>(in.gcount()));
    if (in.bad()) throw InputError(path, 0, "cannot read file (read error)");
    const bool more = data.size() == want && in.peek() != std::char_traits<char>::eof();
    if (truncated != nullptr) *truncated = more;
    if (!more || data.find_first_of("\r\n") != std::string::npos) break;
    if (want >= kMaxFirstLine) {
      throw InputError(path, 1,
                       "no line end in the first 16 MiB: not a text file of lines, or pass "
                       "the format explicitly (" +
                           format_option + ")");
    }
    want = std::min(kMaxFirstLine, want * 4);
  }
  return data;
}

std::optional<std::string> ReadIfStream(const std::string& path, std::string_view magic,
                                        std::string_view text_until) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status) || std::filesystem::is_regular_file(status) ||
      std::filesystem::is_directory(status)) {
    return std::nullopt;
  }
  return ReadWholeFile(path, magic, text_until);
}

std::string_view SniffPrefix(std::string_view bytes, std::size_t max_bytes, bool* truncated) {
  std::size_t n = std::min(bytes.size(), max_bytes);
  if (n < bytes.size() && bytes.substr(0, n).find_first_of("\r\n") == std::string_view::npos) {
    const std::size_t end = bytes.find_first_of("\r\n");
    n = end == std::string_view::npos ? bytes.size() : end + 1;
  }
  *truncated = n < bytes.size();
  return bytes.substr(0, n);
}

bool LineReader::Next(std::string_view* line) {
  if (pos_ >= text_.size()) return false;
  // A line ends at the first '\r' or '\n'. Two memchr scans (string_view::find_first_of calls
  // memchr on its set once per character: a third of the time of reading an ORB-SLAM dump).
  if (pos_ == 0 || newline_ < pos_) {
    const void* nl = std::memchr(text_.data() + pos_, '\n', text_.size() - pos_);
    newline_ =
        nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - text_.data()) : text_.size();
  }
  const void* cr = std::memchr(text_.data() + pos_, '\r', newline_ - pos_);
  const std::size_t end =
      cr ? static_cast<std::size_t>(static_cast<const char*>(cr) - text_.data()) : newline_;
  *line = text_.substr(pos_, end - pos_);
  if (end >= text_.size()) {
    pos_ = text_.size();
  } else {
    pos_ = end + 1;
    if (text_[end] == '\r' && pos_ < text_.size() && text_[pos_] == '\n') ++pos_;  // "\r\n"
  }
  ++line_number_;
  return true;
}

std::string_view Trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && IsSpace(s[b])) ++b;
  while (e > b && IsSpace(s[e - 1])) --e;
  return s.substr(b, e - b);
}

bool IsBlankOrComment(std::string_view line) {
  const std::string_view t = Trim(line);
  return t.empty() || t.front() == '#';
}

bool ParseDoubleToken(std::string_view token, double* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(first, last, *value);
  if (ec == std::errc::result_out_of_range) {
    // from_chars leaves the value alone on overflow; report it as infinite so the caller's
    // finiteness check names it. Underflow to zero or a denormal is harmless.
    double mantissa_sign = token.front() == '-' ? -1.0 : 1.0;
    const std::size_t e = token.find_first_of("eE");
    if (e != std::string_view::npos && e + 1 < token.size() && token[e + 1] == '-') {
      *value = 0.0 * mantissa_sign;
    } else {
      *value = mantissa_sign * HUGE_VAL;
    }
    return ptr == last;
  }
  return ec == std::errc() && ptr == last;
}

bool ParseIntToken(std::string_view token, long long* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const char* last = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), last, *value);
  return ec == std::errc() && ptr == last;
}

void ParseNumberLine(std::string_view text, const std::string& file, long line,
                     std::vector<double>* numbers) {
  numbers->clear();
  if (text.substr(0, 3) == "\xEF\xBB\xBF") {
    throw InputError(file, line, "starts with a UTF-8 byte order mark: save the file without it");
  }
  const std::size_t hash = text.find('#');
  if (hash != std::string_view::npos) text = text.substr(0, hash);
  std::size_t i = 0;
  const std::size_t n = text.size();
  while (i < n) {
    while (i < n && kIsSeparator(text[i])) ++i;
    if (i >= n) break;
    std::size_t j = i;
    while (j < n && !kIsSeparator(text[j])) ++j;
    const std::string_view token = text.substr(i, j - i);
    double v = 0.0;
    const std::size_t column = numbers->size() + 1;
    if (!ParseDoubleToken(token, &v)) {
      throw InputError(file, line,
                       "column " + std::to_string(column) + ": non-numeric token " + Quote(token));
    }
    if (!std::isfinite(v)) {
      throw InputError(file, line,
                       "column " + std::to_string(column) + ": non-finite value " + Quote(token));
    }
    numbers->push_back(v);
    i = j;
  }
}

void SplitWhitespace(std::string_view text, std::vector<std::string_view>* tokens) {
  tokens->clear();
  std::size_t i = 0;
  const std::size_t n = text.size();
  while (i < n) {
    while (i < n && IsSpace(text[i])) ++i;
    if (i >= n) break;
    std::size_t j = i;
    while (j < n && !IsSpace(text[j])) ++j;
    tokens->push_back(text.substr(i, j - i));
    i = j;
  }
}

bool Tokenizer::Next(std::string_view* token) {
  const std::size_t n = text_.size();
  const char* const text = text_.data();
  while (pos_ < n && kIsSpace(text[pos_])) {
    // A line ends at "\n", "\r\n" or a lone "\r", as for LineReader.
    if (text[pos_] == '\n' || (text[pos_] == '\r' && (pos_ + 1 >= n || text[pos_ + 1] != '\n')))
      ++current_line_;
    ++pos_;
  }
  if (pos_ >= n) {
    // At the end, name the line of the last token: "the file ends at line N" reads naturally.
    if (seen_token_) token_line_ = last_token_line_;
    return false;
  }
  token_line_ = current_line_;
  last_token_line_ = current_line_;
  seen_token_ = true;
  const std::size_t start = pos_;
  while (pos_ < n && !kIsSpace(text[pos_])) ++pos_;
  *token = text_.substr(start, pos_ - start);
  return true;
}

bool SniffNumberLines(std::string_view text, bool truncated, std::size_t max_lines,
                      std::vector<std::vector<double>>* out, std::string* why, long* why_line) {
  out->clear();
  if (truncated) {
    const std::size_t last_newline = text.find_last_of("\r\n");
    text =
        last_newline == std::string_view::npos ? std::string_view() : text.substr(0, last_newline);
  }
  LineReader lines(text);
  std::string_view line;
  std::vector<double> numbers;
  while (out->size() < max_lines && lines.Next(&line)) {
    if (IsBlankOrComment(line)) continue;
    try {
      ParseNumberLine(line, "", lines.line_number(), &numbers);
    } catch (const InputError& e) {
      if (why != nullptr) *why = e.reason();
      if (why_line != nullptr) *why_line = lines.line_number();
      return false;
    }
    out->push_back(numbers);
  }
  return true;
}

std::string ToLower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

std::string Quote(std::string_view token) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  if (token.size() > kMax) {
    out.append(token.substr(0, kMax));
    out += "...";
  } else {
    out.append(token);
  }
  // Keep messages printable if the token is binary garbage.
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  }
  return out + "'";
}

std::string FormatNumber(double value) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  if (ec != std::errc()) return "?";
  return std::string(buf, ptr);
}

}  // namespace navspace::internal
