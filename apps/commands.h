// Factories of every command; add a line here and in kCommandFactories for a new command.
#pragma once

#include "command.h"

#include <memory>

namespace eogs::app {

std::unique_ptr<Command> MakeVersionCommand();
std::unique_ptr<Command> MakePrepareCommand();

inline constexpr std::unique_ptr<Command> (*kCommandFactories[])() = {
    MakeVersionCommand,
    MakePrepareCommand,
};

}  // namespace eogs::app
