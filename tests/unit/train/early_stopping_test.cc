#include "train/early_stopping.h"

#include <gtest/gtest.h>

#include <vector>

namespace eogs::train {
namespace {

// Feeds `losses` one per iteration with a check every `every` iterations; returns the
// iteration at which the rule stops (0 = never).
int StopIteration(const std::vector<double>& losses, int every, EarlyStopping* es) {
  for (std::size_t i = 0; i < losses.size(); ++i) {
    const int it = static_cast<int>(i) + 1;
    es->Add(losses[i]);
    if (it % every == 0 && es->Check(it)) return it;
  }
  return 0;
}

TEST(EarlyStopping, StopsAfterPatienceChecksWithoutAStrictImprovement) {
  // Check means: 1.0, 0.8, 0.9, 0.8 (equal: no improvement), 0.85 -> stops at the third check
  // without a new best with patience 3, i.e. iteration 5·2 = 10.
  const std::vector<double> losses = {1.1, 0.9, 0.7, 0.9, 0.9, 0.9, 0.8, 0.8, 0.8, 0.9};
  EarlyStopping es(3);
  EXPECT_EQ(StopIteration(losses, 2, &es), 10);
  EXPECT_DOUBLE_EQ(es.state().best, 0.8);
  EXPECT_EQ(es.state().best_iteration, 4);
  EXPECT_EQ(es.state().checks_without_best, 3);
}

TEST(EarlyStopping, AStrictImprovementResetsTheCounter) {
  // Means per check (every 1): 5, 6, 6, 4, 7, 7 -> the 4 at check 4 resets the counter, so
  // patience 3 is reached only at check 7.
  const std::vector<double> losses = {5, 6, 6, 4, 7, 7, 7, 3};
  EarlyStopping es(3);
  EXPECT_EQ(StopIteration(losses, 1, &es), 7);
  EXPECT_EQ(es.state().best_iteration, 4);
  EXPECT_DOUBLE_EQ(es.state().best, 4.0);
}

TEST(EarlyStopping, MeansOverTheIterationsSinceTheLastCheck) {
  // Ten iterations per check as in METHOD §5.5: the per-iteration noise averages out.
  std::vector<double> losses;
  for (int k = 0; k < 20; ++k)
    for (int i = 0; i < 10; ++i) losses.push_back(1.0 / (k + 1) + (i % 2 ? 0.5 : -0.5));
  EarlyStopping es(2);
  EXPECT_EQ(StopIteration(losses, 10, &es), 0);  // every check mean is a new best
  EXPECT_NEAR(es.state().best, 1.0 / 20, 1e-12);
  EXPECT_EQ(es.state().best_iteration, 200);
  // A plateau after that: stops exactly `patience` checks later.
  std::vector<double> plateau(30, 0.5);
  EXPECT_EQ(StopIteration(plateau, 10, &es), 20);
}

TEST(EarlyStopping, AZeroMeanSkipsTheCheck) {
  EarlyStopping es(1);
  es.Add(1.0);
  EXPECT_FALSE(es.Check(1));
  EXPECT_FALSE(es.Check(2));  // nothing added: mean 0, skipped
  es.Add(0.0);
  EXPECT_FALSE(es.Check(3));  // a metric of 0 is skipped, not counted
  es.Add(2.0);
  EXPECT_TRUE(es.Check(4));
}

TEST(EarlyStopping, ResumesFromItsState) {
  const std::vector<double> losses = {5, 6, 6, 4, 7, 7, 7, 3};
  EarlyStopping full(3);
  const int stop = StopIteration(losses, 1, &full);
  EarlyStopping first(3);
  StopIteration({5, 6, 6, 4, 7}, 1, &first);
  EarlyStopping second(3, first.state());
  int resumed_stop = 0;
  for (int it = 6; it <= 8 && !resumed_stop; ++it) {
    second.Add(losses[it - 1]);
    if (second.Check(it)) resumed_stop = it;
  }
  EXPECT_EQ(resumed_stop, stop);
}

}  // namespace
}  // namespace eogs::train
