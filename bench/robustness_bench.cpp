// scripts/run bench robustness [seeds [first_seed]]: each of the paper's three missions flown
// in-process (robustness::flyMission: the sim core, the ground-truth localization's noise and
// latency, the controller core and the scripted operator's script) over `seeds` draws of the
// vehicle (default 20, seeds 1-20; `first_seed` 21 draws others), on ground-truth localization.
// Prints the parameter ranges, then per mission the distribution (min, p5, median) of the share of
// time under 5 cm and 10 cm from the surface and the max excursion, against the targets of issue
// 10: p5 >= 90 % under 5 cm and 100 % under 10 cm on the cylinder and the plane, >= 85 % under 5 cm
// on the tunnel. Beside it, the same seeds without the response identification and with the
// controller of before the latency compensation.
#include "surface_teleop/robustness/closed_loop_mission.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

using namespace surface_teleop;

namespace
{
// The draw of one vehicle, in the ranges the issue asks for.
struct Draw
{
  double mass_kg;
  double roll_time_constant_s;
  double pitch_time_constant_s;
  double command_latency_s;
  double mean_wind_mps;
  double mean_wind_direction_rad;
  double turbulence_xy_mps;
  double gust_peak_mps;
  double attitude_bias_roll_rad;  // the reported attitude's constant tilt
  double attitude_bias_pitch_rad;
};

constexpr double kMassSpread = 0.15;        // +-15 % around the nominal mass
constexpr double kMinTimeConstantS = 0.15;  // attitude time constants, per axis
constexpr double kMaxTimeConstantS = 0.35;
constexpr double kMinLatencyS = 0.02;  // the autopilot's command latency
constexpr double kMaxLatencyS = 0.10;
constexpr double kMaxMeanWindMps = 1.0;  // a draft through the open doors
constexpr double kMinTurbulenceMps = 0.2;
constexpr double kMaxTurbulenceMps = 0.5;
constexpr double kMinGustPeakMps = 1.0;  // the strongest gust of the flight
constexpr double kMaxGustPeakMps = 2.0;
constexpr double kMaxAttitudeBiasRad = 1.0 * M_PI / 180.0;  // per axis, of the reported attitude

Draw drawVehicle(std::uint64_t seed, double nominal_mass_kg)
{
  std::mt19937_64 rng(1000 + seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto in = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  Draw d;
  d.mass_kg = nominal_mass_kg * in(1.0 - kMassSpread, 1.0 + kMassSpread);
  d.roll_time_constant_s = in(kMinTimeConstantS, kMaxTimeConstantS);
  d.pitch_time_constant_s = in(kMinTimeConstantS, kMaxTimeConstantS);
  d.command_latency_s = in(kMinLatencyS, kMaxLatencyS);
  d.mean_wind_mps = in(0.0, kMaxMeanWindMps);
  d.mean_wind_direction_rad = in(-M_PI, M_PI);
  d.turbulence_xy_mps = in(kMinTurbulenceMps, kMaxTurbulenceMps);
  d.gust_peak_mps = in(kMinGustPeakMps, kMaxGustPeakMps);
  // Drawn after the others, so that the earlier draws of a seed are those of the bench before.
  d.attitude_bias_roll_rad = in(-kMaxAttitudeBiasRad, kMaxAttitudeBiasRad);
  d.attitude_bias_pitch_rad = in(-kMaxAttitudeBiasRad, kMaxAttitudeBiasRad);
  return d;
}

robustness::MissionSetup setupFor(const Draw& d, std::uint64_t seed,
                                  const control::ControllerConfig& controller)
{
  robustness::MissionSetup setup;
  setup.controller = controller;
  // config/m100_sim.yaml's vehicle stands on its skids; the rest are the Config defaults.
  setup.sim.vehicle.landed_base_height_m = 0.148;
  setup.sim.seed = seed;
  setup.sim.vehicle.mass_kg = d.mass_kg;
  setup.sim.vehicle.roll_time_constant_s = d.roll_time_constant_s;
  setup.sim.vehicle.pitch_time_constant_s = d.pitch_time_constant_s;
  setup.sim.autopilot.command_latency_s = d.command_latency_s;
  setup.sim.disturbance.mean_wind_mps = d.mean_wind_mps;
  setup.sim.disturbance.mean_wind_direction_rad = d.mean_wind_direction_rad;
  setup.sim.disturbance.turbulence_xy_mps = d.turbulence_xy_mps;
  setup.sim.disturbance.gust_min_peak_mps = std::min(kMinGustPeakMps, d.gust_peak_mps);
  setup.sim.disturbance.gust_peak_mps = d.gust_peak_mps;
  setup.localization.seed = seed;
  setup.localization.orientation_bias_roll_rad = d.attitude_bias_roll_rad;
  setup.localization.orientation_bias_pitch_rad = d.attitude_bias_pitch_rad;
  return setup;
}

// One controller over a range of seeds: the shares under 5 and 10 cm (a flight that did not
// finish counts as 0), the excursions of the completed flights, and how many failed.
struct Flights
{
  std::vector<double> under_5, under_10, excursion;
  int failed = 0;
};

Flights flySeeds(const robustness::Scenario& scenario, const control::SurfaceSpec& surface,
                 const control::ControllerConfig& controller, int first_seed, int last_seed,
                 double nominal_mass_kg)
{
  Flights f;
  for (int seed = first_seed; seed <= last_seed; ++seed)
  {
    const robustness::MissionResult r = robustness::flyMission(
        scenario, surface, setupFor(drawVehicle(seed, nominal_mass_kg), seed, controller));
    f.failed += r.completed ? 0 : 1;
    f.under_5.push_back(r.completed ? r.under_5cm : 0.0);
    f.under_10.push_back(r.completed ? r.under_10cm : 0.0);
    if (r.completed)
      f.excursion.push_back(r.max_distance_m);
  }
  return f;
}

int beyond(const std::vector<double>& values, double limit)
{
  return static_cast<int>(
      std::count_if(values.begin(), values.end(), [limit](double v) { return v > limit; }));
}

// numpy's default percentile (linear interpolation between order statistics).
double percentile(std::vector<double> v, double p)
{
  std::sort(v.begin(), v.end());
  const double index = p / 100.0 * (v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(index);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (index - lo) * (v[hi] - v[lo]);
}
}  // namespace

int main(int argc, char** argv)
{
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 20;
  // Seeds first_seed .. first_seed + seeds - 1: 1 by default, another range for held-out draws.
  const int first_seed = argc > 2 ? std::atoi(argv[2]) : 1;
  if (seeds < 1 || first_seed < 1 || argc > 3)
  {
    std::fprintf(stderr, "usage: bench_robustness [seeds >= 1 (20)] [first seed >= 1 (1)]\n");
    return 2;
  }
  const int last_seed = first_seed + seeds - 1;
  const double nominal_mass_kg = sim::QuadrotorModel::Config().mass_kg;
  std::printf(
      "robustness bench: %d seeds per mission (%d-%d), ground-truth localization, in-process\n",
      seeds, first_seed, last_seed);
  std::printf(
      "  mass %.2f kg +-%.0f %%; roll and pitch time constants %.2f-%.2f s each "
      "(the controller's model: %.2f s); command latency %.0f-%.0f ms (the controller's: %.0f "
      "ms);\n",
      nominal_mass_kg, 100 * kMassSpread, kMinTimeConstantS, kMaxTimeConstantS,
      control::StatePredictorConfig().attitude_time_constant_s, 1000 * kMinLatencyS,
      1000 * kMaxLatencyS, 1000 * control::StatePredictorConfig().command_latency_s);
  std::printf(
      "  wind: draft 0-%.1f m/s any direction, turbulence %.1f-%.1f m/s, gusts peaking "
      "%.1f-%.1f m/s; other effects at their config/m100_sim.yaml defaults\n"
      "  reported attitude: tilted by a constant %.1f deg or less per axis, noise %.2f deg\n",
      kMaxMeanWindMps, kMinTurbulenceMps, kMaxTurbulenceMps, kMinGustPeakMps, kMaxGustPeakMps,
      kMaxAttitudeBiasRad * 180.0 / M_PI,
      sim::OdometryNoiseModel::Config().orientation_noise_rad * 180.0 / M_PI);

  struct Target
  {
    const char* mission;
    double p5_under_5cm;
    double p5_under_10cm;
  };
  const Target targets[] = {{"cylinder", 0.90, 1.0}, {"plane", 0.90, 1.0}, {"tunnel", 0.85, 1.0}};
  bool all_met = true;
  for (const Target& target : targets)
  {
    const std::string config = std::string(SURFACE_TELEOP_SOURCE_DIR) + "/config/";
    const robustness::Scenario scenario =
        robustness::loadScenario(config + "scenarios/" + target.mission + ".yaml");
    const control::SurfaceSpec surface =
        robustness::loadSurface(config + "surfaces/" + target.mission + ".yaml");
    std::vector<double> under_5, under_10, excursion, overshoot;
    int failed = 0;
    double sim_s = 0.0;
    const auto start = std::chrono::steady_clock::now();
    for (int seed = first_seed; seed <= last_seed; ++seed)
    {
      const Draw d = drawVehicle(seed, nominal_mass_kg);
      const robustness::MissionResult r =
          robustness::flyMission(scenario, surface, setupFor(d, seed, control::ControllerConfig()));
      if (!r.completed)
      {
        ++failed;
        std::printf("  %s seed %d FAILED: %s\n", target.mission, seed, r.failure.c_str());
        // A mission that did not fly counts as the worst flight, not as a missing one; the
        // excursion is over the flights that reached their mission window.
        under_5.push_back(0.0);
        under_10.push_back(0.0);
        continue;
      }
      sim_s += r.mission_time_s;
      under_5.push_back(r.under_5cm);
      under_10.push_back(r.under_10cm);
      excursion.push_back(r.max_distance_m);
      overshoot.push_back(r.max_transition_overshoot_m);
      if (r.under_10cm < 1.0 || r.under_5cm < target.p5_under_5cm)
        std::printf(
            "  %s seed %d: %.1f %% < 5 cm, %.1f %% < 10 cm, max %.1f cm (mass %.2f kg, "
            "tau %.2f/%.2f s, latency %.0f ms, draft %.2f m/s, gusts %.1f m/s)\n",
            target.mission, seed, 100 * r.under_5cm, 100 * r.under_10cm, 100 * r.max_distance_m,
            d.mass_kg, d.roll_time_constant_s, d.pitch_time_constant_s, 1000 * d.command_latency_s,
            d.mean_wind_mps, d.gust_peak_mps);
    }
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double p5_5 = percentile(under_5, 5.0);
    const double p5_10 = percentile(under_10, 5.0);
    const bool met = failed == 0 && p5_5 >= target.p5_under_5cm && p5_10 >= target.p5_under_10cm;
    all_met = all_met && met;
    std::printf(
        "%-8s under 5 cm  min %5.1f %%  p5 %5.1f %%  median %5.1f %%   (target p5 >= %.0f %%)\n",
        target.mission, 100 * percentile(under_5, 0.0), 100 * p5_5, 100 * percentile(under_5, 50.0),
        100 * target.p5_under_5cm);
    std::printf(
        "%-8s under 10 cm min %6.2f %% p5 %6.2f %% median %6.2f %%  (target p5 >= %.0f %%)\n", "",
        100 * percentile(under_10, 0.0), 100 * p5_10, 100 * percentile(under_10, 50.0),
        100 * target.p5_under_10cm);
    if (!excursion.empty())
      std::printf(
          "%-8s max excursion over the %zu completed flights: median %.1f cm, worst %.1f cm, "
          "%d beyond 10 cm",
          "", excursion.size(), 100 * percentile(excursion, 50.0),
          100 * percentile(excursion, 100.0), beyond(excursion, 0.10));
    if (!overshoot.empty() && std::string(target.mission) == "tunnel")
      std::printf("; transition overshoot median %.1f cm, worst %.1f cm",
                  100 * percentile(overshoot, 50.0), 100 * percentile(overshoot, 100.0));
    std::printf(
        "\n%-8s %d flights, %d failed, %.0f s of mission flown in %.1f s on one core "
        "(%.0fx real time): %s\n",
        "", seeds, failed, sim_s, wall_s, sim_s / std::max(wall_s, 1e-9),
        met ? "target met" : "TARGET MISSED");

    // The same seeds without the latency compensation and with the paper's horizontal gains:
    // the controller before the prediction (doc/benchmarks.md, "Robustness").
    control::ControllerConfig before;
    before.prediction.enabled = false;
    before.feedback.kp_horizontal = 2.0;
    before.feedback.kd_horizontal = 2.8;
    before.input.max_acceleration_mps2 = 0.0;  // the operator's steps, as before the slew limit
    const Flights before_flights =
        flySeeds(scenario, surface, before, first_seed, last_seed, nominal_mass_kg);
    // The same seeds with the controller's configured response (no identification) and the
    // attitude-aided observer at its former 10 rad/s: what the identification is worth.
    control::ControllerConfig configured;
    configured.prediction.identification.enabled = false;
    configured.disturbance.attitude_bandwidth_radps = 10.0;
    const Flights configured_flights =
        flySeeds(scenario, surface, configured, first_seed, last_seed, nominal_mass_kg);
    const std::vector<double>& configured_max = configured_flights.excursion;
    std::printf(
        "%-8s without the response identification (observer at 10 rad/s), same seeds: under "
        "10 cm p5 %.2f %%, worst %.1f cm, %d beyond 10 cm\n",
        "", 100 * percentile(configured_flights.under_10, 5.0),
        configured_max.empty() ? 0.0 : 100 * percentile(configured_max, 100.0),
        beyond(configured_max, 0.10));
    std::printf(
        "%-8s before (no prediction, K_p 2, K_d 2.8, no slew limit), same seeds: under 5 cm p5 "
        "%.1f %% median "
        "%.1f %%, under 10 cm p5 %.1f %%, %d failed\n",
        "", 100 * percentile(before_flights.under_5, 5.0),
        100 * percentile(before_flights.under_5, 50.0),
        100 * percentile(before_flights.under_10, 5.0), before_flights.failed);
  }
  return all_met ? 0 : 1;
}
