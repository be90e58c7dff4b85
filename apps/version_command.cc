// `eogs version`: the tool, its build and the library versions it was built with.
#include "command.h"
#include "commands.h"

#include "util/version.h"

#include <gdal.h>
#include <proj.h>

#include <cstdio>

namespace eogs::app {
namespace {

class VersionCommand : public Command {
 public:
  const char* Name() const override { return "version"; }
  const char* Description() const override {
    return "Print the eogs version and the versions of GDAL and PROJ";
  }
  void AddArgs(CLI::App&) override {}
  int Run(const GlobalOptions&) override {
    std::printf("eogs %s (%s)\nGDAL %s\nPROJ %d.%d.%d\n",
                kVersion,
                kGitSha,
                GDALVersionInfo("RELEASE_NAME"),
                PROJ_VERSION_MAJOR,
                PROJ_VERSION_MINOR,
                PROJ_VERSION_PATCH);
    return 0;
  }
};

}  // namespace

std::unique_ptr<Command> MakeVersionCommand() { return std::make_unique<VersionCommand>(); }

}  // namespace eogs::app
