#include "test_support.h"

#include <array>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace eogs::test {

namespace fs = std::filesystem;

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  std::random_device rd;
  const auto base = fs::temp_directory_path();
  for (;;) {
    path_ = base / ("eogs_test_" + std::to_string(getpid()) + "_" + std::to_string(counter++) +
                    "_" + std::to_string(rd() % 100000));
    std::error_code ec;
    if (fs::create_directory(path_, ec)) break;
  }
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

namespace {

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

CommandResult RunShell(const std::string& command_line) {
  TempDir tmp;
  const auto out = tmp / "stdout";
  const auto err = tmp / "stderr";
  const std::string full = "(" + command_line + ") >" + Quote(out.string()) + " 2>" +
                           Quote(err.string()) + " </dev/null";
  const int status = std::system(full.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = Slurp(out);
  result.err = Slurp(err);
  return result;
}

CommandResult RunEogs(const std::vector<std::string>& args) {
  std::string line = Quote(EogsBinary().string());
  for (const auto& a : args) line += " " + Quote(a);
  return RunShell(line);
}

CommandResult ValidateAgainstSchema(const fs::path& json_path, const std::string& schema_file) {
  return RunShell("python3 " + Quote((SourceDir() / "tests/support/validate_json.py").string()) +
                  " " + Quote((SourceDir() / "schemas" / schema_file).string()) + " " +
                  Quote(json_path.string()));
}

fs::path Jax068Dir() {
  const fs::path dir = DataDir() / "jax_068";
  return fs::exists(dir / "images") ? dir : fs::path();
}

}  // namespace eogs::test
