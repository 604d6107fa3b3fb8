#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "navspace/output/map_folder.h"
#include "navspace/core/error.h"
#include "navspace/evaluation/metrics.h"
#include "navspace/io/atomic_file.h"
#include "navspace/output/map_files.h"
#include "navspace/world/ground_truth.h"

namespace navspace::cli {

namespace {

// The policy a map was built with, from its report.json ("?" where that cannot be read).
std::string PolicyOf(const std::filesystem::path& dir) {
  std::ifstream in(dir / "report.json");
  if (!in) return "?";
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    return j.at("options").value("unknown", "free");
  } catch (const std::exception&) {
    return "?";
  }
}

}  // namespace

int RunEval(const EvalArgs& a) {
  EvaluationOptions o;
  o.samples = a.samples;
  o.seed = a.seed;
  o.cell_length = a.cell;
  std::vector<EvaluationReport> reports;
  std::vector<std::string> policies;
  for (const std::string& m : a.maps) {
    const std::filesystem::path dir(m);
    const FreeSpaceMap map = LoadMap(m);
    const std::string truth_path = a.truth.empty() ? (dir / "truth.json").string() : a.truth;
    std::ifstream in(truth_path, std::ios::binary);
    if (!in) {
      throw InputError(truth_path, 0,
                       "cannot open ground truth (maps of the built-in world carry "
                       "truth.json; for others pass --truth)");
    }
    std::stringstream text;
    text << in.rdbuf();
    const GroundTruth truth = GroundTruthFromJson(text.str(), truth_path);
    reports.push_back(Evaluate(map, truth, o));
    policies.push_back(PolicyOf(dir));
    WriteTextFileAtomically((dir / "eval.json").string(), ToJson(reports.back()));
    std::cout << m << " (unknown = " << policies.back() << ")\n"
              << ToTable(reports.back()) << "written: " << (dir / "eval.json").string() << "\n\n";
  }
  if (reports.size() > 1) {
    std::printf("%-34s", "side by side");
    for (size_t k = 0; k < reports.size(); ++k)
      std::printf(" %16s", ("unknown=" + policies[k]).c_str());
    std::printf("\n");
    auto row = [&](const char* name, auto value) {
      std::printf("%-34s", name);
      for (const EvaluationReport& r : reports)
        std::printf(" %16.4f", static_cast<double>(value(r)));
      std::printf("\n");
    };
    row("regions", [](const EvaluationReport& r) { return r.regions; });
    row("coverage", [](const EvaluationReport& r) { return r.volume.coverage; });
    row("unsafe share", [](const EvaluationReport& r) { return r.volume.unsafe_share; });
    row("unsafe deeper than 0.25",
        [](const EvaluationReport& r) { return r.volume.deep_unsafe_share; });
    row("union volume", [](const EvaluationReport& r) { return r.volume.union_volume; });
    row("boundary MSE, outer areas", [](const EvaluationReport& r) { return r.outer.mse; });
    row("boundary MSE, inner areas", [](const EvaluationReport& r) { return r.inner.mse; });
  }
  return 0;
}

}  // namespace navspace::cli
