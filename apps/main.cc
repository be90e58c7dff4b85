// eogs: satellite images with RPC cameras -> DSM, mesh and accuracy report (EOGS++).
// The dispatcher: builds one CLI11 subcommand per Command, maps exceptions to exit codes
// (0 ok, 1 runtime failure, 2 usage or bad input) and prints one error line, never a trace.

#include "command.h"

#include "util/error.h"
#include "util/version.h"

#include <CLI/CLI.hpp>
#include <gdal.h>

#include <cstdio>
#include <exception>
#include <iostream>

namespace {

int Main(int argc, char** argv) {
  using namespace eogs;
  CLI::App app{
      "eogs: multi-view WorldView-3 images with RPC cameras -> DSM (GeoTIFF, UTM), mesh "
      "and accuracy report, by EOGS++ Gaussian splatting."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("eogs ") + kVersion + " (" + kGitSha + ")");
  app.footer("Run 'eogs COMMAND --help' for the options of one command.");

  app::GlobalOptions global;
  auto commands = app::MakeCommands();
  app::Command* selected = nullptr;
  for (auto& command : commands) {
    CLI::App* sub = app.add_subcommand(command->Name(), command->Description());
    sub->add_flag("-q,--quiet", global.quiet, "Quiet: no progress or information on stderr");
    sub->add_flag("--progress",
                  global.progress,
                  "Print GDAL-style progress (0...10...100 - done.) on stderr");
    command->AddArgs(*sub);
    sub->final_callback([&selected, c = command.get()] { selected = c; });
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(
        stderr, "ERROR: %s\nRun 'eogs --help' or 'eogs COMMAND --help' for usage.\n", e.what());
    return 2;
  }
  if (selected == nullptr) return 2;
  if (global.quiet) global.progress = false;

  GDALAllRegister();
  try {
    return selected->Run(global);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (...) {
    std::fputs("ERROR: unexpected failure\n", stderr);
    return 1;
  }
}
