"""The record of one episode: arrays sampled every simulation step."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ..geometry import FloatArray
from .config import Scenario

__all__ = ["EpisodeResult", "MODES"]

MODES = ("track", "evade", "recover")
Status = Literal["reached", "collided", "stalled", "timeout"]


@dataclass(frozen=True, slots=True, kw_only=True)
class EpisodeResult:
    """One episode, sample ``j`` at time ``t[j]`` (``n`` samples, the start included).

    Attributes
    ----------
    scenario : Scenario
        What was run.
    status : {"reached", "collided", "stalled", "timeout"}
    t : (n,) s
    position : (n, D) m, NED
    psi, theta : (n,) rad, heading and pitch
    r, q : (n,) rad/s, yaw and pitch rates
    speed : (n,) m/s
    mode : (n,) str, ``track`` | ``evade`` | ``recover``
    clearance : (n,) m, true distance to the nearest existing obstacle's SOLID (the cylinder,
        cone, box ... it names) minus the vehicle radius (``inf`` while none exists); the least
        along the step that ends at the sample when the motion came nearer between samples
    envelope_clearance : (n,) m or None, the same to the nearest envelope (which contains the
        solid: what the planner grows by radius and margin and plans round), at the sample
    nearest : (n,) int, index in ``scenario.obstacles`` of the nearest obstacle (-1 for none)
    target : (n, D) m, the point the guidance steered to (the guidance point while evading)
    threat : (n,) int, index of the obstacle being evaded (-1 when not evading)
    planning_s : (n,) s, wall time of the planning cycle that produced the sample's command
        (NaN where no cycle ran)
    infeasible_cycles : int, planning cycles where the rolling optimiser found no feasible
        candidate
    reason : str, why the episode ended when it did not reach the goal (the solid touched and
        when; what blocks a stalled run), empty when reached
    extra : dict of str to (n,) arrays
        The vehicle model's own columns, keyed by their ``trajectory.csv`` names (with units:
        ``delta_r_deg``, ``rpm``, ...); empty for the kinematic and point models.
    """

    scenario: Scenario
    status: Status
    t: FloatArray
    position: FloatArray
    psi: FloatArray
    theta: FloatArray
    r: FloatArray
    q: FloatArray
    speed: FloatArray
    mode: np.ndarray
    clearance: FloatArray
    nearest: np.ndarray
    target: FloatArray
    threat: np.ndarray
    planning_s: FloatArray
    infeasible_cycles: int = 0
    extra: dict[str, FloatArray] = field(default_factory=dict)
    envelope_clearance: FloatArray | None = None
    reason: str = ""

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def dims(self) -> int:
        """2 or 3."""
        return int(self.position.shape[1])

    def to_dataframe(self) -> Any:
        """The trajectory as a :class:`pandas.DataFrame`, one row per sample.

        Columns as in ``trajectory.csv`` (degrees and deg/s, ``mode``, ``clearance_m``,
        ``envelope_clearance_m``, the vehicle model's own columns), plus ``target_*_m`` and
        ``threat`` (the evaded obstacle's id, empty when not evading), indexed by ``t_s``.
        Needs pandas (``pip install 'fluidnav[pandas]'``).

        Examples
        --------
        >>> from fluidnav.sim.episode import run_episode
        >>> df = run_episode(Scenario(t_max_s=5.0)).to_dataframe()  # doctest: +SKIP
        >>> list(df.columns[:3]), df.index.name  # doctest: +SKIP
        (['x_m', 'y_m', 'z_m'], 't_s')
        """
        try:
            import pandas as pd
        except ModuleNotFoundError:
            from ..errors import FluidnavError

            raise FluidnavError("EpisodeResult.to_dataframe needs pandas: pip install "
                                "'fluidnav[pandas]'") from None
        ids = [o.id or f"obstacle{k}" for k, o in enumerate(self.scenario.obstacles)]
        z = self.position[:, 2] if self.dims == 3 else np.zeros(len(self))
        cols: dict[str, Any] = {
            "x_m": self.position[:, 0], "y_m": self.position[:, 1], "z_m": z,
            "psi_deg": np.degrees(self.psi), "theta_deg": np.degrees(self.theta),
            "r_dps": np.degrees(self.r), "q_dps": np.degrees(self.q),
            "speed_mps": self.speed, "mode": self.mode, "clearance_m": self.clearance,
            "envelope_clearance_m": (self.envelope_clearance if self.envelope_clearance is not None
                                     else np.full(len(self), np.nan)),
            **self.extra,
        }
        for i, axis in enumerate("xyz"[: self.dims]):
            cols[f"target_{axis}_m"] = self.target[:, i]
        cols["threat"] = [ids[k] if k >= 0 else "" for k in self.threat]
        return pd.DataFrame(cols, index=pd.Index(self.t, name="t_s"))

    def plot(self, **kwargs: Any) -> Any:
        """Draw the run (see :func:`fluidnav.viz.plots.plot_episode`); needs matplotlib."""
        from ..viz.plots import plot_episode

        return plot_episode(self, **kwargs)
