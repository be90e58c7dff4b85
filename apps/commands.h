// Factories of every command; add a line here and in kCommandFactories for a new command.
#pragma once

#include "command.h"

#include <memory>

namespace eogs::app {

std::unique_ptr<Command> MakeInfoCommand();
std::unique_ptr<Command> MakeVersionCommand();
std::unique_ptr<Command> MakeTrainCommand();
std::unique_ptr<Command> MakeEvalCommand();
std::unique_ptr<Command> MakeBenchCommand();
std::unique_ptr<Command> MakeSynthCommand();
std::unique_ptr<Command> MakeRenderCommand();
std::unique_ptr<Command> MakeDsmCommand();

inline constexpr std::unique_ptr<Command> (*kCommandFactories[])() = {
    MakeInfoCommand,
    MakeVersionCommand,
    MakeTrainCommand,
    MakeEvalCommand,
    MakeBenchCommand,
    MakeSynthCommand,
    MakeRenderCommand,
    MakeDsmCommand,
};

}  // namespace eogs::app
