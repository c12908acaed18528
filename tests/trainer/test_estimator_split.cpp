// The estimator's validation split holds out whole flights, and keeps the
// split of earlier data as DAgger appends flights.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

#include "trainer/estimator.hpp"

namespace jezero::trainer {
namespace {

// Appends a flight of `steps` samples as the trainer stores one. Gap 1: an
// entry frame pair (a hand-over), then each step's new frame is the next
// sample's I_t. Gap k > 1: from a reset (the first frame is its own
// predecessor), each sample pairs I_t with the frame k steps back.
void add_flight(FrameSet& fs, int steps, int gap = 1) {
  const std::vector<std::uint8_t> frame(static_cast<std::size_t>(fs.frame_bytes), 0);
  std::vector<std::int32_t> ids;
  if (gap == 1) ids.push_back(fs.add_frame(frame.data()));
  ids.push_back(fs.add_frame(frame.data()));
  const std::vector<float> t(static_cast<std::size_t>(fs.targets), 0.0F);
  for (int s = 0; s < steps; ++s) {
    const auto n = static_cast<int>(ids.size());
    fs.add_sample(ids.back(), ids[static_cast<std::size_t>(std::max(0, n - 1 - gap))], t.data());
    ids.push_back(fs.add_frame(frame.data()));
  }
}

int flight_of(const FrameSet& fs, int sample) {
  int f = 0;
  for (int i = 1; i <= sample; ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (fs.previous[u] > fs.current[u - 1]) ++f;
  }
  return f;
}

TEST(EstimatorSplit, HoldsOutWholeFlights) {
  FrameSet fs(2, 9);
  for (int f = 0; f < 200; ++f) add_flight(fs, 5 + f % 7);
  std::vector<int> train, val;
  split_by_flight(fs, 0.2, train, val);
  EXPECT_EQ(train.size() + val.size(), static_cast<std::size_t>(fs.samples()));
  std::set<int> val_flights, train_flights;
  for (int i : val) val_flights.insert(flight_of(fs, i));
  for (int i : train) train_flights.insert(flight_of(fs, i));
  for (int f : val_flights) EXPECT_EQ(train_flights.count(f), 0U) << "flight " << f;
  // About a fifth of 200 flights (binomial sd ~5.7).
  EXPECT_GT(val_flights.size(), 20U);
  EXPECT_LT(val_flights.size(), 60U);
}

TEST(EstimatorSplit, HoldsOutWholeFlightsWithAFrameGap) {
  FrameSet fs(2, 9);
  for (int f = 0; f < 200; ++f) add_flight(fs, 3 + f % 17, f % 3 == 0 ? 1 : 10);
  std::vector<int> train, val;
  split_by_flight(fs, 0.2, train, val);
  std::vector<int> flight_val(200, -1);  // 1: held out, 0: trained on
  bool mixed = false;
  for (int pass = 0; pass < 2; ++pass) {
    for (int i : pass == 0 ? val : train) {
      int& v = flight_val[static_cast<std::size_t>(flight_of(fs, i))];
      mixed |= v >= 0 && v != (pass == 0 ? 1 : 0);
      v = pass == 0 ? 1 : 0;
    }
  }
  EXPECT_FALSE(mixed);
  EXPECT_EQ(flight_of(fs, fs.samples() - 1), 199);  // every flight found, no more
  EXPECT_GT(val.size(), 0U);
}

TEST(EstimatorSplit, AppendingFlightsKeepsTheEarlierSplit) {
  FrameSet fs(2, 9);
  for (int f = 0; f < 50; ++f) add_flight(fs, 8);
  std::vector<int> train0, val0, train1, val1;
  split_by_flight(fs, 0.3, train0, val0);
  for (int f = 0; f < 30; ++f) add_flight(fs, 4);
  split_by_flight(fs, 0.3, train1, val1);
  const int n0 = 50 * 8;
  std::vector<int> early_val;
  for (int i : val1)
    if (i < n0) early_val.push_back(i);
  EXPECT_EQ(early_val, val0);
}

TEST(EstimatorSplit, OneFlightStillReportsAValidationError) {
  FrameSet fs(2, 9);
  add_flight(fs, 10);
  std::vector<int> train, val;
  split_by_flight(fs, 0.0, train, val);
  EXPECT_EQ(val.size(), 1U);
  EXPECT_EQ(train.size(), 9U);
}

}  // namespace
}  // namespace jezero::trainer
