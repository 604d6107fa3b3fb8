#pragma once
// Private helpers of the io/ readers: whole-file reads, line iteration, fast number parsing.
// Every function that rejects input throws navspace::InputError naming the file and 1-based line.

#include "navspace/core/error.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace navspace::internal {

/// The start checks (ReadWholeFile's `magic` and `text_until`) of the formats whose text header
/// may be followed by binary data: a PLY begins with "ply" and its header ends at "end_header",
/// a PCD's header ends at its DATA line.
inline constexpr std::string_view kPlyMagic = "ply";
inline constexpr std::string_view kPlyHeaderEnd = "end_header";
inline constexpr std::string_view kPcdHeaderEnd = "DATA";

/// The largest regular file the readers take (4 GiB: about 1e8 points as text). Beyond it,
/// InputError with the size and the limit, before the file is read.
inline constexpr std::uint64_t kMaxMapFileBytes = std::uint64_t{4} << 30;

/// The whole file as bytes. Throws InputError(path, 0, ...) if it is missing, a directory or
/// unreadable; InputError(path, line, ...) before reading on where its first 64 KiB (up to
/// `text_until`, a binary format's header end, where given) hold a control byte: random or
/// binary data is refused after 64 KiB, not after a gigabyte. A text format (`text_until`
/// empty) is checked on as it is read, so zeros after a valid start are refused where they begin.
/// With `magic` given, a non-empty file must begin with it (PLY's "ply": "not a PLY file").
/// `text_until` "\n" is for a format not known yet: the 64 KiB are checked up to a PLY or PCD
/// header's end where one is there, whole otherwise. A regular file over kMaxMapFileBytes is
/// refused; a stream is read to 1 GiB at most.
std::string ReadWholeFile(const std::string& path, std::string_view magic = {},
                          std::string_view text_until = {});

/// At least `max_bytes` from the start of the file (for format sniffing), more where no line has
/// ended by then (up to 16 MiB, then InputError). Same errors as ReadWholeFile, and InputError
/// for a pipe or device, which such a read would consume (the message asks for the format,
/// naming `format_option`). `*truncated` (if given) tells whether the file is longer than what
/// was read.
std::string ReadFilePrefix(const std::string& path, std::size_t max_bytes, bool* truncated,
                           const std::string& format_option);

/// The whole content of a pipe or device, read once (bounded as ReadWholeFile), so detection and
/// reading share it; nullopt for a regular file, a folder or a missing path.
/// `magic` and `text_until` as for ReadWholeFile; for a format not yet known, "\n" (the first
/// line is text: a binary PLY or PCD may follow its header).
std::optional<std::string> ReadIfStream(const std::string& path, std::string_view magic = {},
                                        std::string_view text_until = "\n");

/// The prefix of `bytes` DetectPointFormat and DetectTrajectoryFormat look at: `max_bytes`, or
/// through the first line end where that comes later. *truncated: bytes go on after it.
std::string_view SniffPrefix(std::string_view bytes, std::size_t max_bytes, bool* truncated);

/// Iterates over the lines of a buffer. A line ends at "\n", "\r\n" or a lone "\r" (files from
/// old Mac tools, or edited on several systems), which is not part of it.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}
  /// Stores the next line in *line and returns true; false at the end of the buffer. A final
  /// line without '\n' is still a line; an empty buffer has no lines.
  bool Next(std::string_view* line);
  /// 1-based number of the line that Next() returned last.
  long line_number() const { return line_number_; }
  /// Bytes from the start of the buffer through the end of the last line's line end (where a
  /// binary body after a header starts).
  std::size_t offset() const { return pos_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  long line_number_ = 0;
  // The first '\n' at or after pos_ (text_.size() if none), found once for all the lines of an
  // old Mac file ('\r' only) before it; valid once a line was read (pos_ > 0) while
  // newline_ >= pos_.
  std::size_t newline_ = 0;
};

std::string_view Trim(std::string_view s);

/// Blank, or its first non-blank character is '#'.
bool IsBlankOrComment(std::string_view line);

/// Parses the whole token as a finite or non-finite double (a leading '+' is allowed). False if
/// any character is left over.
bool ParseDoubleToken(std::string_view token, double* value);

/// Parses the whole token as a decimal integer (a leading '+' is allowed).
bool ParseIntToken(std::string_view token, long long* value);

/// Splits a data line into numbers. Separators: spaces, tabs and commas; a '#' starts a comment
/// that runs to the end of the line. Throws InputError(file, line, ...) naming the column and the
/// token for a non-numeric token, and for NaN or Inf values.
void ParseNumberLine(std::string_view text, const std::string& file, long line,
                     std::vector<double>* numbers);

/// Whitespace tokens of a line (no comment handling, no commas).
void SplitWhitespace(std::string_view text, std::vector<std::string_view>* tokens);

/// Streams whitespace-separated tokens over a buffer with their line numbers (for BAL, whose
/// layout is newline-agnostic).
class Tokenizer {
 public:
  explicit Tokenizer(std::string_view text) : text_(text) {}
  /// False at the end of the buffer.
  bool Next(std::string_view* token);
  /// 1-based line of the token that Next() returned last; after the end, the line of the last
  /// token (1 for a buffer without tokens).
  long line() const { return token_line_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  long current_line_ = 1;
  long token_line_ = 1;
  long last_token_line_ = 1;
  bool seen_token_ = false;
};

/// The numbers of the first `max_lines` data lines of a file prefix (comments and blank lines
/// skipped; the last line is dropped if `truncated`, since it may be cut). False if a line does
/// not parse as finite numbers: the caller then cannot tell the format from content; *why and
/// *why_line (if given) then say why and which line.
bool SniffNumberLines(std::string_view text, bool truncated, std::size_t max_lines,
                      std::vector<std::vector<double>>* lines, std::string* why = nullptr,
                      long* why_line = nullptr);

/// Lower-case ASCII copy.
std::string ToLower(std::string_view s);

/// "'tok'" with long tokens shortened, for messages.
std::string Quote(std::string_view token);

/// Shortest round-trip text of a double, for messages.
std::string FormatNumber(double value);

}  // namespace navspace::internal
