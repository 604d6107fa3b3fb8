// The dense stage in the core and planning commands modules, which link no PCL surface code: the
// program sends every command that asks for the dense stage (build --dense) to the whole
// commands module (CommandsModule in main.cpp), so reaching these is a routing error.
#include <stdexcept>

#include "cli/commands.h"

namespace navspace::cli {

std::pair<RegulationOptions, RefinementOptions> ParseDense(const DenseArgs&) {
  throw std::logic_error("the dense stage is not in this commands module (a routing error)");
}

void RunDense(const FreeSpaceMap&, const Points&, const GroundTruth*, const DenseArgs&,
              OutputFolder&) {
  throw std::logic_error("the dense stage is not in this commands module (a routing error)");
}

}  // namespace navspace::cli
