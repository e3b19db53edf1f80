"""Driver model on top of ETCS supervision: the train follows the lower of its mission command and the signalling
speed profile (thesis Fig 3.27), with a reaction time; a late-reacting driver acts only after the Warning.

Vectorised over trains, SI units, positions in each train's running coordinate ``s`` [m]. The mission command is the
acceleration the timetable/mission driver asks for (``railnet.driving.driver.command`` in the engine); this model
lowers it where the signalling profile is more restrictive:

- signalling limit = min(Permitted - margin, own stopping curve to the EOA at ``stop_deceleration_mps2`` (by
  default the vehicle's service deceleration) ending ``stop_margin_m`` before the EOA); it is followed by aiming at
  the limit one step ahead: a_sig = (limit(s + v dt) - v) / dt, i.e. the effort that holds the limit (balancing
  resistance and gradient) once there, the partial brake that follows a braking curve;
- no acceleration beyond the speed of the own stopping curve at the next information point (the sighting point of
  the next signal under conventional signalling): an authority that extends block by block gives a steady speed,
  not traction and braking in every block;
- a *normal* driver reacts ``reaction_s`` after the first cue (the Indication status, the signalling profile
  becoming binding, or his own stopping point for the EOA coming within reaction distance) and then follows the
  lower of the mission command and a_sig until the cue clears;
- a *late* driver ignores the supervision until the Warning (or an intervention) has been shown for
  ``reaction_s``; from then on he is alert and drives as a normal driver until the supervision is back to Normal.
  Outside ETCS supervision (conventional signalling) he reacts only once he is already above his own stopping curve.

Interventions override the driver (:func:`brake_commands`): a service brake intervention is a full service brake
request (blended, regenerative first), an emergency intervention the pneumatic emergency brake alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from railnet.signalling.supervision import EMERGENCY_BRAKE, INDICATION, NORMAL, SERVICE_BRAKE, WARNING, SupervisionState


class DriverError(ValueError):
    """Inconsistent driver data."""


@dataclass(frozen=True)
class DriverSpec:
    """One driver: reaction time [s], late reaction, own stopping deceleration [m/s2] and margins [m/s, m]."""

    reaction_s: float = 1.0
    late: bool = False
    stop_deceleration_mps2: float = 0.5
    margin_mps: float = 0.0
    stop_margin_m: float = 2.0

    def __post_init__(self) -> None:
        if self.reaction_s < 0:
            raise DriverError("reaction_s must be >= 0")
        if self.stop_deceleration_mps2 <= 0:
            raise DriverError("stop_deceleration_mps2 must be > 0")
        if self.margin_mps < 0 or self.stop_margin_m < 0:
            raise DriverError("margin_mps and stop_margin_m must be >= 0")


@dataclass
class DriverCommand:
    """The driver's wish per train: acceleration [m/s2] and whether the signalling profile is being followed."""

    a_cmd_mps2: np.ndarray
    engaged: np.ndarray
    limit_mps: np.ndarray    # signalling limit the driver follows at the current position (inf: none)


def stopping_speed(distance_m: np.ndarray, decel_mps2: np.ndarray) -> np.ndarray:
    """Speed [m/s] from which a constant ``decel_mps2`` stops within ``distance_m`` (0 for distances <= 0)."""
    return np.sqrt(2.0 * decel_mps2 * np.maximum(distance_m, 0.0))


class DriverModel:
    """Drivers of N trains with their reaction state."""

    def __init__(self, specs: Sequence[DriverSpec]):
        self.specs = list(specs)
        self.n = n = len(self.specs)
        self.reaction_s = np.array([d.reaction_s for d in self.specs], dtype=float)
        self.late = np.array([d.late for d in self.specs], dtype=bool)
        self.decel = np.array([d.stop_deceleration_mps2 for d in self.specs], dtype=float)
        self.margin = np.array([d.margin_mps for d in self.specs], dtype=float)
        self.stop_margin = np.array([d.stop_margin_m for d in self.specs], dtype=float)
        self.cue_since = np.full(n, np.nan)
        self.engaged = np.zeros(n, dtype=bool)
        self.alert = np.zeros(n, dtype=bool)

    def command(self, t_s: float, s_m: np.ndarray, v_mps: np.ndarray, mission_a_mps2: np.ndarray, dt_s: float,
                supervision: SupervisionState | None = None, eoa_m: np.ndarray | None = None,
                info_ahead_m: np.ndarray | None = None) -> DriverCommand:
        """Commands at time ``t_s`` for a step of ``dt_s`` [s]; without supervision and EOA the mission passes.

        ``info_ahead_m``: distance to the next point where the authority may extend (the next signal's sighting
        point under conventional signalling; 0 or None under ETCS): the driver does not accelerate beyond the speed
        from which he could still stop at the EOA from there, so that a step-wise extending authority gives a
        steady speed instead of accelerating and braking again in every block.
        """
        n = self.n
        s = np.asarray(s_m, dtype=float)
        v = np.asarray(v_mps, dtype=float)
        a_mis = np.asarray(mission_a_mps2, dtype=float)
        tau = max(float(dt_s), 1e-6)
        inf = np.full(n, np.inf)
        if supervision is None and eoa_m is None:
            self.engaged[:] = False
            return DriverCommand(a_mis.copy(), self.engaged.copy(), inf)
        eoa = inf if eoa_m is None else np.asarray(eoa_m, dtype=float)
        stop_at = eoa - self.stop_margin
        lim_now = stopping_speed(stop_at - s, self.decel)
        lim_ahead = stopping_speed(stop_at - s - v * tau, self.decel)
        own_cue = stopping_speed(stop_at - s - v * (tau + self.reaction_s), self.decel) < v
        if supervision is not None:
            act = supervision.active
            perm = np.where(act, np.maximum(supervision.permitted_mps - self.margin, 0.0), np.inf)
            perm_a = np.where(act, np.maximum(supervision.permitted_ahead_mps - self.margin, 0.0), np.inf)
            lim_now = np.minimum(lim_now, perm)
            lim_ahead = np.minimum(lim_ahead, perm_a)
            status = np.where(act, supervision.status, NORMAL)
            interv = supervision.intervention
        else:
            act = np.zeros(n, dtype=bool)
            status = np.full(n, NORMAL)
            interv = np.zeros(n, dtype=int)
        with np.errstate(invalid="ignore"):
            a_sig = np.where(np.isfinite(lim_ahead), (lim_ahead - v) / tau, np.inf)
            if info_ahead_m is not None:
                lim_info = stopping_speed(stop_at - s - np.asarray(info_ahead_m, dtype=float) - v * tau, self.decel)
                a_info = np.where(np.isfinite(stop_at), np.maximum((lim_info - v) / tau, 0.0), np.inf)
                a_sig = np.minimum(a_sig, a_info)
        need = a_sig < a_mis - 1e-9
        cue_normal = need | own_cue | (act & (status >= INDICATION))
        cue_late = np.where(act, (status >= WARNING) | (interv > 0), need & (v > lim_now + 1e-9))
        cue = np.where(self.late & ~self.alert, cue_late, cue_normal)
        self.cue_since = np.where(cue, np.where(np.isnan(self.cue_since), t_s, self.cue_since), np.nan)
        reacted = cue & (t_s - self.cue_since >= self.reaction_s - 1e-9)
        # a late driver becomes alert once he has reacted to the Warning and then drives as a normal one
        self.alert = self.alert | (self.late & reacted)
        engaged = np.where(self.late, self.alert & cue_normal, cue_normal & (reacted | self.engaged))
        # back to Normal supervision with nothing binding: the late driver is inattentive again
        self.alert = self.alert & ~((status == NORMAL) & ~need & (interv == 0))
        self.engaged = engaged
        # before reacting a driver does not brake, but he does not drive beyond the limit either (an inattentive
        # late driver only when starting: nobody starts against a stop aspect)
        no_push = ~self.late | self.alert | (v < 0.1)
        a_free = np.where(no_push, np.minimum(a_mis, np.maximum(a_sig, 0.0)), a_mis)
        a_cmd = np.where(engaged, np.minimum(a_mis, a_sig), a_free)
        return DriverCommand(a_cmd, engaged.copy(), lim_now)


def brake_commands(a_cmd_mps2: np.ndarray, supervision: SupervisionState | None
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Apply the interventions to the driver's command.

    Returns (a_cmd [m/s2], brake_request [NaN or 1.0: full blended service brake], emergency [bool: pneumatic
    emergency brake only]) as the engine's force resolution takes them.
    """
    a = np.asarray(a_cmd_mps2, dtype=float)
    if supervision is None:
        return a.copy(), np.full(len(a), np.nan), np.zeros(len(a), dtype=bool)
    sb = supervision.intervention == SERVICE_BRAKE
    eb = supervision.intervention == EMERGENCY_BRAKE
    request = np.where(sb, 1.0, np.nan)
    return np.where(sb | eb, -np.inf, a), request, eb
