// aoval: how wrong is screen-space ambient occlusion, where, and what would accuracy cost.
#include <iostream>
#include <string>
#include <vector>

#include "ao/core/run_record.h"
#include "build_id.h"
#include "cli.h"

int main(int argc, char** argv) {
  ao::SetBuildCommit(AO_COMMIT);
  return ao::cli::RunCli(std::vector<std::string>(argv + 1, argv + argc), std::cout, std::cerr);
}
