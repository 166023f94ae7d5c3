"""Course-keeping controller (the inner loop of Fig. 4/8) and the rudder actuator limits.

The paper uses a P controller, Kp = 0.08, for all simulations. We read Kp as dimensionless
(rudder radians per radian of heading error, equivalently deg/deg): with the yaw dynamics
dr/dt = -a r + c delta of eq. (8) the closed loop psi'' + a psi' + c Kp psi = c Kp psi_d has
omega_n = sqrt(c Kp) = 0.53 rad/min and damping a / (2 omega_n) = 1.02, critically damped, which
a hand-tuned gain of the paper's era plausibly aimed at. A reading in deg of rudder per rad, or
rad per deg, would be 57x too weak or saturate on any error.

The PID option adds an integral term (ki_per_min, with conditional integration as anti-windup:
the integrator holds while the rudder is saturated in the direction of the error) and a
derivative term on the measurement (kd_min x yaw rate), so set-point jumps of psi_d do not kick
the rudder. The controller runs at the inner step (guidance step / inner_steps; 10x in the paper).

Actuator: |delta| <= rudder_limit, |d delta/dt| <= rudder_rate_limit (35 deg, 120 deg/min).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RudderLimits:
    angle_rad: np.ndarray            # (N,)
    rate_rad_per_min: np.ndarray     # (N,)


@dataclass(frozen=True)
class CourseController:
    kp: np.ndarray                   # (N,) rad/rad
    ki_per_min: np.ndarray           # (N,) 0 for the P controller
    kd_min: np.ndarray               # (N,) 0 for the P controller

    def command(self, psi_error_rad: np.ndarray, r_rad_per_min: np.ndarray,
                integral_rad_min: np.ndarray) -> np.ndarray:
        """Rudder command (rad, before actuator limits)."""
        return self.kp * psi_error_rad + self.ki_per_min * integral_rad_min - self.kd_min * r_rad_per_min

    def step(self, psi_error_rad: np.ndarray, r_rad_per_min: np.ndarray, delta_rad: np.ndarray,
             integral_rad_min: np.ndarray, limits: RudderLimits, dt_min: float
             ) -> tuple[np.ndarray, np.ndarray]:
        """Advance the actuator one inner step: (new rudder angle, new integral state)."""
        cmd = self.command(psi_error_rad, r_rad_per_min, integral_rad_min)
        max_change = limits.rate_rad_per_min * dt_min
        new_delta = np.clip(delta_rad + np.clip(cmd - delta_rad, -max_change, max_change),
                            -limits.angle_rad, limits.angle_rad)
        saturated = (np.abs(cmd) >= limits.angle_rad) & (np.sign(cmd) == np.sign(psi_error_rad))
        new_integral = np.where(saturated, integral_rad_min, integral_rad_min + psi_error_rad * dt_min)
        return new_delta, new_integral
