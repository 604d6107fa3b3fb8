// The --config file, checked line by line before CLI11 reads it: CLI11 skips what it does not
// know (an unknown key, a key spelled as in report.json, a line without '=', an unknown or
// unclosed section), so a typo would silently leave an option at its default.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli/args.h"
#include "navspace/core/error.h"

namespace navspace::cli {
namespace {

std::string Trimmed(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

}  // namespace

std::string CheckConfigFile(const CLI::App& app, const std::string& path, ConfigOrigins* origins) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path, 0, "a folder, not a config file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the config file (missing or not readable)");
  // Read once (a pipe gives its bytes only once) and bounded (a device never ends).
  constexpr size_t kMaxBytes = size_t{1} << 20;
  std::string text;
  char buf[1 << 16];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
    text.append(buf, static_cast<size_t>(in.gcount()));
    if (text.size() > kMaxBytes) {
      throw InputError(path, 0, "over 1 MiB: not a config file? (they hold a few option lines)");
    }
  }
  CheckConfigText(app, text, path, origins);
  return text;
}

void CheckConfigText(const CLI::App& app, const std::string& text, const std::string& path,
                     ConfigOrigins* origins) {
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) {
    throw InputError(
        path, 1, "the config file starts with a byte order mark: save it as plain UTF-8 or ASCII");
  }
  const std::vector<const CLI::App*> subcommands =
      app.get_subcommands([](const CLI::App*) { return true; });
  const CLI::App* section = nullptr;  // options before any section belong to no subcommand
  std::map<std::string, long> seen;   // "[section] key" -> line, for keys given twice
  std::istringstream lines(text);
  std::string raw;
  long n = 0;
  while (std::getline(lines, raw)) {
    ++n;
    if (std::any_of(raw.begin(), raw.end(), [](char c) {
          const unsigned char u = static_cast<unsigned char>(c);
          return (u < 0x20 && c != '\t' && c != '\r') || u == 0x7f;
        })) {
      throw InputError(path, n, "control characters in the config file: not a text file?");
    }
    const std::string line = Trimmed(raw);
    if (line.empty() || line[0] == '#' || line[0] == ';') continue;
    if (line[0] == '[') {
      if (line.back() != ']')
        throw InputError(path, n, "unclosed section " + line + ": expected [name]");
      const std::string name = Trimmed(line.substr(1, line.size() - 2));
      section = nullptr;
      for (const CLI::App* sub : subcommands) {
        if (sub->get_name() == name) section = sub;
      }
      if (section == nullptr) {
        std::string names;
        for (const CLI::App* sub : subcommands)
          names += (names.empty() ? "" : ", ") + sub->get_name();
        throw InputError(path, n, "unknown section [" + name + "]: expected one of " + names);
      }
      continue;
    }
    const size_t eq = line.find('=');
    if (eq == std::string::npos) {
      throw InputError(path, n, "expected 'name = value', found " + line);
    }
    std::string key = Trimmed(line.substr(0, eq));
    if (key.size() >= 2 && key.front() == '"' && key.back() == '"')
      key = key.substr(1, key.size() - 2);
    if (section == nullptr) {
      throw InputError(path, n,
                       "option " + key + " outside any section: put it under [build], [eval], ...");
    }
    if (section->get_option_no_throw("--" + key) == nullptr) {
      std::string hint;
      std::string dashed = key;
      std::replace(dashed.begin(), dashed.end(), '_', '-');
      if (dashed != key && section->get_option_no_throw("--" + dashed) != nullptr) {
        hint = " (options are spelled as on the command line: " + dashed + ")";
      }
      throw InputError(path, n,
                       "unknown option '" + key + "' in [" + section->get_name() + "]" + hint);
    }
    const auto [at, added] = seen.emplace("[" + section->get_name() + "] " + key, n);
    if (!added) {
      throw InputError(path, n,
                       "option '" + key + "' in [" + section->get_name() +
                           "] is given twice (line " + std::to_string(at->second) + " too)");
    }
    if (origins != nullptr) {
      (*origins)[section->get_name()]["--" + key] = path + ":" + std::to_string(n);
    }
  }
}

}  // namespace navspace::cli
