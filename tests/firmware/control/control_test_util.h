// SPDX-License-Identifier: Apache-2.0
#pragma once

// Shared set-ups of the control core's unit tests: the default actuator, the closed-form spring
// model as the estimate (exact, no generated table needed), and feedback of an actuator at rest.

#include <cstdint>
#include <numbers>

#include "vsa/config/actuator_config.h"
#include "vsa/control/controller.h"
#include "vsa/control/io.h"
#include "vsa/spring/small_spring_model.h"

namespace vsa::testing {

/// Motor 2's shaft angle that puts the rollers at x_r.
inline double Q_m2For(const ActuatorConfig& c, double x_r_m) {
  return (x_r_m - c.ball_screw.home_offset_m) * 2.0 * std::numbers::pi / c.ball_screw.lead_m_per_rev;
}

/// Feedback of the actuator at rest: motor 1 at q_m1, the link deflected by delta, rollers at x_r.
/// Each call to Next() stamps a fresh utime one period later.
class FeedbackSource {
 public:
  explicit FeedbackSource(const ActuatorConfig& config) : config_(config) { At(0.0, 0.0, 0.035); }

  FeedbackSource& At(double q_m1_rad, double delta_rad, double x_r_m) {
    fb_.motor1.position_rad = q_m1_rad;
    fb_.link.position_rad = q_m1_rad + delta_rad;
    fb_.motor2.position_rad = Q_m2For(config_, x_r_m);
    return *this;
  }
  Feedback& feedback() { return fb_; }
  /// The same state, one period later (fresh).
  const Feedback& Next() {
    fb_.utime += 1000;
    return fb_;
  }
  /// The same feedback again: utime does not advance (a stopped backend).
  const Feedback& Frozen() const { return fb_; }

 private:
  const ActuatorConfig& config_;
  Feedback fb_;
};

/// The default config for feedback that never moves (or moves as a test writes it, not as the
/// physics would): a roller commanded elsewhere would be a jam (ScrewJamMonitor) after
/// control.jam_time_s, and readings that do not obey the model would be implausible
/// (PlausibilityMonitor); here neither is judged (their own tests set them).
inline ActuatorConfig StillFeedbackConfig(ActuatorConfig config = ActuatorConfig{}) {
  config.control.jam_time_s = 3600.0;
  config.control.reading_age_time_s = 3600.0;
  config.control.encoder_noise_max_motor1_rad = 1e6;
  config.control.encoder_noise_max_motor2_rad = 1e6;
  config.control.encoder_noise_max_link_rad = 1e6;
  config.control.torque_residual_time_s = 3600.0;
  config.control.stiffness_time_s = 3600.0;
  return config;
}

/// A controller over the closed-form model with default config, fed rest feedback.
class ControllerFixture {
 public:
  static constexpr double kDt_s = 0.001;

  explicit ControllerFixture(const ActuatorConfig& config = StillFeedbackConfig())
      : config_(StillFeedbackConfig(config)), model_(SpringParamsFromConfig(config_)), dut_(config_, model_),
        source_(config_) {}

  /// n cycles of fresh feedback; returns the last output.
  MotorCommand Cycle(int n) {
    MotorCommand out;
    for (int i = 0; i < n; ++i) out = dut_.Update(source_.Next(), kDt_s);
    return out;
  }
  /// Sends a command with the next sequence number.
  CommandReason Send(ActuatorCommand command) {
    command.sequence = ++sequence_;
    return dut_.Submit(command, now_us_ += 1000);
  }
  static ActuatorCommand Position(double equilibrium_rad, double k_Nm_per_rad) {
    ActuatorCommand c;
    c.mode = static_cast<std::uint8_t>(Mode::kPosition);
    c.equilibrium_rad = equilibrium_rad;
    c.stiffness_Nm_per_rad = k_Nm_per_rad;
    return c;
  }
  static ActuatorCommand OfMode(Mode mode) {
    ActuatorCommand c;
    c.mode = static_cast<std::uint8_t>(mode);
    return c;
  }

  ActuatorConfig config_;
  SmallSpringModel model_;
  Controller dut_;
  FeedbackSource source_;
  std::uint32_t sequence_ = 0;
  std::uint64_t now_us_ = 0;
};

}  // namespace vsa::testing
