// The simulated laser rangefinder reports what a real one does at the ends of its range
// (REP 117): a reading only within [min_range_m, max_range_m].
#include "surface_teleop/sim/height_sensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using surface_teleop::sim::LaserRangefinder;

TEST(LaserRangefinder, OnItsSkidsTheSensorIsTooCloseAndGivesNoHeight)
{
  // Given the M100 on the floor (the sensor at the floor's height), with the sensor's noise
  LaserRangefinder laser(LaserRangefinder::Config{});
  int too_close = 0;
  for (int i = 0; i < 1000; ++i)
  {
    const double r = laser.measure(0.0, 0.0, 0.0);
    // Then never a finite range (a clamp to min_range_m would be read as 5 cm of height)
    EXPECT_FALSE(std::isfinite(r)) << r;
    too_close += r < 0.0 ? 1 : 0;
  }
  EXPECT_EQ(too_close, 1000);
}

TEST(LaserRangefinder, WithinItsRangeItMeasuresTheSlantRangeAndBeyondItNothing)
{
  LaserRangefinder::Config config;
  config.noise_m = 0.0;
  LaserRangefinder laser(config);
  EXPECT_NEAR(laser.measure(1.0, 0.0, 0.0), 1.0, 1e-12);
  EXPECT_NEAR(laser.measure(1.0, 0.2, -0.1), 1.0 / (std::cos(0.2) * std::cos(0.1)), 1e-12);
  EXPECT_EQ(laser.measure(5.0, 0.0, 0.0), std::numeric_limits<double>::infinity());
  EXPECT_EQ(laser.measure(0.03, 0.0, 0.0), -std::numeric_limits<double>::infinity());
}
