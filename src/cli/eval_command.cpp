#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/commands.h"
#include "navspace/core/error.h"
#include "navspace/evaluation/metrics.h"
#include "navspace/io/atomic_file.h"
#include "navspace/output/map_files.h"
#include "navspace/world/ground_truth.h"

namespace navspace::cli {

void RegisterEval(CLI::App& app, EvalArgs* a) {
  CLI::App* c = app.add_subcommand("eval", "metrics of a built map against ground truth: the "
                                           "paper's boundary error, coverage, unsafe volume");
  c->add_option("--map", a->map, "folder written by navspace build")->required();
  c->add_option("--truth", a->truth, "ground truth JSON (default: MAP/truth.json)");
  c->add_option("--samples", a->samples, "Monte Carlo samples for the volume metrics")->capture_default_str();
  c->add_option("--seed", a->seed, "random seed of the sampling")->capture_default_str();
  c->add_option("--cell", a->cell, "cell length of the boundary metric, map units")->capture_default_str();
}

int RunEval(const EvalArgs& a) {
  const std::filesystem::path dir(a.map);
  const FreeSpaceMap map = ReadRegionsFile((dir / "regions.json").string());
  const std::string truth_path = a.truth.empty() ? (dir / "truth.json").string() : a.truth;
  std::ifstream in(truth_path, std::ios::binary);
  if (!in) {
    throw InputError(truth_path, 0, "cannot open ground truth (maps of the built-in world carry "
                                    "truth.json; for others pass --truth)");
  }
  std::stringstream text;
  text << in.rdbuf();
  const GroundTruth truth = GroundTruthFromJson(text.str(), truth_path);
  EvaluationOptions o;
  o.samples = a.samples;
  o.seed = a.seed;
  o.cell_length = a.cell;
  const EvaluationReport report = Evaluate(map, truth, o);
  WriteTextFileAtomically((dir / "eval.json").string(), ToJson(report));
  std::cout << ToTable(report) << "written: " << (dir / "eval.json").string() << "\n";
  return 0;
}

}  // namespace navspace::cli
