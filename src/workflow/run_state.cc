#include "workflow/run_state.h"

#include "util/atomic_file.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdio>
#include <fstream>

namespace eogs::workflow {

using json = nlohmann::json;

std::string Fingerprint(const std::string& text) {
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

RunState RunState::Load(const std::string& path) {
  RunState state;
  state.path_ = path;
  std::ifstream in(path);
  if (!in) return state;
  const json doc = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!doc.is_object() || !doc.contains("stages") || !doc["stages"].is_array()) return state;
  for (const json& s : doc["stages"]) {
    if (!s.is_object()) continue;
    StageRecord record;
    record.name = s.value("name", "");
    record.fingerprint = s.value("fingerprint", "");
    record.done = s.value("done", false);
    record.detail = s.value("detail", "");
    if (s.contains("products") && s["products"].is_array()) {
      for (const json& p : s["products"]) {
        if (!p.is_object()) continue;
        record.products.push_back(
            {p.value("kind", ""), p.value("path", ""), p.value("description", "")});
      }
    }
    if (!record.name.empty()) state.records_.push_back(record);
  }
  return state;
}

const StageRecord* RunState::Find(const std::string& name) const {
  for (const StageRecord& r : records_) {
    if (r.name == name) return &r;
  }
  return nullptr;
}

void RunState::Set(const StageRecord& record) {
  for (StageRecord& r : records_) {
    if (r.name == record.name) {
      r = record;
      return;
    }
  }
  records_.push_back(record);
}

void RunState::Save() const {
  json stages = json::array();
  for (const StageRecord& r : records_) {
    json products = json::array();
    for (const Product& p : r.products) {
      products.push_back({{"kind", p.kind}, {"path", p.path}, {"description", p.description}});
    }
    stages.push_back({{"name", r.name},
                      {"fingerprint", r.fingerprint},
                      {"done", r.done},
                      {"detail", r.detail},
                      {"products", products}});
  }
  util::WriteFileAtomically(path_, json{{"stages", stages}}.dump(2) + "\n");
}

}  // namespace eogs::workflow
