#pragma once
// A streaming JSON writer for the large files navspace writes (regions.json: 2 MB for the
// built-in world), straight into one string: nlohmann's document model took 28 ms to build and
// dump it, one allocation per number. Numbers are written as nlohmann writes them (the shortest
// text that reads back to the same double, with ".0" on whole numbers; null for NaN and
// infinities), so readers see the same values.

#include <charconv>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "navspace/core/error.h"

namespace navspace::internal {

class JsonWriter {
 public:
  /// Arrays of numbers go on one line; arrays of arrays or objects one element per line.
  enum class Layout { kInline, kLines };

  void BeginObject() { Open('{', Layout::kLines); }
  void EndObject() { Close('}'); }
  void BeginArray(Layout layout = Layout::kInline) { Open('[', layout); }
  void EndArray() { Close(']'); }

  /// The key of the next value in an object.
  void Key(std::string_view name) {
    Separate();
    Quoted(name);
    out_ += ": ";
    after_key_ = true;
  }

  void Number(double v) {
    Separate();
    if (!std::isfinite(v)) {
      out_ += "null";
      return;
    }
    char buf[32];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
    NAVSPACE_DEMAND(ec == std::errc(), "to_chars failed");
    const std::string_view text(buf, static_cast<size_t>(end - buf));
    out_ += text;
    // A number that reads as an integer gets ".0" (a loop: find_first_of calls memchr once per
    // character).
    bool has_point_or_exponent = false;
    for (const char c : text) has_point_or_exponent |= c == '.' || c == 'e';
    if (!has_point_or_exponent) out_ += ".0";
  }
  void Integer(long long v) {
    Separate();
    char buf[24];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
    NAVSPACE_DEMAND(ec == std::errc(), "to_chars failed");
    out_.append(buf, end);
  }
  void Bool(bool v) {
    Separate();
    out_ += v ? "true" : "false";
  }
  void Null() {
    Separate();
    out_ += "null";
  }
  void String(std::string_view s) {
    Separate();
    Quoted(s);
  }
  /// A value already in JSON (one line, as nlohmann's dump() gives it).
  void Raw(std::string_view json) {
    Separate();
    out_ += json;
  }
  /// Key and value in one call.
  void NumberField(std::string_view name, double v) {
    Key(name);
    Number(v);
  }
  void IntegerField(std::string_view name, long long v) {
    Key(name);
    Integer(v);
  }
  void StringField(std::string_view name, std::string_view v) {
    Key(name);
    String(v);
  }
  /// Three numbers as an inline array.
  template <typename V>
  void Vector3(const V& v) {
    BeginArray();
    Number(v.x());
    Number(v.y());
    Number(v.z());
    EndArray();
  }

  /// A writer for a part of this document at the current place, written elsewhere (in parallel)
  /// and spliced back in order with Splice(): it starts inside this writer's open levels;
  /// `first` says whether it writes the first values of the innermost one.
  JsonWriter Part(bool first) const {
    JsonWriter w;
    w.stack_ = stack_;
    if (!w.stack_.empty()) w.stack_.back().empty = first;
    return w;
  }
  /// The text written (the writer back at the levels it started in).
  std::string Fragment() { return std::move(out_); }
  /// Text from a writer made by Part() at this writer's place, appended as its values.
  void Splice(std::string_view fragment) {
    if (fragment.empty()) return;
    NAVSPACE_DEMAND(!stack_.empty(), "JsonWriter: nothing open to splice into");
    out_ += fragment;
    stack_.back().empty = false;
  }
  void Reserve(size_t bytes) { out_.reserve(bytes); }

  /// The text, with a final newline; the writer must be back at the top level.
  std::string Finish() {
    NAVSPACE_DEMAND(stack_.empty(), "JsonWriter: unclosed object or array");
    out_ += '\n';
    return std::move(out_);
  }

 private:
  struct Level {
    Layout layout;
    bool empty = true;
  };

  void Open(char c, Layout layout) {
    Separate();
    out_ += c;
    stack_.push_back({layout});
  }
  void Close(char c) {
    NAVSPACE_DEMAND(!stack_.empty(), "JsonWriter: nothing to close");
    const Level level = stack_.back();
    stack_.pop_back();
    if (level.layout == Layout::kLines && !level.empty) NewLine();
    out_ += c;
  }
  // The comma and line break before a value or key.
  void Separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (stack_.empty()) return;
    Level& level = stack_.back();
    if (!level.empty) out_ += level.layout == Layout::kLines ? "," : ", ";
    level.empty = false;
    if (level.layout == Layout::kLines) NewLine();
  }
  void NewLine() {
    out_ += '\n';
    out_.append(stack_.size(), ' ');
  }
  void Quoted(std::string_view s) {
    out_ += '"';
    for (const char ch : s) {
      const unsigned char u = static_cast<unsigned char>(ch);
      if (ch == '"' || ch == '\\') {
        out_ += '\\';
        out_ += ch;
      } else if (u < 0x20) {
        static const char* kHex = "0123456789abcdef";
        out_ += "\\u00";
        out_ += kHex[u >> 4];
        out_ += kHex[u & 15];
      } else {
        out_ += ch;
      }
    }
    out_ += '"';
  }

  std::string out_;
  std::vector<Level> stack_;
  bool after_key_ = false;
};

}  // namespace navspace::internal
