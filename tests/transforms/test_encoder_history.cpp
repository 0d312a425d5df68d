// Angles at an instant from a time-stamped encoder history: interpolation, wrap, extrapolation
// bounds, gaps, and the ring's capacity.
#include <gtest/gtest.h>

#include <random>

#include "fieldtrack/transforms/angles.hpp"
#include "fieldtrack/transforms/encoder_history.hpp"

namespace fieldtrack::transforms {
namespace {

using namespace std::chrono_literals;

UnixTime at_ms(double ms) {
  // Integer base plus an integer offset: a double cannot hold UNIX nanoseconds exactly.
  return UnixTime(std::chrono::nanoseconds(1'765'620'000'000'000'000 + std::llround(ms * 1e6)));
}

// A turntable slewing at 20 deg/s in azimuth and -3 deg/s in elevation from (170, 10) deg.
AzEl truth(double ms) {
  return {wrap_pi(deg_to_rad(170.0 + 0.020 * ms)), deg_to_rad(10.0 - 0.003 * ms)};
}

EncoderHistory slewing_history(double period_ms, int samples) {
  EncoderHistory h(8192);
  for (int i = 0; i < samples; ++i) EXPECT_TRUE(h.push({at_ms(i * period_ms), truth(i * period_ms)}));
  return h;
}

TEST(EncoderHistory, EmptyHasNoAnswer) {
  const EncoderHistory h;
  EXPECT_EQ(h.at(at_ms(0), {}).status, HistoryStatus::empty);
}

TEST(EncoderHistory, InterpolatesAConstantSlewExactlyAcrossTheWrap) {
  // 1 kHz for 2 s: the azimuth passes 180 deg at 500 ms.
  const EncoderHistory h = slewing_history(1.0, 2000);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> when(0.0, 1999.0);
  for (int i = 0; i < 2000; ++i) {
    const double ms = when(rng);
    const HistoryLookup got = h.at(at_ms(ms), {});
    ASSERT_EQ(got.status, HistoryStatus::interpolated) << ms;
    EXPECT_NEAR(wrap_pi(got.angles.azimuth_rad - truth(ms).azimuth_rad), 0.0, 1e-9) << ms;
    EXPECT_NEAR(got.angles.elevation_rad, truth(ms).elevation_rad, 1e-9) << ms;
    EXPECT_GE(got.age, 0ns);
    EXPECT_LT(got.age, 1ms);
  }
}

TEST(EncoderHistory, WrapTakesTheShortWayRound) {
  EncoderHistory h;
  h.push({at_ms(0), {deg_to_rad(179.9), 0.0}});
  h.push({at_ms(10), {deg_to_rad(-179.9), 0.0}});
  const auto mid = h.at(at_ms(5), {});
  EXPECT_NEAR(std::abs(rad_to_deg(mid.angles.azimuth_rad)), 180.0, 1e-9);  // not 0
  const auto quarter = h.at(at_ms(2.5), {});
  EXPECT_NEAR(rad_to_deg(quarter.angles.azimuth_rad), 179.95, 1e-9);
}

TEST(EncoderHistory, ExtrapolatesOnlyWithinTheBound) {
  const EncoderHistory h = slewing_history(10.0, 50);  // 100 Hz, newest at 490 ms
  const HistoryLimits limits{15ms, 250ms};
  const auto near = h.at(at_ms(500), limits);
  EXPECT_EQ(near.status, HistoryStatus::extrapolated);
  EXPECT_EQ(near.age, 10ms);
  EXPECT_NEAR(wrap_pi(near.angles.azimuth_rad - truth(500).azimuth_rad), 0.0, 1e-9);
  const auto far = h.at(at_ms(506), limits);
  EXPECT_EQ(far.status, HistoryStatus::stale);
  EXPECT_EQ(far.age, 16ms);
  // Stale answers carry the newest sample, never a guess.
  EXPECT_NEAR(wrap_pi(far.angles.azimuth_rad - truth(490).azimuth_rad), 0.0, 1e-12);
  // Exactly on the newest sample is a measurement, not an extrapolation.
  EXPECT_EQ(h.at(at_ms(490), limits).status, HistoryStatus::interpolated);
}

TEST(EncoderHistory, SaysWhichSamplesAndRateAnAnswerCameFrom) {
  const EncoderHistory h = slewing_history(10.0, 50);  // 20 deg/s and -3 deg/s, newest at 490 ms
  const HistoryLimits limits{15ms, 250ms};
  const auto inside = h.at(at_ms(123), limits);  // between 120 and 130 ms
  EXPECT_EQ(inside.span, 10ms);
  EXPECT_NEAR(inside.fraction, 0.3, 1e-9);
  EXPECT_NEAR(inside.rate.azimuth_rad, deg_to_rad(20.0), 1e-9);
  EXPECT_NEAR(inside.rate.elevation_rad, deg_to_rad(-3.0), 1e-9);
  const auto ahead = h.at(at_ms(500), limits);  // a span past 480..490
  EXPECT_NEAR(ahead.fraction, 2.0, 1e-9);
  // Stale: held at the newest, but the rate still says how fast the head was turning.
  const auto stale = h.at(at_ms(590), limits);
  EXPECT_EQ(stale.status, HistoryStatus::stale);
  EXPECT_NEAR(stale.rate.azimuth_rad, deg_to_rad(20.0), 1e-9);
  EXPECT_NEAR(stale.fraction, 11.0, 1e-9);
  // A constant slew bends nowhere.
  EXPECT_NEAR(inside.acceleration.azimuth_rad, 0.0, 1e-6);
  // One sample: no span, no rate.
  EncoderHistory one(16);
  one.push({at_ms(0), truth(0)});
  const auto single = one.at(at_ms(5), limits);
  EXPECT_EQ(single.span, 0ms);
  EXPECT_EQ(single.rate.azimuth_rad, 0.0);
}

TEST(EncoderHistory, ShowsTheAccelerationOfTheNeighbouringSamples) {
  // Azimuth a(t) = 0.5·3·t² (3 rad/s²) sampled at 100 Hz: every second difference says 3.
  EncoderHistory h(64);
  for (int i = 0; i < 20; ++i) {
    const double t = i * 0.01;
    h.push({at_ms(i * 10.0), {1.5 * t * t, 0.2}});
  }
  const HistoryLimits limits{15ms, 250ms};
  EXPECT_NEAR(h.at(at_ms(55), limits).acceleration.azimuth_rad, 3.0, 1e-6);
  EXPECT_NEAR(h.at(at_ms(55), limits).acceleration.elevation_rad, 0.0, 1e-9);
  EXPECT_NEAR(h.at(at_ms(5), limits).acceleration.azimuth_rad, 3.0, 1e-6);    // only the triple after
  EXPECT_NEAR(h.at(at_ms(195), limits).acceleration.azimuth_rad, 3.0, 1e-6);  // extrapolated: the last
}

TEST(EncoderHistory, FlagsGapsWhereTheDeviceWasAway) {
  EncoderHistory h;
  h.push({at_ms(0), truth(0)});
  h.push({at_ms(1), truth(1)});
  h.push({at_ms(1500), truth(1500)});  // reconnected 1.5 s later
  h.push({at_ms(1501), truth(1501)});
  EXPECT_EQ(h.at(at_ms(0.5), {}).status, HistoryStatus::interpolated);
  EXPECT_EQ(h.at(at_ms(700), {}).status, HistoryStatus::gap);
  EXPECT_EQ(h.at(at_ms(700), {}).age, 699ms);
  EXPECT_EQ(h.at(at_ms(1500.5), {}).status, HistoryStatus::interpolated);
}

TEST(EncoderHistory, RefusesOutOfOrderSamples) {
  EncoderHistory h;
  EXPECT_TRUE(h.push({at_ms(10), truth(10)}));
  EXPECT_FALSE(h.push({at_ms(10), truth(99)}));
  EXPECT_FALSE(h.push({at_ms(5), truth(99)}));
  EXPECT_EQ(h.size(), 1u);
  EXPECT_EQ(h.newest().time, at_ms(10));
}

TEST(EncoderHistory, RingKeepsTheNewestSamples) {
  EncoderHistory h(100);
  for (int i = 0; i < 250; ++i) h.push({at_ms(i), truth(i)});
  EXPECT_EQ(h.size(), 100u);
  EXPECT_EQ(h.oldest().time, at_ms(150));
  EXPECT_EQ(h.newest().time, at_ms(249));
  EXPECT_EQ(h.at(at_ms(149.5), {}).status, HistoryStatus::too_old);
  const auto inside = h.at(at_ms(150.5), {});
  EXPECT_EQ(inside.status, HistoryStatus::interpolated);
  EXPECT_NEAR(inside.angles.elevation_rad, truth(150.5).elevation_rad, 1e-12);
}

}  // namespace
}  // namespace fieldtrack::transforms
