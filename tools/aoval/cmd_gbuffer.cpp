// `aoval gbuffer SCENE --out FILE.exr`: primary visibility through every pixel centre.
#include "commands.h"

namespace ao::cli {

void AddGbufferCommand(CLI::App& app, GlobalOptions&, RunFn& run) {
  CLI::App* sub = app.add_subcommand("gbuffer", "Render the G-buffer of SCENE to a multichannel EXR");
  sub->callback([&run] { run = [] { return 0; }; });
}

}  // namespace ao::cli
