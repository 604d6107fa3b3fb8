#include "cli/commands.h"

namespace navspace::cli {

void RegisterEval(CLI::App& app, EvalArgs* a) {
  CLI::App* c = app.add_subcommand("eval", "metrics of a built map against ground truth");
  c->add_option("--map", a->map, "folder written by navspace build")->required();
  c->add_option("--truth", a->truth, "ground truth JSON (default: MAP/truth.json)");
  c->add_option("--samples", a->samples, "Monte Carlo samples for the volume metrics")->capture_default_str();
  c->add_option("--seed", a->seed, "random seed of the sampling")->capture_default_str();
  c->add_option("--cell", a->cell, "cell length of the boundary metric, map units")->capture_default_str();
}

int RunEval(const EvalArgs&) { return 1; }

}  // namespace navspace::cli
