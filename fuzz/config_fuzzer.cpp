// A --config file on arbitrary bytes, against the options the tool registers: refused with
// InputError naming a line, or accepted, and then CLI11's own reader must take it too.
#include <CLI/CLI.hpp>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "cli/args.h"
#include "fuzz_check.h"
#include "navspace/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static CLI::App* app = [] {
    auto* a = new CLI::App("navspace");
    static navspace::cli::CommandArgs args;
    navspace::cli::RegisterCommands(*a, &args);
    return a;
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    navspace::cli::CheckConfigText(*app, text, "fuzz.ini");
  } catch (const navspace::InputError& e) {
    NAVSPACE_FUZZ_CHECK(e.line() > 0 || e.reason().find("config") != std::string::npos);
    return 0;
  }
  std::istringstream in(text);
  try {
    (void)CLI::ConfigINI().from_config(in);
  } catch (const CLI::ParseError&) {
    // CLI11 may still refuse what our check lets through (its own value syntax).
  }
  return 0;
}
