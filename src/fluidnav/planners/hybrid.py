"""The hybrid planner (SPEC 7): the flow proposes, the collision cone disposes.

Every cycle the wrapped IFDS planner proposes a direction. The cone layer checks that proposal
against every moving obstacle the vehicle knows; while one is a threat, the guidance target
switches from the flow's look-ahead point to the cone's guidance point (``evade``). When no
threat remains the vehicle ``recover``s: it tracks the flow again from where it is, until its
heading agrees with the flow's, and then it is back to ``track``.

Two rules keep an evasion steady (the paper recomputes the guidance point every cycle but says
nothing of how the recomputation may flip): once the vehicle evades an obstacle it keeps
evading it while the flow's proposal would still lead into that obstacle's cone widened by
``hold_angle`` (the plain geometric test, without the not-too-early rule that only decides
when to START), and it keeps passing on the side it chose first while that edge is reachable.
Without them, 3 of 60 random encounters ended in a collision: the timing rule let go of a
threat too early, the flow turned the vehicle back, and the new cycle chose the other, now
smaller, turn across the obstacle's bow.

Last, whatever the mode, the command is checked by predicting the vehicle's turn onto it
(rate limits and lags) against every moving obstacle (:func:`~fluidnav.cones.predict_gaps`):
the cone test looks at velocities only, and a velocity clear of every cone is no use if a
second obstacle arrives while the vehicle is still turning. A command that comes within
``cone.gap_m`` of a moving obstacle's bounding sphere in ``cone.horizon_s`` is replaced by the
nearest heading that does not (``evade``). With the cone layer alone 4 of 300 random
encounters collide; with the check none does (``tests/test_method.py``).

In a current (``observation.current``) the cone layer works with the vehicle's velocity over
ground and the turn-aware check lets the predicted vehicle drift with the water.

Where the flow stalls (a pocket among envelopes, a standing point), the vehicle circles; after
``options.escape_after_s`` without progress the planner plans for a subgoal beside the pocket
until it is out (:mod:`fluidnav.planners._escape`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numba import njit

from ..cones import ConeConfig, assess
from ..cones.cone import cone_geometries_prepared
from ..cones.turncheck import predict_gaps_prepared
from ..flow import FlowParams
from ..geometry.radius import bounding_radius
from ..obstacles import C_CENTER, C_VEL, ObstacleSet
from ..vehicles.params import VehicleParams
from ._escape import Escape
from .base import Command, Observation, Planner, register
from .ifds import IFDSPlanner, flow_lookahead

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario

__all__ = ["HybridPlanner"]


class _Near(NamedTuple):
    """What the turn check looks at in one cycle, laid out for ``predict_gaps_prepared``."""

    rows: np.ndarray  # moving obstacles: rows in the observation's ObstacleSet
    centers: np.ndarray  # (K, 3), z = 0 in 2-D
    velocities: np.ndarray  # (K, 3)
    radii: np.ndarray
    static_rows: np.ndarray  # static ones: rows in the observation's ObstacleSet
    static: np.ndarray  # their rows of ObstacleSet.data
    position: np.ndarray  # (3,), the vehicle's
    current: np.ndarray  # (3,), the water's


@njit(cache=True)
def _near_rows(
    data: np.ndarray, dim: int, p: np.ndarray, speed: float, radii: np.ndarray,
    horizon_s: float, gap_m: float, static: bool, static_reach: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # pragma: no cover
    """The rows of :meth:`HybridPlanner._near`: moving ones with ``||c - p|| - r`` below
    ``(speed + ||v||) horizon_s + gap_m`` (their centres, velocities with three columns, and
    radii ``radii``), and, with ``static``, static ones with it below ``static_reach``."""
    nk = data.shape[0]
    rows = np.empty(nk, dtype=np.int64)
    ctr = np.zeros((nk, 3))
    vel = np.zeros((nk, 3))
    rad = np.empty(nk)
    srows = np.empty(nk, dtype=np.int64)
    n_m = 0
    n_s = 0
    for k in range(nk):
        moving = False
        d2 = 0.0
        v2 = 0.0
        for i in range(dim):
            vi = data[k, C_VEL + i]
            moving = moving or vi != 0.0
            x = data[k, C_CENTER + i] - p[i]
            d2 += x * x
            v2 += vi * vi
        gap = math.sqrt(d2) - radii[k]
        if moving:
            if gap < (speed + math.sqrt(v2)) * horizon_s + gap_m:
                rows[n_m] = k
                for i in range(dim):
                    ctr[n_m, i] = data[k, C_CENTER + i]
                    vel[n_m, i] = data[k, C_VEL + i]
                rad[n_m] = radii[k]
                n_m += 1
        elif static and gap < static_reach:
            srows[n_s] = k
            n_s += 1
    return rows[:n_m], ctr[:n_m], vel[:n_m], rad[:n_m], srows[:n_s]


def _ground(ob: Observation) -> np.ndarray:
    """The vehicle's velocity over ground: through the water plus the current it is told."""
    if ob.current is None:
        return ob.velocity
    return np.asarray(ob.velocity, dtype=np.float64) + ob.current


@dataclass(frozen=True, slots=True, kw_only=True)
class HybridOptions:
    """The hybrid planner's own keys under ``planner.options``."""

    escape_after_s: float = field(default=90.0, metadata={
        "doc": "Time without progress towards the goal (1 m nearer than ever) after which the "
        "planner seeks a way out of the pocket the flow is caught in, s (0: never).",
        "ge": 0, "le": 1e4})
    straight_target: bool = field(default=False, metadata={
        "doc": "Hand the line of sight the straight line to the flow's look-ahead target, the "
        "target the farthest look-ahead point seen in a straight line without crossing an "
        "envelope, instead of the flow's direction at the target (issue 13: keeps the planning "
        "margin round boxes' corners in dense clutter; off by default: 1 of the standard "
        "suite's 2 400 hybrid episodes then collides)."})


@register("hybrid")
class HybridPlanner:
    """IFDS with a collision-cone override for moving obstacles.

    Parameters
    ----------
    base : Planner
        The flow planner that proposes (usually :class:`IFDSPlanner`, rolling or not).
    cone : ConeConfig
    vehicle : VehicleParams, optional
        The vehicle: its cruise speed places the guidance point; the slower of its yaw and
        pitch rate limits (the yaw limit in 2-D) times the not-too-early rule; its rate
        limits, lags and pitch limit (the check's candidates stay 5 deg inside it) are the
        turn-aware check's model.
    recover_angle : float
        ``recover`` ends when the vehicle's heading is within this angle (rad) of the flow's.
    hold_angle : float
        An evasion lasts while the flow's proposal, closing on the obstacle, points within
        this angle (rad) of its cone (hysteresis: the proposal grazing the cone's edge would
        otherwise switch the mode every cycle).
    dims : int, optional
        2 or 3 when ``base`` is None.
    options : HybridOptions, optional
        ``escape_after_s``: see :mod:`fluidnav.planners._escape`.
    depth_limits : (min, max) or None
        Where subgoals of an escape may lie.
    """

    name = "hybrid"
    Options = HybridOptions

    def __init__(
        self,
        base: Planner | None = None,
        cone: ConeConfig | None = None,
        *,
        vehicle: VehicleParams | None = None,
        recover_angle: float = math.radians(10.0),
        hold_angle: float = math.radians(10.0),
        dims: int | None = None,
        options: HybridOptions | None = None,
        depth_limits: tuple[float, float] | None = None,
    ) -> None:
        v = vehicle if vehicle is not None else VehicleParams()
        if base is None:
            base = IFDSPlanner(FlowParams(speed=v.speed_mps), dims or 3, vehicle=v)
        self.base = base
        self.dims = base.dims
        self.cone = cone if cone is not None else ConeConfig()
        self.vehicle = v
        self.recover_angle = recover_angle
        self.hold_angle = hold_angle
        self.lookahead_m = getattr(base, "lookahead_m", 5.0)
        self._aim: np.ndarray | None = None  # the last direction the turn check chose
        self._radii: dict[bytes, float] = {}  # bounding radius by shape
        self._set_radii: dict[bytes, np.ndarray] = {}  # every row's, by the set's shapes
        self._mode = "track"
        self._evading: str | None = None  # id of the obstacle being evaded
        self._side: np.ndarray | None = None  # the side it is passed on (unit, normal to r)
        self.options = options if options is not None else HybridOptions()
        self.escape = Escape(self.options.escape_after_s, v, self.dims,
                             depth_limits=depth_limits, reach_m=self.lookahead_m)

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> HybridPlanner:
        """The flow planner of the scenario, wrapped by its cone layer, for its vehicle."""
        opts = scenario.planner.options
        options = opts if isinstance(opts, HybridOptions) else None
        base = IFDSPlanner.from_scenario(scenario)
        base.straight_target = options is not None and options.straight_target
        return cls(base, scenario.planner.cone, vehicle=scenario.vehicle, options=options,
                   depth_limits=scenario.depth_limits_m)

    def _bounding_radius(self, axes: np.ndarray, exps: np.ndarray) -> float:
        """:func:`~fluidnav.geometry.bounding_radius`, remembered per shape (it is the same
        obstacle every cycle)."""
        key = axes.tobytes() + exps.tobytes()
        r = self._radii.get(key)
        if r is None:
            if len(self._radii) > 4096:
                self._radii.clear()
            r = self._radii[key] = float(bounding_radius(axes, exps))
        return r

    def _radii_of(self, oset: ObstacleSet) -> np.ndarray:
        """:meth:`_bounding_radius` of every row of ``oset``, remembered per set of shapes (the
        same obstacles in view cycle after cycle: one look-up instead of one a row)."""
        key = np.concatenate((oset.semi_axes, oset.exponents), axis=1).tobytes()
        radii = self._set_radii.get(key)
        if radii is None:
            if len(self._set_radii) > 256:
                self._set_radii.clear()
            axes, exps = oset.semi_axes, oset.exponents
            radii = self._set_radii[key] = np.array(
                [self._bounding_radius(axes[k], exps[k]) for k in range(len(oset))],
                dtype=np.float64)
        return radii

    def reset(self, seed: int | None = None) -> None:
        """Back to ``track``; resets the base planner and the escape."""
        self.base.reset(seed)
        self.escape.reset()
        self._mode = "track"
        self._evading = None
        self._side = None
        self._aim = None

    @staticmethod
    def _side_of(edge_dir: np.ndarray, r: np.ndarray) -> np.ndarray:
        """The part of a cone edge direction normal to the line of sight ``r`` (unit)."""
        r_hat = r / max(float(np.linalg.norm(r)), 1e-12)
        perp = edge_dir - float(edge_dir @ r_hat) * r_hat
        return perp / max(float(np.linalg.norm(perp)), 1e-12)

    def _hold(self, ob: Observation, proposal: Command, radii: np.ndarray,
              new_threat: int | None) -> tuple[int, np.ndarray] | None:
        """Keep evading the current obstacle, on its side, while the proposal is in its cone."""
        if self._evading is None or self._evading not in ob.obstacles.ids:
            return None
        k = ob.obstacles.ids.index(self._evading)
        if new_threat is not None and new_threat != k:
            return None  # a more urgent threat takes over
        pb, vb = ob.obstacles.centers[k], ob.obstacles.velocities[k]
        big_r = radii[k] + self.cone.margin_m
        # the cones of the proposal and of the velocity now, in one call (the turns, which only
        # the second's edges need, measured from the velocity now)
        ground = np.asarray(_ground(ob), dtype=np.float64)
        ahead, now = cone_geometries_prepared(
            np.asarray(ob.position, dtype=np.float64),
            np.stack((proposal.direction * ob.speed, ground)), pb, vb, float(big_r), ground)
        closing = ahead.t_cpa_s > 0.0
        if not (closing and ahead.alpha < ahead.beta + self.hold_angle):
            return None
        r = pb - ob.position
        best = None
        for e in range(2):
            if not now.edge_feasible[e]:
                continue
            if self._side is None or float(self._side_of(now.edge_directions[e], r)
                                           @ self._side) > 0.0:
                best = e
                break
        if best is None:
            return k, np.asarray(now.chosen_velocity, dtype=np.float64)
        # follow the side as the line of sight turns (a crossing vessel sweeps it round)
        self._side = self._side_of(now.edge_directions[best], r)
        return k, np.asarray(now.edge_velocities[best], dtype=np.float64)

    def _angles(self, u: np.ndarray) -> tuple[float, float]:
        psi = math.atan2(float(u[1]), float(u[0]))
        theta = math.atan2(-float(u[2]), math.hypot(float(u[0]), float(u[1]))) if (
            self.dims == 3) else 0.0
        return psi, max(-self.vehicle.max_pitch, min(self.vehicle.max_pitch, theta))

    def _near(self, ob: Observation, radii: np.ndarray, every: np.ndarray | None = None
              ) -> _Near | None:
        """The obstacles the turn check must look at, or None when there are none.

        Moving ones that could come within ``cone.gap_m`` in ``cone.horizon_s``; static ones
        the vehicle could reach in ``cone.static_horizon_s``. ``radii``: the moving rows'
        bounding radii; ``every``: every row's, if :meth:`_radii_of` was asked already.
        """
        cfg = self.cone
        oset = ob.obstacles
        if cfg.gap_m <= 0.0 or not len(oset):
            return None
        p = np.zeros(3)
        p[: oset.dim] = ob.position
        if cfg.static_horizon_s > 0.0:
            radii = self._radii_of(oset) if every is None else every
        rows, ctr, vel, rad, static = _near_rows(
            oset.data, oset.dim, p, float(ob.speed), radii, float(cfg.horizon_s),
            float(cfg.gap_m), cfg.static_horizon_s > 0.0,
            float(ob.speed * cfg.static_horizon_s + 1.0))
        if not rows.size and not static.size:
            return None
        cur = np.zeros(3)
        if ob.current is not None:
            cur[: oset.dim] = np.asarray(ob.current, dtype=np.float64).ravel()
        return _Near(rows, ctr, vel, rad, static, oset.data[static], p, cur)

    def _gaps(self, ob: Observation, near: _Near, c_psi: np.ndarray, c_theta: np.ndarray,
              stop_below: float = -math.inf, first_clear: bool = False,
              largest: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Each candidate's least gap to a moving obstacle (-inf where it enters a static
        envelope; with ``first_clear``, NaN after the first that keeps ``stop_below``) and the
        row of the obstacle that sets it."""
        three = self.dims == 3
        pred = predict_gaps_prepared(
            near.position, float(ob.heading), float(ob.pitch) if three else 0.0,
            float(ob.speed), np.ascontiguousarray(c_psi, dtype=np.float64),
            np.ascontiguousarray(c_theta, dtype=np.float64) if three else np.zeros(len(c_psi)),
            near.centers, near.velocities, near.radii, self.vehicle, float(ob.yaw_rate),
            float(ob.pitch_rate) if three else 0.0, float(self.cone.horizon_s), 0.5,
            float(stop_below), first_clear, largest, near.static, self.dims,
            float(self.cone.static_horizon_s), near.current)
        entered = pred.entered >= 0
        gap = np.where(entered, -math.inf, pred.gap)
        rows = np.full(gap.shape, -1, dtype=np.int64)
        hit = pred.obstacle >= 0
        rows[hit] = near.rows[pred.obstacle[hit]]
        rows[entered] = near.static_rows[pred.entered[entered]]
        return gap, rows

    def _clear(self, ob: Observation, want: np.ndarray, near: _Near) -> bool:
        """Does turning onto ``want`` keep ``cone.gap_m`` from every obstacle (turn check)?"""
        psi_w, theta_w = self._angles(want)
        gap, _ = self._gaps(ob, near, np.array([psi_w]), np.array([theta_w]))
        return bool(gap[0] >= self.cone.gap_m)

    def _turn_check(self, ob: Observation, want: np.ndarray, near: _Near
                    ) -> tuple[np.ndarray, int] | None:
        """None if turning onto ``want`` keeps clear of every obstacle, else a way that does.

        The cone test looks at velocities only: a velocity outside every cone is useless if a
        second obstacle arrives while the vehicle is still turning onto it; and the flow's
        direction is useless where the vehicle cannot turn onto it before it runs into a
        planning envelope (after an evasion, say, it arrives at an obstacle on a heading the
        flow never meant it to have). Here the vehicle's turn (rate limits and lags) onto
        ``want`` and onto candidate headings is predicted (:func:`~fluidnav.cones.predict_gaps`)
        against every moving obstacle's bounding sphere for ``cone.horizon_s`` and every
        static planning envelope for ``cone.static_horizon_s``. When ``want`` comes nearer
        than ``cone.gap_m`` to a moving one or enters a static one, the candidate that does
        neither and is closest to ``want`` (and to the last choice, so that the side does not
        flip) wins; if none, the one of largest gap. Returns the unit direction and the row of
        the obstacle ``want`` runs into.
        """
        psi_w, theta_w = self._angles(want)
        need = self.cone.gap_m
        gap_w, rows_w = self._gaps(ob, near, np.array([psi_w]), np.array([theta_w]))
        if gap_w[0] >= need:
            self._aim = None
            return None
        yaw = ob.heading + np.radians(np.arange(-170.0, 171.0, 10.0))
        if self.dims == 3:
            lim = math.degrees(self.vehicle.max_pitch) - 5.0
            pitch = np.radians(np.clip([-20.0, -10.0, 0.0, 10.0, 20.0], -lim, lim))
            mesh_y, mesh_p = np.meshgrid(yaw, pitch)
            c_psi, c_theta = mesh_y.ravel(), mesh_p.ravel()
            units = np.stack([np.cos(c_theta) * np.cos(c_psi), np.cos(c_theta) * np.sin(c_psi),
                              -np.sin(c_theta)], axis=1)
        else:
            c_psi = yaw
            c_theta = np.zeros_like(c_psi)
            units = np.stack([np.cos(c_psi), np.sin(c_psi)], axis=1)
        w = want / max(float(np.linalg.norm(want)), 1e-12)
        score = np.arccos(np.clip(units @ w, -1.0, 1.0))
        if self._aim is not None:
            score = score + 0.5 * np.arccos(np.clip(units @ self._aim, -1.0, 1.0))
        # the candidates in order of score (ties: in order), predicted up to the first that
        # keeps the gap: the one of least score that does, as if all were predicted
        order = np.argsort(score, kind="stable")
        gap, _ = self._gaps(ob, near, c_psi[order], c_theta[order], stop_below=need,
                            first_clear=True)
        ok = gap >= need
        if ok.any():
            best = int(order[np.flatnonzero(ok)[0]])
        else:
            # the largest gap (of one predicted in full; the rest cannot have it)
            gap, _ = self._gaps(ob, near, c_psi, c_theta, largest=True)
            best = int(np.argmax(gap))
            if gap[best] <= gap_w[0]:
                best = -1  # nothing does better than what was wanted
        aim = units[best] if best >= 0 else w
        self._aim = aim
        return aim, int(rows_w[0])

    def plan(self, observation: Observation) -> Command:
        """The flow's proposal, overridden by the cone layer while a threat holds."""
        ob = observation
        flow = getattr(self.base, "flow", None)
        self.escape.goal(ob, flow if isinstance(flow, FlowParams) else FlowParams(speed=ob.speed))
        if self.escape.subgoal is not None:
            ob = replace(ob, goal=self.escape.subgoal)
        proposal = self.base.plan(ob)
        oset = ob.obstacles
        evasion = None
        radii = np.zeros(len(oset))
        every = None  # every row's bounding radius, when looked up
        if self.cone.enabled and len(oset):
            vel = oset.velocities
            moving = np.any(vel != 0.0, axis=1)
            if moving.any():
                every = self._radii_of(oset)
                radii[moving] = every[moving]
                evasion = assess(
                    ob.position, _ground(ob), oset, radii, config=self.cone,
                    omega_max=self.vehicle.omega_max(self.dims), speed=self.vehicle.speed_mps,
                    desired_velocity=proposal.direction * ob.speed,
                )
        p = np.asarray(ob.position, dtype=np.float64)
        near = self._near(ob, radii, every) if self.cone.enabled else None
        held = None
        if self.cone.enabled and len(oset) and self._evading is not None:
            held = self._hold(ob, proposal, radii, None if evasion is None else evasion.threat)
            if held is not None and near is not None and self._clear(
                    ob, np.asarray(proposal.target, dtype=np.float64) - p, near):
                held = None  # turning onto the proposal is clear of everything: let go
        if held is not None:
            threat, v = held
        elif evasion is not None:
            threat, v = evasion.threat, np.asarray(evasion.velocity, dtype=np.float64)
            tid = oset.ids[threat] if oset.ids else None
            if tid != self._evading or self._side is None:
                rel = v - oset.velocities[threat]
                self._side = self._side_of(rel / max(float(np.linalg.norm(rel)), 1e-12),
                                           oset.centers[threat] - ob.position)
            self._evading = tid
        else:
            threat = -1
            self._evading = None
            self._side = None
        params = proposal.params if proposal.params is not None else FlowParams(speed=ob.speed)
        if threat >= 0:
            mode = "evade"
            n = float(np.linalg.norm(v))
            direction, target, path_dir = self._towards(
                p, v / n if n > 0 else proposal.direction, oset, params)
            psi_t, theta_t = self._angles(path_dir)
        else:
            direction, target = proposal.direction, proposal.target
            psi_t, theta_t = proposal.path_psi, proposal.path_theta
            mode = "track"
            if self._mode in ("evade", "recover"):
                heading = np.asarray(ob.velocity, dtype=np.float64)
                hn = float(np.linalg.norm(heading))
                cos_err = float(heading @ proposal.direction) / hn if hn > 0 else 1.0
                aligned = math.acos(max(-1.0, min(1.0, cos_err))) <= self.recover_angle
                mode = "track" if aligned else "recover"
        if near is not None:
            checked = self._turn_check(ob, np.asarray(target, dtype=np.float64) - p, near)
            if checked is not None:
                aim, blocker = checked
                direction, target, path_dir = self._towards(p, aim, oset, params)
                if not self._clear(ob, target - p, near):  # the flow bends it back: the aim
                    direction, target, path_dir = aim, p + aim * self.lookahead_m, aim
                psi_t, theta_t = self._angles(path_dir)
                mode = "evade"
                threat = threat if threat >= 0 else blocker
        else:
            self._aim = None
        self._mode = mode
        return Command(
            direction=direction, target=target, path_psi=psi_t, path_theta=theta_t, mode=mode,
            threat=threat, params=proposal.params, feasible=proposal.feasible,
            flow=proposal.flow,
        )

    def _towards(self, p: np.ndarray, aim: np.ndarray, oset: ObstacleSet, params: FlowParams
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The flow towards the guidance point ahead along ``aim``, bent round static obstacles.

        The moving ones are left to the cone layer and the turn check: near a moving obstacle
        the flow towards a guidance point beside it swings by up to 180 deg from cycle to
        cycle.
        """
        guide = p + aim * (self.vehicle.speed_mps * self.cone.lookahead_s)
        static = np.ascontiguousarray(oset.data[~np.any(oset.velocities != 0.0, axis=1)])
        flow, target, path_dir = flow_lookahead(p, guide, static, params.array,
                                                self.lookahead_m,
                                                straight=self.options.straight_target)
        fn = float(np.linalg.norm(flow))
        direction = flow / fn if fn > 1e-9 * self.vehicle.speed_mps else aim
        return direction, target, path_dir
