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
- after a *service brake intervention* is released every driver (a late one too: nobody misses his train braking
  by itself) is alert and drives as a normal driver, aiming ``release_margin_mps`` below the permitted speed, and
  ramps his acceleration command up from 0 at ``traction_ramp_mps3`` from the last intervention step (and brakes
  onto that margin at no more than his own stopping deceleration, not in one step, unless the permitted curve
  itself needs more); this lasts
  while the permitted speed stays at or below its value at the intervention (the restriction or target that caused
  it) and ends at standstill. So an intervention is followed by the driver's own braking onto the curve, not by full
  traction into the next intervention.

Interventions override the driver (:func:`brake_commands`): a service brake intervention is the vehicle's full
service brake (:func:`railnet.physics.forces.service_brake_n`: its service deceleration, blended as its brakes are,
whatever rule the driver's braking requests follow), an emergency intervention the pneumatic emergency brake alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from railnet.physics.forces import SERVICE_BRAKE_REQUEST
from railnet.signalling.supervision import EMERGENCY_BRAKE, INDICATION, NORMAL, SERVICE_BRAKE, WARNING, SupervisionState

RESTART_MIN_M = 10.0  # a standing train restarts only when its stopping point lies at least this far ahead [m]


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
    release_margin_mps: float = 5.0 / 3.6
    traction_ramp_mps3: float = 0.05

    def __post_init__(self) -> None:
        if self.reaction_s < 0:
            raise DriverError("reaction_s must be >= 0")
        if self.stop_deceleration_mps2 <= 0:
            raise DriverError("stop_deceleration_mps2 must be > 0")
        if self.margin_mps < 0 or self.stop_margin_m < 0 or self.release_margin_mps < 0:
            raise DriverError("margin_mps, stop_margin_m and release_margin_mps must be >= 0")
        if self.traction_ramp_mps3 <= 0:
            raise DriverError("traction_ramp_mps3 must be > 0")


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
        self.release_margin = np.array([d.release_margin_mps for d in self.specs], dtype=float)
        self.ramp = np.array([d.traction_ramp_mps3 for d in self.specs], dtype=float)
        self.cue_since = np.full(n, np.nan)
        # the last step [s] of the last service brake intervention (NaN: none in force) and the permitted speed
        # [m/s] then
        self.sb_t = np.full(n, np.nan)
        self.sb_perm = np.full(n, np.nan)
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
        if supervision is not None:
            act, perm, perm_a = supervision.active, supervision.permitted_mps, supervision.permitted_ahead_mps
            status, interv = supervision.status, supervision.intervention
        else:
            act = np.zeros(n, dtype=bool)
            perm = perm_a = inf
            status = interv = np.zeros(n, dtype=np.int64)
        info = np.full(n, np.nan) if info_ahead_m is None else np.asarray(info_ahead_m, dtype=float)
        a_cmd, lim = np.empty(n), np.empty(n)
        _drive(float(t_s), s, v, a_mis, tau, np.asarray(act, dtype=np.bool_), np.asarray(perm, dtype=float),
               np.asarray(perm_a, dtype=float), np.asarray(status, dtype=np.int64), np.asarray(interv, dtype=np.int64),
               eoa, info, self.reaction_s, self.late, self.decel, self.margin, self.stop_margin, self.release_margin,
               self.ramp, self.cue_since, self.sb_t, self.sb_perm, self.engaged, self.alert, a_cmd, lim)
        return DriverCommand(a_cmd, self.engaged.copy(), lim)


@njit(cache=True, error_model="numpy")
def _drive(t_s, s, v, a_mis, tau, act, perm, perm_a, status, interv, eoa, info, reaction, late, decel, margin,
           stop_margin, release_margin, ramp, cue_since, sb_t, sb_perm, engaged, alert, a_cmd,
           lim_out):  # pragma: no cover - compiled
    """The driver of every train (see the module docstring); reaction state updated in place."""
    for i in range(s.shape[0]):
        vi, d = v[i], decel[i]
        if interv[i] == SERVICE_BRAKE:
            sb_t[i] = t_s
            sb_perm[i] = perm[i] if act[i] else np.inf
        elif sb_t[i] == sb_t[i] and (vi <= 0.0 or (act[i] and perm[i] > sb_perm[i] + 1e-9)):
            sb_t[i] = np.nan  # the restriction or target of the intervention is passed, or the train stopped
        post = sb_t[i] == sb_t[i] and interv[i] == 0  # released
        mg = margin[i] + release_margin[i] if post else margin[i]
        stop_at = eoa[i] - stop_margin[i]
        lim_now = np.sqrt(2.0 * d * max(stop_at - s[i], 0.0))
        lim_ahead = np.sqrt(2.0 * d * max(stop_at - s[i] - vi * tau, 0.0))
        if vi <= 0.0 and stop_at - s[i] < RESTART_MIN_M:
            lim_ahead = 0.0  # standing at his stopping point: a driver waits, he does not creep up to the signal
        own_cue = np.sqrt(2.0 * d * max(stop_at - s[i] - vi * (tau + reaction[i]), 0.0)) < vi
        st = NORMAL
        a_curve = -np.inf  # the braking the permitted curve itself needs (without the release margin)
        if act[i]:
            a_curve = (min(lim_ahead, max(perm_a[i] - margin[i], 0.0)) - vi) / tau
            lim_now = min(lim_now, max(perm[i] - mg, 0.0))
            lim_ahead = min(lim_ahead, max(perm_a[i] - mg, 0.0))
            st = status[i]
        a_sig = (lim_ahead - vi) / tau if np.isfinite(lim_ahead) else np.inf
        x = info[i]
        if np.isfinite(stop_at) and x == x and x < stop_at - s[i]:
            # new information (the next signal) arrives before the stopping point: no acceleration beyond the
            # speed from which the driver could still stop there
            lim_info = np.sqrt(2.0 * d * max(stop_at - s[i] - x - vi * tau, 0.0))
            a_sig = min(a_sig, max((lim_info - vi) / tau, 0.0))
        need = a_sig < a_mis[i] - 1e-9
        cue_normal = need or own_cue or (act[i] and st >= INDICATION)
        if act[i]:
            cue_late = st >= WARNING or interv[i] > 0
        else:
            cue_late = need and vi > lim_now + 1e-9
        cue = cue_late if (late[i] and not alert[i]) else cue_normal
        if cue:
            if np.isnan(cue_since[i]):
                cue_since[i] = t_s
        else:
            cue_since[i] = np.nan
        reacted = cue and (t_s - cue_since[i] >= reaction[i] - 1e-9)
        al = alert[i] or (late[i] and reacted) or post
        if late[i]:
            eng = al and cue_normal
        else:
            eng = cue_normal and (reacted or engaged[i] or post)
        # back to Normal supervision with nothing binding: the late driver is inattentive again
        if st == NORMAL and not need and interv[i] == 0 and not post:
            al = False
        alert[i] = al
        engaged[i] = eng
        # before reacting a driver does not brake, but he does not drive beyond the limit either (an inattentive
        # late driver only when starting: nobody starts against a stop aspect)
        no_push = (not late[i]) or al or vi < 0.1
        a_free = min(a_mis[i], max(a_sig, 0.0)) if no_push else a_mis[i]
        a = min(a_mis[i], a_sig) if eng else a_free
        if post:  # notching up again after the intervention; braking onto the margin at his own deceleration
            a = max(min(a, ramp[i] * (t_s - sb_t[i])), min(a_curve, -d))
        a_cmd[i] = a
        lim_out[i] = lim_now


def brake_commands(a_cmd_mps2: np.ndarray, supervision: SupervisionState | None
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Apply the interventions to the driver's command.

    Returns (a_cmd [m/s2], brake_request [NaN or :data:`~railnet.physics.forces.SERVICE_BRAKE_REQUEST`: the full
    service brake], emergency [bool: pneumatic emergency brake only]) as the engine's force resolution takes them.
    """
    a = np.asarray(a_cmd_mps2, dtype=float)
    if supervision is None:
        return a.copy(), np.full(len(a), np.nan), np.zeros(len(a), dtype=bool)
    sb = supervision.intervention == SERVICE_BRAKE
    eb = supervision.intervention == EMERGENCY_BRAKE
    request = np.where(sb, SERVICE_BRAKE_REQUEST, np.nan)
    return np.where(sb | eb, -np.inf, a), request, eb
