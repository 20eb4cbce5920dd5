// engine/host_probe.h: the FMA chains compute what they count (each lane's chain is std::fma iterated, the sink
// their sum in order), the reads count their bytes and sum what they read, and the probe refuses a team that is not
// two threads or a duration that is not positive. Rates are the host's, so they are only checked to be rates.
#include "engine/host_probe.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace gridppo::engine {
namespace {

TEST(HostProbeTest, FmaChainsAreTwelveIteratedFmasAndCountTheirLanes) {
#if defined(__AVX512F__)
  EXPECT_EQ(FmaLanes(), 16);
#elif defined(__AVX2__) && defined(__FMA__)
  EXPECT_EQ(FmaLanes(), 8);
#else
  EXPECT_EQ(FmaLanes(), 1);
#endif
  for (long rounds : {1L, 7L, 1000L}) {
    const FmaChainsResult r = RunFmaChains(rounds);
    float expect = 0.0f;
    for (int i = 0; i < 12; ++i) {
      float a = 1.0f + 0.001f * static_cast<float>(i);
      for (long k = 0; k < rounds; ++k) a = std::fma(a, 0.9999f, 1e-4f);
      expect += a;
    }
    EXPECT_EQ(r.sink, expect) << rounds;
    EXPECT_EQ(r.fmas, 12.0 * FmaLanes() * static_cast<double>(rounds));
  }
}

TEST(HostProbeTest, ReadsSumEveryWholeBlockOfSixtyFourAndCountItsBytes) {
  std::vector<float> data(64 * 5 + 3);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<float>(i % 64 == 0 ? 2 : 1);
  const ReadsResult r = ReadBuffer(data.data(), data.size(), 3);
  EXPECT_EQ(r.bytes, 3.0 * 64 * 5 * sizeof(float));  // the 3 floats past the last whole block are not read
  EXPECT_EQ(r.sink, 3.0f * (5 * 2 + 63 * 5));
}

TEST(HostProbeTest, MeasuresRatesOnATeamOfTwoAndRefusesOtherTeams) {
  WorkerTeam two(2);
  const HostScaling s = MeasureHostScaling(two, 0.002, 2);
  for (double rate : {s.fma_per_s_one, s.fma_per_s_two, s.ratio, s.read_bytes_per_s_one, s.read_bytes_per_s_two}) {
    EXPECT_TRUE(std::isfinite(rate) && rate > 0) << rate;
  }
  WorkerTeam one(1), three(3);
  EXPECT_THROW(MeasureHostScaling(one, 0.002, 2), std::invalid_argument);
  EXPECT_THROW(MeasureHostScaling(three, 0.002, 2), std::invalid_argument);
  EXPECT_THROW(MeasureHostScaling(two, 0.0, 2), std::invalid_argument);
  EXPECT_THROW(MeasureHostScaling(two, std::numeric_limits<double>::infinity(), 2), std::invalid_argument);
  EXPECT_THROW(MeasureHostScaling(two, std::nan(""), 2), std::invalid_argument);
  EXPECT_THROW(MeasureHostScaling(two, 0.002, 0), std::invalid_argument);
}

}  // namespace
}  // namespace gridppo::engine
