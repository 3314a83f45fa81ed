#include "surface_teleop/sim/battery_model.h"

#include "config_check.h"

#include <algorithm>
#include <cmath>

namespace surface_teleop
{
namespace sim
{
BatteryModel::BatteryModel(const Config& config)
  : config_(config), charge_ah_(config.capacity_ah * config.initial_charge_percent / 100.0)
{
}

void BatteryModel::step(double thrust_ratio_to_hover, double dt_s)
{
  const double ratio = std::max(thrust_ratio_to_hover, 0.0);
  current_a_ = config_.idle_current_a + config_.hover_current_a * std::pow(ratio, 1.5);
  charge_ah_ = std::max(charge_ah_ - current_a_ * dt_s / 3600.0, 0.0);
}

double BatteryModel::voltage() const
{
  // Linear in the state of charge: enough for a percentage and a voltage that sag together.
  return config_.empty_voltage_v +
         (config_.full_voltage_v - config_.empty_voltage_v) * percentage();
}

std::string validate(const BatteryModel::Config& c)
{
  ConfigCheck check;
  check.positive("capacity_ah", c.capacity_ah)
      .positive("empty_voltage_v", c.empty_voltage_v)
      .require(c.full_voltage_v > c.empty_voltage_v, "full_voltage_v must exceed empty_voltage_v")
      .nonNegative("hover_current_a", c.hover_current_a)
      .nonNegative("idle_current_a", c.idle_current_a)
      .inRange("initial_charge_percent", c.initial_charge_percent, 0.0, 100.0);
  return check.error();
}

}  // namespace sim
}  // namespace surface_teleop
