// The resumption record of `eogs run` (OUT/run_state.json): per stage, the fingerprint of what
// it depended on, whether it finished, and the products it wrote. Written atomically after every
// stage, so an interruption loses at most the stage that was running.
#pragma once

#include "workflow/run_pipeline.h"

#include <string>
#include <vector>

namespace eogs::workflow {

inline constexpr const char* kRunStateFileName = "run_state.json";

struct StageRecord {
  std::string name;
  std::string fingerprint;  // Fingerprint() of the stage's inputs and options
  bool done = false;
  std::vector<Product> products;
  std::string detail;
};

// 64-bit FNV-1a of `text`, as 16 hex digits: stable across runs, builds and machines.
std::string Fingerprint(const std::string& text);

class RunState {
 public:
  // Reads `path`; a missing or unreadable file gives an empty state (everything runs again).
  static RunState Load(const std::string& path);

  const StageRecord* Find(const std::string& name) const;
  void Set(const StageRecord& record);  // replaces the record of the same name
  // Writes the file atomically. Throws IoError.
  void Save() const;

 private:
  std::string path_;
  std::vector<StageRecord> records_;
};

}  // namespace eogs::workflow
