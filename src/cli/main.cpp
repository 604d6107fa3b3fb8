// navspace: the command line tool, a thin shell over the library.
//   navspace build     [--points FILE] [--trajectory FILE] [--out DIR] ...   (no inputs: built-in world)
//   navspace eval      --map DIR [--truth FILE]
//   navspace demo-data --out DIR [--world NAME]
//   navspace regulate  --map DIR [--leaf L] [--no-smooth] ...
//   navspace plan      --map DIR [--start x,y,z] [--goal x,y,z] [--planner NAME]
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "cli/commands.h"
#include "navspace/core/error.h"

int main(int argc, char** argv) {
  CLI::App app{"navspace: navigable free space from sparse noisy SLAM map points"};
  app.require_subcommand(1);
  // Options from a file: INI or TOML, a section per subcommand ([build], [eval], ...) holding
  // `name = value` lines named as the long options. Accepted after the subcommand too.
  app.set_config("--config", "", "read options from an INI or TOML file: [build] then lines like "
                                 "seed-spacing = 0.5");
  app.fallthrough();
  navspace::cli::BuildArgs build_args;
  navspace::cli::RegisterBuild(app, &build_args);
  navspace::cli::EvalArgs eval_args;
  navspace::cli::RegisterEval(app, &eval_args);
  navspace::cli::DemoDataArgs demo_args;
  navspace::cli::RegisterDemoData(app, &demo_args);
  navspace::cli::RegulateArgs regulate_args;
  navspace::cli::RegisterRegulate(app, &regulate_args);
#ifdef NAVSPACE_WITH_PLAN
  navspace::cli::PlanArgs plan_args;
  navspace::cli::RegisterPlan(app, &plan_args);
#endif
  try {
    // The config file first, strictly (CLI11 skips what it does not know).
    for (int i = 1; i + 1 < argc; ++i) {
      if (std::string(argv[i]) == "--config") navspace::cli::CheckConfigFile(app, argv[i + 1]);
    }
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a.rfind("--config=", 0) == 0) navspace::cli::CheckConfigFile(app, a.substr(9));
    }
  } catch (const navspace::InputError& e) {
    std::fprintf(stderr, "navspace: config error: %s\n", e.what());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help is a ParseError with status 0; every other one is bad input, status 2.
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (app.got_subcommand("build")) return navspace::cli::RunBuild(build_args);
    if (app.got_subcommand("eval")) return navspace::cli::RunEval(eval_args);
    if (app.got_subcommand("demo-data")) return navspace::cli::RunDemoData(demo_args);
    if (app.got_subcommand("regulate")) return navspace::cli::RunRegulate(regulate_args);
#ifdef NAVSPACE_WITH_PLAN
    if (app.got_subcommand("plan")) return navspace::cli::RunPlan(plan_args);
#endif
  } catch (const navspace::InputError& e) {
    std::fprintf(stderr, "navspace: input error: %s\n", e.what());
    return 2;
  } catch (const navspace::OptionError& e) {
    std::fprintf(stderr, "navspace: bad option: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "navspace: error: %s\n", e.what());
    return 1;
  }
  return 1;
}
