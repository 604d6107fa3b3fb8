// The entry point of the commands modules (navspace_core_commands.so, the subcommands that need
// only the core library; navspace_plan_commands.so, plan and export, with the planners;
// navspace_commands.so, the dense ones, with PCL's surface methods: CommandsModule in main.cpp
// routes), which the tool loads to run a parsed subcommand. Every exception ends here as a message
// and an exit status: nothing crosses the library boundary but the status.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>

#include "cli/commands.h"
#include "navspace/core/error.h"

extern "C" __attribute__((visibility("default"))) int navspace_cli_run_v1(const char* command,
                                                                          const void* parsed) {
  const auto& args = *static_cast<const navspace::cli::CommandArgs*>(parsed);
  const std::string c = command;
  try {
    if (c == "build") return navspace::cli::RunBuild(args.build);
    if (c == "eval") return navspace::cli::RunEval(args.eval);
    if (c == "demo-data") return navspace::cli::RunDemoData(args.demo_data);
#ifdef NAVSPACE_ALL_COMMANDS
    if (c == "regulate") return navspace::cli::RunRegulate(args.regulate);
#endif
#ifdef NAVSPACE_WITH_EXPORT
    if (c == "export") return navspace::cli::RunExport(args.export_);
#endif
#ifdef NAVSPACE_WITH_PLAN
    if (c == "plan") return navspace::cli::RunPlan(args.plan);
#endif
    std::fprintf(stderr, "navspace: no command '%s' in this module\n", command);
    return 2;
  } catch (const navspace::InputError& e) {
    std::fprintf(stderr, "navspace: input error: %s\n", e.what());
    return 2;
  } catch (const navspace::OptionError& e) {
    // An option the config file set: its file and line. The field is the option's name as in
    // report.json; the command line spells its last part with dashes.
    std::string name = e.field().substr(e.field().rfind('.') + 1);
    std::replace(name.begin(), name.end(), '_', '-');
    if (const auto it = args.config_origin.find("--" + name); it != args.config_origin.end()) {
      std::fprintf(stderr, "navspace: bad option (%s): %s\n", it->second.c_str(), e.what());
    } else {
      std::fprintf(stderr, "navspace: bad option: %s\n", e.what());
    }
    return 2;
  } catch (const navspace::OutputError& e) {
    std::fprintf(stderr, "navspace: cannot write: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "navspace: error: %s\n", e.what());
    return 1;
  }
}
