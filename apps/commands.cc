// The command table: one line per command, in the order `eogs --help` lists them.
#include "commands.h"

#include "command.h"

namespace eogs::app {

std::vector<std::unique_ptr<Command>> MakeCommands() {
  std::vector<std::unique_ptr<Command>> commands;
  // Each command file defines one factory declared in commands.h.
  for (auto factory : kCommandFactories) commands.push_back(factory());
  return commands;
}

}  // namespace eogs::app
