// Cost of the state estimator on one core: IMU propagation, VO update with its replay, height
// updates, and the amortised cost per IMU step of the on-board mix (100 Hz IMU, 20 Hz VO
// 30-100 ms late, 50 Hz laser, 50 Hz barometer). Target: <= 20 us per IMU step on the NUC7i7.
// Also prints the accuracy on the synthetic flight the timings were taken on.
#include "surface_teleop/estimation/state_estimator.h"
#include "surface_teleop/estimation/synthetic_flight.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

namespace se = surface_teleop::estimation;
using Type = se::SensorEvent::Type;

namespace
{
struct Timings
{
  std::vector<double> imu_us;
  std::vector<double> vo_us;
  std::vector<double> laser_us;
  std::vector<double> baro_us;
  double total_us = 0.0;
  long imu_steps = 0;
  se::FlightErrors errors;
};

// Times every call of one flight.
void timeFlight(const se::SyntheticFlight& flight, const std::vector<se::SensorEvent>& events,
                Timings* timings)
{
  se::StateEstimator estimator(se::StateEstimator::Config{});
  const se::TruthSample start = flight.at(0.0);
  const Eigen::Matrix3d R = start.orientation.toRotationMatrix();
  estimator.initialize(start.position_m, std::atan2(R(1, 0), R(0, 0)));
  using Clock = std::chrono::steady_clock;
  for (const se::SensorEvent& e : events)
  {
    const Clock::time_point begin = Clock::now();
    switch (e.type)
    {
      case Type::kImu:
        estimator.addImu(e.imu);
        break;
      case Type::kVo:
        estimator.addVoPose(e.vo);
        break;
      case Type::kLaser:
        estimator.addLaserRange(e.stamp_s, e.value);
        break;
      case Type::kBaro:
        estimator.addBaroHeight(e.stamp_s, e.value);
        break;
    }
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - begin).count();
    timings->total_us += us;
    switch (e.type)
    {
      case Type::kImu:
        timings->imu_us.push_back(us);
        ++timings->imu_steps;
        break;
      case Type::kVo:
        timings->vo_us.push_back(us);
        break;
      case Type::kLaser:
        timings->laser_us.push_back(us);
        break;
      case Type::kBaro:
        timings->baro_us.push_back(us);
        break;
    }
  }
}

double percentile(std::vector<double> values, double fraction)
{
  if (values.empty())
    return 0.0;
  const std::size_t k = static_cast<std::size_t>(fraction * (values.size() - 1));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

void printRow(const char* what, const std::vector<double>& us)
{
  std::printf("  %-44s median %7.2f us   p99 %7.2f us   (%zu calls)\n", what, percentile(us, 0.5),
              percentile(us, 0.99), us.size());
}

Timings run(const se::SyntheticFlight& flight, const se::SensorSimulationConfig& sensors,
            int repetitions)
{
  const std::vector<se::SensorEvent> events = se::simulateSensors(flight, sensors);
  Timings timings;
  for (int i = 0; i < repetitions; ++i)
    timeFlight(flight, events, &timings);
  se::StateEstimator estimator(se::StateEstimator::Config{});
  timings.errors = se::runFlight(flight, events, &estimator, 5.0);
  return timings;
}
}  // namespace

int main()
{
  const se::SyntheticFlight flight{se::SyntheticFlight::Config{}};
  const int repetitions = 5;
  std::printf("state estimator benchmark: %d x the %.0f s synthetic flight, one thread\n",
              repetitions, flight.config().duration_s);

  // The on-board mix: VO 30-100 ms late.
  const Timings mix = run(flight, se::SensorSimulationConfig{}, repetitions);
  // Every VO pose 100 ms late: the replay of the brief's worst case.
  se::SensorSimulationConfig late;
  late.vo_min_delay_s = late.vo_max_delay_s = 0.1;
  const Timings worst = run(flight, late, repetitions);

  std::printf("per call:\n");
  printRow("IMU propagation step (addImu)", mix.imu_us);
  printRow("VO update, 100 ms replay (addVoPose)", worst.vo_us);
  printRow("VO update, 30-100 ms replay (addVoPose)", mix.vo_us);
  printRow("laser height update (addLaserRange)", mix.laser_us);
  printRow("barometer update (addBaroHeight)", mix.baro_us);
  std::printf(
      "amortised per IMU step, 100 Hz IMU + 20 Hz VO (30-100 ms late) + 50 Hz laser + "
      "50 Hz baro: %.2f us (target <= 20 us); VO all 100 ms late: %.2f us\n",
      mix.total_us / mix.imu_steps, worst.total_us / worst.imu_steps);
  std::printf(
      "accuracy on the flight (after 5 s): position RMS %.2f cm (VO alone %.2f cm), max "
      "%.2f cm, velocity RMS %.2f cm/s\n",
      100 * mix.errors.position_rms_m, 100 * mix.errors.vo_position_rms_m,
      100 * mix.errors.max_position_error_m, 100 * mix.errors.velocity_rms_mps);
  return 0;
}
