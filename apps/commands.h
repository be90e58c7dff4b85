// Factories of every command; add a line here and in kCommandFactories for a new command.
#pragma once

#include <memory>

#include "command.h"

namespace eogs::app {

std::unique_ptr<Command> MakeVersionCommand();
std::unique_ptr<Command> MakeBenchCommand();

inline constexpr std::unique_ptr<Command> (*kCommandFactories[])() = {
    MakeVersionCommand,
    MakeBenchCommand,
};

}  // namespace eogs::app
