// `aoval scenes`: lists the built-in scenes, one per line, with their parameters.
#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cstdio>

#include "ao/core/builtin.h"
#include "cli.h"
#include "commands.h"

namespace ao::cli {

void AddScenesCommand(CLI::App& app, GlobalOptions&, RunFn& run) {
  CLI::App* sub =
      app.add_subcommand("scenes", "List the built-in scenes (builtin:NAME?key=value) and their parameters");
  sub->callback([&run] {
    run = [] {
      for (const BuiltinInfo& info : Builtins()) {
        std::string params;
        for (const BuiltinParam& p : info.params) params += fmt::format(" {}={}", p.name, p.defaultValue);
        fmt::print(Out(), "builtin:{}{}{}  -- {}\n", info.name, params.empty() ? "" : " ", params, info.summary);
      }
      return 0;
    };
  });
}

}  // namespace ao::cli
