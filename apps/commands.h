// Factories of every command, in the order `eogs --help` lists them (pipeline order, then tools);
// a new command adds a declaration and a kCommandFactories entry.
#pragma once

#include "command.h"

#include <memory>

namespace eogs::app {

std::unique_ptr<Command> MakeRunCommand();
std::unique_ptr<Command> MakeInfoCommand();
std::unique_ptr<Command> MakePrepareCommand();
std::unique_ptr<Command> MakeTrainCommand();
std::unique_ptr<Command> MakeEvalCommand();
std::unique_ptr<Command> MakeSynthCommand();
std::unique_ptr<Command> MakeBenchCommand();
std::unique_ptr<Command> MakeVersionCommand();
std::unique_ptr<Command> MakeRenderCommand();
std::unique_ptr<Command> MakeDsmCommand();
std::unique_ptr<Command> MakeMeshCommand();

inline constexpr std::unique_ptr<Command> (*kCommandFactories[])() = {
    MakeRunCommand,
    MakeInfoCommand,
    MakePrepareCommand,
    MakeTrainCommand,
    MakeRenderCommand,
    MakeDsmCommand,
    MakeMeshCommand,
    MakeEvalCommand,
    MakeSynthCommand,
    MakeBenchCommand,
    MakeVersionCommand,
};

}  // namespace eogs::app
