"""The Yaskawa Motoman HP3JC platform (6 axes S, L, U, R, B, T)."""

from __future__ import annotations

import numpy as np

from stx.core.errors import ValidationError
from stx.core.kinematics import dh_chain
from stx.core.limits import JointLimits
from stx.core.platform import ChainPlatform

JOINT_NAMES = ("s", "l", "u", "r", "b", "t")

# Standard DH, thesis Table 4.1, with row 2 alpha = pi: the printed +pi/2 is a
# typo (it makes the L and U axes perpendicular); with pi the table equals the
# Vanderbilt HP3JC model exactly (shared/reference/hp3jc.md section 3).
# Columns: theta offset (rad), d (mm), a (mm), alpha (rad). d1 and d6 are
# parameters (base height, flange + tool), filled in below.
DH_TABLE_MM = (
    (0.0, None, 0.0, -np.pi / 2),
    (-np.pi / 2, 0.0, 260.0, np.pi),
    (0.0, 0.0, 30.0, -np.pi / 2),
    (0.0, -270.0, 0.0, np.pi / 2),
    (0.0, 0.0, 0.0, -np.pi / 2),
    (0.0, None, 0.0, 0.0),
)

# PROVISIONAL: ranges and speeds of the full-size HP3 drawing (Yaskawa HW0382843,
# 2004), shared/reference/hp3jc.md section 2.1; no HP3JC sheet is published.
# Confirm against the controller's SOFTLIMIT SETTING before relying on them.
RANGE_DEG = ((-170, 170), (-45, 150), (-152, 210), (-190, 190), (-125, 125), (-360, 360))
SPEED_DEG_S = (210, 180, 225, 375, 375, 500)

# stx's choice (no published figures): full speed reached in 0.3 s, full
# acceleration in 0.1 s. Conservative for a 3 kg-payload arm; configurable.
ACCEL_TIME_S = 0.3
JERK_TIME_S = 0.1

# Measured on the Vanderbilt NX100 HP3JC by 90-degree moves (HP3JC.h),
# shared/reference/hp3jc.md section 2.2 and inform-jbi.md section 4.
PULSES_PER_DEGREE = (1137.77, 2546.73, 1313.19, 1365.28, 1137.97, 926.72)


class MotomanHP3JC(ChainPlatform):
    """Yaskawa Motoman HP3JC on an NX100 controller.

    Parameters
    ----------
    base_height : float
        d1, metres from the base frame to the L axis height (thesis: 0.157).
    flange : float
        Wrist centre to flange, metres (0.090).
    tool_length : float
        Flange to tool point along the flange normal, metres (thesis: 0.045).
    limit_margin_deg : float
        Degrees kept clear of each end of the provisional HP3 ranges (the
        reference advises 5-10 until the controller's soft limits are read).
    pulses_per_degree : sequence of 6 floats
        Encoder pulses per degree, S..T.
    pulse_signs : sequence of 6 of +1/-1
        Sign of pulses relative to model angles, per axis (verify by jogging).
    """

    name = "motoman"
    aliases = ("hp3jc",)
    joint_names = JOINT_NAMES
    description = "Yaskawa Motoman HP3JC, 6 axes (NX100, INFORM jobs)"
    # INFORM jobs hold waypoints the NX100 interpolates itself; stx samples
    # retimed motions at 100 Hz before choosing job points (stx's choice).
    controller_rate = 100.0

    def __init__(self, base_height: float = 0.157, flange: float = 0.090,
                 tool_length: float = 0.045, limit_margin_deg: float = 5.0,
                 pulses_per_degree=PULSES_PER_DEGREE, pulse_signs=(1, 1, 1, 1, 1, 1)):
        try:
            ppd = np.asarray(pulses_per_degree, dtype=float)
            signs = np.asarray(pulse_signs, dtype=float)
            base_height, flange, tool_length, limit_margin_deg = (
                float(v) for v in (base_height, flange, tool_length, limit_margin_deg))
        except (TypeError, ValueError):
            raise ValidationError("base_height, flange, tool_length (m) and limit_margin_deg "
                                  "are numbers; pulses_per_degree and pulse_signs 6 numbers "
                                  "each") from None
        if ppd.shape != (6,) or not (np.isfinite(ppd) & (ppd > 0) & (ppd <= 1e6)).all():
            raise ValidationError("pulses_per_degree must be 6 numbers in (0, 1e6]")
        if signs.shape != (6,) or not np.isin(signs, (-1, 1)).all():
            raise ValidationError("pulse_signs must be 6 values of +1 or -1")
        if not 0 <= limit_margin_deg < 40:
            raise ValidationError("limit_margin_deg must be in [0, 40)")
        if not (0 <= tool_length < 1 and 0 < flange < 1 and abs(base_height) < 2):
            raise ValidationError("need 0 <= tool_length < 1 m, 0 < flange < 1 m and "
                                  "|base_height| < 2 m")
        # d1 is the base height; d6 is negative: the tool points along -z6.
        free_d = {0: base_height, 5: -(flange + tool_length)}
        rows = [(offset, free_d[i] if d is None else d / 1000.0, a / 1000.0, alpha)
                for i, (offset, d, a, alpha) in enumerate(DH_TABLE_MM)]
        chain = dh_chain(JOINT_NAMES, rows)
        rng = np.radians(np.asarray(RANGE_DEG, dtype=float))
        margin = np.radians(limit_margin_deg)
        velocity = np.radians(np.asarray(SPEED_DEG_S, dtype=float))
        acceleration = velocity / ACCEL_TIME_S
        limits = JointLimits(JOINT_NAMES, rng[:, 0] + margin, rng[:, 1] - margin,
                             velocity, acceleration, acceleration / JERK_TIME_S)
        self.pulses_per_degree = ppd
        self.pulse_signs = signs
        super().__init__(chain, limits, {
            "base_height": float(base_height), "flange": float(flange),
            "tool_length": float(tool_length), "limit_margin_deg": float(limit_margin_deg),
            "pulses_per_degree": ppd.tolist(), "pulse_signs": signs.tolist()},
            home=np.zeros(6))

    def standard_motions(self) -> dict:
        """"sweep", "reach" and "raise" (see stx.core.registration.motions), computed once."""
        if "_standard_motions" not in self.__dict__:
            from .standard_motions import standard_motions

            self._standard_motions = standard_motions(self)
        return dict(self._standard_motions)

    def angles_to_pulses(self, q) -> np.ndarray:
        """Joint angles (..., 6) in radians to integer encoder pulses (..., 6)."""
        deg = np.degrees(np.asarray(q, dtype=float))
        return np.rint(deg * self.pulses_per_degree * self.pulse_signs).astype(np.int64)

    def pulses_to_angles(self, pulses) -> np.ndarray:
        """Integer encoder pulses (..., 6) to joint angles (..., 6) in radians."""
        p = np.asarray(pulses, dtype=float)
        return np.radians(p / (self.pulses_per_degree * self.pulse_signs))
