// The command-line layer: one Command per subcommand, registered in the table of main.cc.
// A command parses arguments (CLI11), calls the library, prints, and returns an exit code:
// 0 ok, 1 runtime failure, 2 usage or bad input. Library exceptions are mapped in main.cc.
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

namespace eogs::app {

// Options every command accepts (GDAL conventions).
struct GlobalOptions {
  bool quiet = false;     // -q: no progress, no informational output on stderr
  bool progress = false;  // --progress: GDAL-style 0...10...20 progress on stderr
  int threads = 0;        // --threads of the commands without their own: worker threads, 0 = all
};

class Command {
 public:
  virtual ~Command() = default;
  virtual const char* Name() const = 0;
  virtual const char* Description() const = 0;
  // Declares the command's arguments on its CLI11 subcommand.
  virtual void AddArgs(CLI::App& app) = 0;
  // Runs after a successful parse. Throws eogs::Error subclasses on failure.
  virtual int Run(const GlobalOptions& global) = 0;
};

// The table of commands, in the order `eogs --help` lists them (defined in commands.cc).
std::vector<std::unique_ptr<Command>> MakeCommands();

}  // namespace eogs::app
