// navspace: the command line tool, a thin shell over the library.
//   navspace build     [--points FILE] [--trajectory FILE] [--out DIR] ...   (no inputs: built-in
//   world) navspace eval      --map DIR [--truth FILE] navspace demo-data --out DIR [--world NAME]
//   navspace regulate  --map DIR [--leaf L] [--no-smooth] ...
//   navspace plan      --map DIR [--start x,y,z] [--goal x,y,z] [--planner NAME]
//
// The program itself parses the command line, prints help and checks a --config file (args.h,
// no navspace library); it loads a commands module only to run a subcommand. So `navspace
// --help` or a typo costs a few milliseconds, not the 80 ms of loading those libraries. Build
// (without --dense), eval and demo-data run from the core module, which links navspace's core
// library alone; plan and export from the planning module (OMPL, FCL, Ipopt, about 20 ms to
// load); build --dense and regulate from the whole one, which links PCL's surface methods and
// so VTK (about 50 ms). See src/cli/CMakeLists.txt.
#include <CLI/CLI.hpp>
#include <dlfcn.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <sys/mman.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli/args.h"
#include "navspace/core/error.h"

namespace {

// The folder of this program (/proc/self/exe), with a trailing '/'.
std::string ProgramFolder() {
  std::vector<char> buf(PATH_MAX + 1, '\0');
  const ssize_t n = readlink("/proc/self/exe", buf.data(), PATH_MAX);
  if (n <= 0) return "";
  const std::string path(buf.data(), static_cast<size_t>(n));
  return path.substr(0, path.rfind('/') + 1);
}

using RunFunction = int (*)(const char*, const void*);

// The commands module `command` needs: the core one (navspace's core library alone) for build
// without --dense, eval and demo-data; the planning one (the planners, no PCL surface methods)
// for plan and export; the whole one for the rest (build --dense, regulate).
const char* CommandsModule(const std::string& command, const navspace::cli::CommandArgs& args) {
  if ((command == "build" && !args.build.dense) || command == "eval" || command == "demo-data")
    return "navspace_core_commands.so";
#ifdef NAVSPACE_WITH_PLAN
  if (command == "plan" || command == "export") return "navspace_plan_commands.so";
#endif
  return "navspace_commands.so";
}

// The main heap on transparent huge pages. A build touches some 20 MB of fresh memory, and on
// 4 KiB pages its page faults cost a tenth of the process here (a virtual machine makes each
// fault dear, several microseconds): the ORB-SLAM2 map's build took 3,341 faults (22 MB
// resident) without, 1,200 with, the process 102 against 88 ms; the built-in world's 77
// against 61.
// Where the kernel offers transparent huge pages (transparent_hugepage "madvise" or "always"),
// blocks up to 32 MiB come from glibc's main heap (its largest mmap threshold), which is grown
// 256 MiB ahead and never trimmed, and that first stretch of heap (about 270 MiB) is advised to
// use huge pages; the untouched reserve costs no memory. Heap grown beyond it, and other threads'
// arenas, stay on small pages. Off with NAVSPACE_NO_HUGE_HEAP set, and where the heap is not
// glibc's (a sanitizer's or a preloaded allocator: the block must come from the break's heap).
// The program only: a program embedding the library chooses its own allocator. Returns the bytes
// advised (0: none), for report.json.
std::int64_t UseHugePageHeap() {
#if defined(__GLIBC__)
  if (std::getenv("NAVSPACE_NO_HUGE_HEAP") != nullptr) return 0;
  {
    std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string text;
    if (!std::getline(mode, text) || text.find("[never]") != std::string::npos) return 0;
  }
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  constexpr size_t kPad = size_t{256} << 20, kBlock = size_t{16} << 20;
  mallopt(M_TOP_PAD, kPad);
  // A block from the top of the heap, freed again: the heap's free top then runs from it to the
  // break, which the block's allocation moved.
  const uintptr_t break_before = reinterpret_cast<uintptr_t>(sbrk(0));
  void* block = std::malloc(kBlock);
  if (block == nullptr) return 0;
  const uintptr_t from = reinterpret_cast<uintptr_t>(block);
  std::free(block);
  const uintptr_t to = reinterpret_cast<uintptr_t>(sbrk(0));
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  if (!(to > break_before && from < to && from + kBlock + kPad + kHuge >= to)) return 0;
  const uintptr_t lo = (from + kHuge - 1) & ~(kHuge - 1), hi = to & ~(kHuge - 1);
  if (hi <= lo || madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE) != 0) return 0;
  return static_cast<std::int64_t>(hi - lo);
#else
  return 0;
#endif
}

// The commands module `name`: beside the program (the build tree), else where it is installed
// (NAVSPACE_COMMANDS_FROM_BIN, relative to the program's folder).
RunFunction LoadCommands(const std::string& name) {
  const std::string folder = ProgramFolder();
  const std::string candidates[] = {folder + name, folder + NAVSPACE_COMMANDS_FROM_BIN "/" + name};
  std::string errors;
  for (const std::string& path : candidates) {
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      errors += std::string("\n  ") + dlerror();
      continue;
    }
    if (void* run = dlsym(handle, "navspace_cli_run_v1")) return reinterpret_cast<RunFunction>(run);
    errors += "\n  " + path + ": no navspace_cli_run_v1 (a commands library of another version)";
  }
  std::fprintf(stderr, "navspace: cannot load the commands module %s:%s\n", name.c_str(),
               errors.c_str());
  return nullptr;
}

// Temporary copies of config text, removed when done.
class TemporaryFiles {
 public:
  ~TemporaryFiles() { RemoveAll(); }
  /// A new file holding `text`; its path. @throws navspace::InputError when it cannot be written.
  std::string Holding(const std::string& text) {
    std::string name = (std::filesystem::temp_directory_path() / "navspace-config-XXXXXX").string();
    const int fd = mkstemp(name.data());
    if (fd < 0) throw navspace::InputError(name, 0, "cannot create a temporary copy of the config");
    paths_.push_back(name);
    const bool ok = write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
    close(fd);
    if (!ok) throw navspace::InputError(name, 0, "cannot write a temporary copy of the config");
    return name;
  }
  void RemoveAll() {
    std::error_code ec;
    for (const std::string& p : paths_) std::filesystem::remove(p, ec);
    paths_.clear();
  }

 private:
  std::vector<std::string> paths_;
};

}  // namespace

int main(int argc, char** argv) {
  const auto started = std::chrono::steady_clock::now();
  const std::int64_t huge_heap_bytes = UseHugePageHeap();
  CLI::App app{"navspace: navigable free space from sparse noisy SLAM map points"};
  app.set_version_flag("--version", NAVSPACE_VERSION);
  app.require_subcommand(1);
  // Options from a file: INI or TOML, a section per subcommand ([build], [eval], ...) holding
  // `name = value` lines named as the long options. Accepted after the subcommand too.
  app.set_config("--config", "",
                 "read options from an INI or TOML file: [build] then lines like "
                 "seed-spacing = 0.5");
  app.fallthrough();
  navspace::cli::CommandArgs args;
  navspace::cli::RegisterCommands(app, &args);
  // The config file first, strictly (CLI11 skips what it does not know), read once: a pipe or
  // a device is copied to a temporary file for CLI11, which reads its config by name.
  std::vector<std::string> arg_text(argv, argv + argc);
  TemporaryFiles temporaries;
  navspace::cli::ConfigOrigins origins;
  try {
    auto checked = [&](const std::string& path) {
      const std::string text = navspace::cli::CheckConfigFile(app, path, &origins);
      std::error_code ec;
      return std::filesystem::is_regular_file(path, ec) ? path : temporaries.Holding(text);
    };
    for (int i = 1; i < argc; ++i) {
      if (arg_text[i] == "--config" && i + 1 < argc) {
        arg_text[i + 1] = checked(arg_text[i + 1]);
        ++i;
      } else if (arg_text[i].rfind("--config=", 0) == 0) {
        arg_text[i] = "--config=" + checked(arg_text[i].substr(9));
      }
    }
  } catch (const navspace::InputError& e) {
    std::fprintf(stderr, "navspace: config error: %s\n", e.what());
    return 2;
  }
  std::vector<char*> args_for_cli;
  for (std::string& a : arg_text) args_for_cli.push_back(a.data());
  // An option on the command line overrides the config file's.
  auto on_command_line = [&](const std::string& name) {
    for (int i = 1; i < argc; ++i) {
      const std::string& a = arg_text[i];
      if (a == name || a.rfind(name + "=", 0) == 0) return true;
    }
    return false;
  };
  try {
    app.parse(argc, args_for_cli.data());
  } catch (const CLI::ParseError& e) {
    // A value from the config file that CLI11 cannot convert: named by file and line.
    const std::string what = e.what();
    for (const auto& [section, options] : origins) {
      for (const auto& [name, where] : options) {
        const size_t at = what.find(name);
        const bool whole = at != std::string::npos &&
                           (at + name.size() == what.size() ||
                            !(std::isalnum(static_cast<unsigned char>(what[at + name.size()])) ||
                              what[at + name.size()] == '-'));
        if (whole && !on_command_line(name)) {
          std::fprintf(stderr, "navspace: config error: %s: %s\n", where.c_str(), what.c_str());
          return 2;
        }
      }
    }
    // --help is a ParseError with status 0; every other one is bad input, status 2.
    return app.exit(e) == 0 ? 0 : 2;
  }
  temporaries.RemoveAll();
  // require_subcommand(1): exactly one was parsed.
  const std::string command = app.get_subcommands().front()->get_name();
  if (const auto it = origins.find(command); it != origins.end()) {
    for (const auto& [name, where] : it->second) {
      if (!on_command_line(name)) args.config_origin[name] = where;
    }
  }
  args.build.huge_page_heap_bytes = huge_heap_bytes;
  args.build.program_started_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(started.time_since_epoch()).count();
  const RunFunction run = LoadCommands(CommandsModule(command, args));
  return run == nullptr ? 1 : run(command.c_str(), &args);
}
