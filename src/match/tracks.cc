#include "match/tracks.h"

#include "util/check.h"

#include <algorithm>
#include <map>
#include <numeric>

namespace eogs::match {
namespace {

class DisjointSets {
 public:
  explicit DisjointSets(std::size_t size) : parent_(size) {
    std::iota(parent_.begin(), parent_.end(), std::size_t{0});
  }
  std::size_t Find(std::size_t node) {
    while (parent_[node] != node) {
      parent_[node] = parent_[parent_[node]];
      node = parent_[node];
    }
    return node;
  }
  // The smaller root wins, so that roots are the smallest node of their set.
  void Unite(std::size_t a, std::size_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent_[b] = a;
  }

 private:
  std::vector<std::size_t> parent_;
};

}  // namespace

std::vector<Track> BuildTracks(const std::vector<int>& num_features,
                               const std::vector<PairMatches>& pairs) {
  std::vector<std::size_t> first_node(num_features.size() + 1, 0);
  for (std::size_t v = 0; v < num_features.size(); ++v) {
    first_node[v + 1] = first_node[v] + static_cast<std::size_t>(num_features[v]);
  }
  DisjointSets sets(first_node.back());
  std::vector<bool> matched(first_node.back(), false);
  for (const PairMatches& pair : pairs) {
    for (const FeatureMatch& match : pair.matches) {
      EOGS_CHECK(match.index_a < num_features[pair.view_a] &&
                 match.index_b < num_features[pair.view_b]);
      const std::size_t a = first_node[pair.view_a] + match.index_a;
      const std::size_t b = first_node[pair.view_b] + match.index_b;
      sets.Unite(a, b);
      matched[a] = matched[b] = true;
    }
  }
  std::map<std::size_t, Track> by_root;  // ordered: deterministic output
  for (std::size_t v = 0; v < num_features.size(); ++v) {
    for (int f = 0; f < num_features[v]; ++f) {
      const std::size_t node = first_node[v] + f;
      if (!matched[node]) continue;
      by_root[sets.Find(node)].push_back({static_cast<int>(v), f});
    }
  }
  std::vector<Track> tracks;
  for (auto& [root, track] : by_root) {
    bool consistent = track.size() >= 2;
    for (std::size_t i = 1; i < track.size() && consistent; ++i) {
      consistent = track[i].view != track[i - 1].view;  // sorted by view: duplicates are adjacent
    }
    if (consistent) tracks.push_back(std::move(track));
  }
  return tracks;
}

}  // namespace eogs::match
