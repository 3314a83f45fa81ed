#include "surface_teleop/estimation/error_state_ekf.h"

// The sim library's field checker, header-only (see the report: it belongs in a shared header).
#include "../sim/config_check.h"

#include <Eigen/Cholesky>

#include <cmath>

namespace surface_teleop
{
namespace estimation
{
namespace
{
using Eigen::Matrix3d;
using Eigen::Vector3d;
namespace I = ErrorIndex;

Matrix3d skew(const Vector3d& v)
{
  Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// The error transition F of one IMU step (Sola eq. 269, local attitude error). Besides the
// identity it has five non-zero 3x3 blocks, which is what makes F P F^T cheap.
struct Transition
{
  double dt;
  Matrix3d velocity_from_attitude;    // -R [a - b_a]x dt
  Matrix3d velocity_from_accel_bias;  // -R dt
  Matrix3d attitude_from_attitude;    // R{(w - b_g) dt}^T
  double baro_decay;                  // exp(-dt / tau)
};

// M <- F M, in place (each block row only reads rows that are updated after it).
void applyTransitionToRows(const Transition& f, ErrorCovariance* m)
{
  ErrorCovariance& M = *m;
  M.middleRows<3>(I::kPosition) += f.dt * M.middleRows<3>(I::kVelocity);
  M.middleRows<3>(I::kVelocity) += f.velocity_from_attitude * M.middleRows<3>(I::kAttitude) +
                                   f.velocity_from_accel_bias * M.middleRows<3>(I::kAccelBias);
  M.middleRows<3>(I::kAttitude) = f.attitude_from_attitude * M.middleRows<3>(I::kAttitude) -
                                  f.dt * M.middleRows<3>(I::kGyroBias);
  M.row(I::kBaroBias) *= f.baro_decay;
}
// Local attitude covariance of a pose whose rotation covariance is about map's axes:
// dtheta_local = R^T dtheta_map.
Matrix6d localPoseCovariance(const Eigen::Quaterniond& orientation, const Matrix6d& cov)
{
  Matrix6d T = Matrix6d::Identity();
  T.block<3, 3>(3, 3) = orientation.toRotationMatrix().transpose();
  return T * cov * T.transpose();
}

}  // namespace

Eigen::Quaterniond quaternionExp(const Vector3d& rotation_vector)
{
  const double angle = rotation_vector.norm();
  if (angle < 1e-8)
  {
    // Second-order series: exact to double precision at this size.
    return Eigen::Quaterniond(1.0, 0.5 * rotation_vector.x(), 0.5 * rotation_vector.y(),
                              0.5 * rotation_vector.z())
        .normalized();
  }
  const Vector3d axis = rotation_vector / angle;
  const double s = std::sin(0.5 * angle);
  return Eigen::Quaterniond(std::cos(0.5 * angle), s * axis.x(), s * axis.y(), s * axis.z());
}

Vector3d quaternionLog(const Eigen::Quaterniond& q_in)
{
  // q and -q are the same rotation: take the one with w >= 0 for the shortest angle.
  const Eigen::Quaterniond q = q_in.w() < 0.0 ? Eigen::Quaterniond(-q_in.coeffs()) : q_in;
  const double vector_norm = q.vec().norm();
  if (vector_norm < 1e-12)
    return 2.0 * q.vec();
  const double angle = 2.0 * std::atan2(vector_norm, q.w());
  return angle / vector_norm * q.vec();
}

void ErrorStateEkf::propagate(const Vector3d& angular_velocity_rad_s,
                              const Vector3d& specific_force_mps2, double dt_s, FilterState* state,
                              bool grow_vo_drift) const
{
  if (!(dt_s > 0.0))
    return;
  FilterState& s = *state;
  const Vector3d omega = angular_velocity_rad_s - s.gyro_bias_rad_s;
  const Vector3d accel_body = specific_force_mps2 - s.accel_bias_mps2;
  const Matrix3d R = s.orientation.toRotationMatrix();
  const Matrix3d R_step = quaternionExp(omega * dt_s).toRotationMatrix();
  // Mid-interval attitude: second order in the rotation over the step.
  const Matrix3d R_mid = R * quaternionExp(0.5 * dt_s * omega).toRotationMatrix();
  const Vector3d gravity(0.0, 0.0, -config_.gravity_mps2);
  const Vector3d accel_map = R_mid * accel_body + gravity;

  s.position_m += s.velocity_mps * dt_s + 0.5 * dt_s * dt_s * accel_map;
  s.velocity_mps += accel_map * dt_s;
  s.orientation = (s.orientation * quaternionExp(omega * dt_s)).normalized();
  const double baro_decay = std::exp(-dt_s / config_.baro_bias_correlation_time_s);
  s.baro_bias_m *= baro_decay;

  Transition f;
  f.dt = dt_s;
  f.velocity_from_attitude = -R_mid * skew(accel_body) * dt_s;
  f.velocity_from_accel_bias = -R_mid * dt_s;
  f.attitude_from_attitude = R_step.transpose();
  f.baro_decay = baro_decay;
  // F P F^T = F (F P)^T for a symmetric P.
  applyTransitionToRows(f, &s.covariance);
  s.covariance.transposeInPlace();
  applyTransitionToRows(f, &s.covariance);

  // Q_i (Sola eq. 262): densities integrated over the step.
  const double accel_var =
      config_.accel_noise_density_mps2_sqrt_hz * config_.accel_noise_density_mps2_sqrt_hz * dt_s;
  const double gyro_var =
      config_.gyro_noise_density_rad_s_sqrt_hz * config_.gyro_noise_density_rad_s_sqrt_hz * dt_s;
  const double accel_bias_var =
      config_.accel_random_walk_mps3_sqrt_hz * config_.accel_random_walk_mps3_sqrt_hz * dt_s;
  const double gyro_bias_var =
      config_.gyro_random_walk_rad_s2_sqrt_hz * config_.gyro_random_walk_rad_s2_sqrt_hz * dt_s;
  const double baro_var =
      config_.baro_bias_sigma_m * config_.baro_bias_sigma_m * (1.0 - baro_decay * baro_decay);
  const double drift_var = grow_vo_drift ? config_.vo_drift_random_walk_m_sqrt_s *
                                               config_.vo_drift_random_walk_m_sqrt_s * dt_s
                                         : 0.0;
  for (int i = 0; i < 3; ++i)
  {
    s.covariance(I::kVelocity + i, I::kVelocity + i) += accel_var;
    s.covariance(I::kAttitude + i, I::kAttitude + i) += gyro_var;
    s.covariance(I::kAccelBias + i, I::kAccelBias + i) += accel_bias_var;
    s.covariance(I::kGyroBias + i, I::kGyroBias + i) += gyro_bias_var;
    s.covariance(I::kVoDrift + i, I::kVoDrift + i) += drift_var;
  }
  s.covariance(I::kBaroBias, I::kBaroBias) += baro_var;
}

template <int N>
UpdateOutcome ErrorStateEkf::update(const LinearizedMeasurement<N>& m, double gate_threshold,
                                    FilterState* state) const
{
  FilterState& s = *state;
  ErrorCovariance& P = s.covariance;
  const Eigen::Matrix<double, kErrorDim, N> PHt = P * m.jacobian.transpose();
  const Eigen::Matrix<double, N, N> S = m.jacobian * PHt + m.noise_covariance;
  const Eigen::LLT<Eigen::Matrix<double, N, N>> S_llt(S);
  UpdateOutcome outcome;
  if (S_llt.info() != Eigen::Success)
    return outcome;
  outcome.mahalanobis_squared = m.residual.dot(S_llt.solve(m.residual));
  if (!std::isfinite(outcome.mahalanobis_squared) ||
      (gate_threshold > 0.0 && outcome.mahalanobis_squared > gate_threshold))
    return outcome;
  outcome.accepted = true;

  // K = P H^T S^-1 (eq. 275); P <- P - K S K^T = P - K (P H^T)^T.
  const Eigen::Matrix<double, kErrorDim, N> K = S_llt.solve(PHt.transpose()).transpose();
  const ErrorVector dx = K * m.residual;
  P.noalias() -= K * PHt.transpose();

  // Injection (eq. 282) and reset (eq. 287): G = blockdiag(I, I - [dtheta/2]x, I).
  const Vector3d dtheta = dx.segment<3>(I::kAttitude);
  s.position_m += dx.segment<3>(I::kPosition);
  s.velocity_mps += dx.segment<3>(I::kVelocity);
  s.orientation = (s.orientation * quaternionExp(dtheta)).normalized();
  s.accel_bias_mps2 += dx.segment<3>(I::kAccelBias);
  s.gyro_bias_rad_s += dx.segment<3>(I::kGyroBias);
  s.baro_bias_m += dx(I::kBaroBias);
  s.vo_drift_m += dx.segment<3>(I::kVoDrift);
  const Matrix3d G = Matrix3d::Identity() - skew(0.5 * dtheta);
  P.middleRows<3>(I::kAttitude) = G * P.middleRows<3>(I::kAttitude);
  P.middleCols<3>(I::kAttitude) = P.middleCols<3>(I::kAttitude) * G.transpose();
  P = 0.5 * (P + P.transpose()).eval();
  return outcome;
}

template UpdateOutcome ErrorStateEkf::update<1>(const LinearizedMeasurement<1>&, double,
                                                FilterState*) const;
template UpdateOutcome ErrorStateEkf::update<2>(const LinearizedMeasurement<2>&, double,
                                                FilterState*) const;
template UpdateOutcome ErrorStateEkf::update<3>(const LinearizedMeasurement<3>&, double,
                                                FilterState*) const;
template UpdateOutcome ErrorStateEkf::update<5>(const LinearizedMeasurement<5>&, double,
                                                FilterState*) const;
template UpdateOutcome ErrorStateEkf::update<6>(const LinearizedMeasurement<6>&, double,
                                                FilterState*) const;

std::string validate(const ErrorStateEkf::Config& c)
{
  sim::ConfigCheck check;
  check.positive("gravity_mps2", c.gravity_mps2)
      .nonNegative("gyro_noise_density_rad_s_sqrt_hz", c.gyro_noise_density_rad_s_sqrt_hz)
      .nonNegative("gyro_random_walk_rad_s2_sqrt_hz", c.gyro_random_walk_rad_s2_sqrt_hz)
      .nonNegative("accel_noise_density_mps2_sqrt_hz", c.accel_noise_density_mps2_sqrt_hz)
      .nonNegative("accel_random_walk_mps3_sqrt_hz", c.accel_random_walk_mps3_sqrt_hz)
      .nonNegative("baro_bias_sigma_m", c.baro_bias_sigma_m)
      .positive("baro_bias_correlation_time_s", c.baro_bias_correlation_time_s)
      .nonNegative("vo_drift_random_walk_m_sqrt_s", c.vo_drift_random_walk_m_sqrt_s);
  return check.error();
}

LinearizedMeasurement<6> poseMeasurement(const FilterState& state, const Vector3d& position_m,
                                         const Eigen::Quaterniond& orientation,
                                         const Matrix6d& covariance_xyz_rxyz)
{
  LinearizedMeasurement<6> m;
  m.residual.head<3>() = position_m - (state.position_m + state.vo_drift_m);
  m.residual.tail<3>() = quaternionLog(state.orientation.conjugate() * orientation);
  m.jacobian.setZero();
  m.jacobian.block<3, 3>(0, I::kPosition).setIdentity();
  m.jacobian.block<3, 3>(0, I::kVoDrift).setIdentity();
  m.jacobian.block<3, 3>(3, I::kAttitude).setIdentity();
  m.noise_covariance = localPoseCovariance(orientation, covariance_xyz_rxyz);
  return m;
}

LinearizedMeasurement<5> withoutHeight(const LinearizedMeasurement<6>& pose)
{
  constexpr int kRows[5] = {0, 1, 3, 4, 5};
  LinearizedMeasurement<5> m;
  for (int r = 0; r < 5; ++r)
  {
    m.residual(r) = pose.residual(kRows[r]);
    m.jacobian.row(r) = pose.jacobian.row(kRows[r]);
    for (int c = 0; c < 5; ++c)
      m.noise_covariance(r, c) = pose.noise_covariance(kRows[r], kRows[c]);
  }
  return m;
}

template <int N>
LinearizedMeasurement<N> positionFixMeasurement(const FilterState& state,
                                                const Eigen::Matrix<double, 3, N>& directions,
                                                const Eigen::Matrix<double, N, 1>& observed_m,
                                                const Eigen::Matrix<double, N, 1>& std_m)
{
  LinearizedMeasurement<N> m;
  m.residual = observed_m - directions.transpose() * state.position_m;
  m.jacobian.setZero();
  m.jacobian.template middleCols<3>(I::kPosition) = directions.transpose();
  m.noise_covariance = std_m.cwiseAbs2().asDiagonal();
  return m;
}

template LinearizedMeasurement<1> positionFixMeasurement<1>(const FilterState&,
                                                            const Eigen::Matrix<double, 3, 1>&,
                                                            const Eigen::Matrix<double, 1, 1>&,
                                                            const Eigen::Matrix<double, 1, 1>&);
template LinearizedMeasurement<2> positionFixMeasurement<2>(const FilterState&,
                                                            const Eigen::Matrix<double, 3, 2>&,
                                                            const Eigen::Matrix<double, 2, 1>&,
                                                            const Eigen::Matrix<double, 2, 1>&);
template LinearizedMeasurement<3> positionFixMeasurement<3>(const FilterState&,
                                                            const Eigen::Matrix<double, 3, 3>&,
                                                            const Eigen::Matrix<double, 3, 1>&,
                                                            const Eigen::Matrix<double, 3, 1>&);

void resetVoDrift(FilterState* state)
{
  state->vo_drift_m.setZero();
  state->covariance.middleRows<3>(I::kVoDrift).setZero();
  state->covariance.middleCols<3>(I::kVoDrift).setZero();
}

LinearizedMeasurement<1> laserRangeMeasurement(const FilterState& state, double range_m,
                                               double floor_z_m, double offset_m, double noise_m)
{
  const Matrix3d R = state.orientation.toRotationMatrix();
  // R(2,2) = cos(roll) cos(pitch); under R <- R Exp(dtheta) it moves by
  // R(2,0) dtheta_y - R(2,1) dtheta_x.
  const double tilt_cosine = R(2, 2);
  const double height = state.position_m.z() - floor_z_m - offset_m;
  LinearizedMeasurement<1> m;
  m.residual(0) = range_m - height / tilt_cosine;
  m.jacobian.setZero();
  m.jacobian(0, I::kPosition + 2) = 1.0 / tilt_cosine;
  const double d_range_d_cosine = -height / (tilt_cosine * tilt_cosine);
  m.jacobian(0, I::kAttitude + 0) = -R(2, 1) * d_range_d_cosine;
  m.jacobian(0, I::kAttitude + 1) = R(2, 0) * d_range_d_cosine;
  m.noise_covariance(0, 0) = noise_m * noise_m;
  return m;
}

LinearizedMeasurement<1> baroHeightMeasurement(const FilterState& state, double height_m,
                                               double takeoff_z_m, double noise_m)
{
  LinearizedMeasurement<1> m;
  m.residual(0) = height_m - (state.position_m.z() - takeoff_z_m + state.baro_bias_m);
  m.jacobian.setZero();
  m.jacobian(0, I::kPosition + 2) = 1.0;
  m.jacobian(0, I::kBaroBias) = 1.0;
  m.noise_covariance(0, 0) = noise_m * noise_m;
  return m;
}

LinearizedMeasurement<3> zeroVelocityMeasurement(const FilterState& state, double std_mps)
{
  LinearizedMeasurement<3> m;
  m.residual = -state.velocity_mps;
  m.jacobian.setZero();
  m.jacobian.block<3, 3>(0, I::kVelocity).setIdentity();
  m.noise_covariance = std_mps * std_mps * Matrix3d::Identity();
  return m;
}

LinearizedMeasurement<2> tiltMeasurement(const FilterState& state,
                                         const Eigen::Quaterniond& orientation, double std_rad)
{
  // g_b = R^T e_z; under R <- R Exp(dtheta), g_b <- g_b + [g_b]x dtheta.
  const Vector3d up_body = state.orientation.conjugate() * Vector3d::UnitZ();
  const Vector3d measured_up_body = orientation.conjugate() * Vector3d::UnitZ();
  LinearizedMeasurement<2> m;
  m.residual = (measured_up_body - up_body).head<2>();
  m.jacobian.setZero();
  m.jacobian.block<2, 3>(0, I::kAttitude) = skew(up_body).topRows<2>();
  m.noise_covariance = std_rad * std_rad * Eigen::Matrix2d::Identity();
  return m;
}

void resetPose(const Vector3d& position_m, const Eigen::Quaterniond& orientation,
               const Matrix6d& covariance_xyz_rxyz, FilterState* state)
{
  FilterState& s = *state;
  resetVoDrift(&s);
  s.position_m = position_m;
  s.orientation = orientation.normalized();
  const Matrix6d local = localPoseCovariance(orientation, covariance_xyz_rxyz);
  ErrorCovariance& P = s.covariance;
  P.middleRows<3>(I::kPosition).setZero();
  P.middleCols<3>(I::kPosition).setZero();
  P.middleRows<3>(I::kAttitude).setZero();
  P.middleCols<3>(I::kAttitude).setZero();
  P.block<3, 3>(I::kPosition, I::kPosition) = local.block<3, 3>(0, 0);
  P.block<3, 3>(I::kPosition, I::kAttitude) = local.block<3, 3>(0, 3);
  P.block<3, 3>(I::kAttitude, I::kPosition) = local.block<3, 3>(3, 0);
  P.block<3, 3>(I::kAttitude, I::kAttitude) = local.block<3, 3>(3, 3);
}

void resetVelocity(double velocity_std_mps, double accel_bias_std_mps2, FilterState* state)
{
  FilterState& s = *state;
  s.velocity_mps.setZero();
  ErrorCovariance& P = s.covariance;
  for (const int block : {I::kVelocity, I::kAccelBias})
  {
    P.middleRows<3>(block).setZero();
    P.middleCols<3>(block).setZero();
  }
  P.block<3, 3>(I::kVelocity, I::kVelocity) =
      velocity_std_mps * velocity_std_mps * Matrix3d::Identity();
  P.block<3, 3>(I::kAccelBias, I::kAccelBias) =
      accel_bias_std_mps2 * accel_bias_std_mps2 * Matrix3d::Identity();
}

}  // namespace estimation
}  // namespace surface_teleop
