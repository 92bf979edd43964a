"""Rolling optimisation of the response coefficients (SPEC 5).

Every planning cycle the :class:`RollingOptimizer` chooses ``pi = (rho0, sigma0, theta)`` (2-D:
``(rho0, sigma0, tau)``) for the interfered flow. It predicts ``N`` steps of the flow from the
vehicle for each candidate, with every known obstacle moved along its constant-velocity path,
rejects the candidates the vehicle could not fly, and keeps the cheapest of the rest.

How a candidate is scored
-------------------------
Prediction
    ``P_{j+1} = P_j + step_s * U * ubar(P_j) / ||ubar(P_j)||`` with the obstacle centres at
    ``t0 + j * step_s`` (``prediction="cruise"``, the default): the vehicle flies the flow's
    direction at its constant cruise speed ``U = base.speed``. ``prediction="flow"`` is the
    point model of SPEC 4, ``P_{j+1} = P_j + step_s * ubar(P_j)``, with its guarded step
    (:func:`fluidnav.flow.point_step_into`: sub-steps where a plain step would enter an
    envelope), the same path as :func:`fluidnav.flow.integrate_point_model`. Cruise is the
    default because with the point model the cost cannot tell a stall from progress: for any
    straight prediction ``length + ||P_N - G||`` equals ``||P_0 - G||`` whatever the speed, so
    the optimiser prefers candidates that slow down in front of an obstacle (the largest
    ``rho0``, the least ``sigma0``) to any that turn, and creeps towards the standing point. A
    constant-speed vehicle cannot slow down, and at constant speed such candidates run into the
    envelope and are rejected. A prediction that would pass the goal ends on it.

    Where the flow turns faster than the vehicle can (round a box's corner) every candidate
    can be infeasible for the turn alone, and the least violation wins whatever its path;
    that is not what costs the planning margin (:class:`RollingConfig`'s ``step_s``).
Feasibility
    At every step ``|dpsi| <= r_max * step_s`` and ``|dtheta| <= q_max * step_s`` (the heading
    and pitch of each predicted step against those of the step before; the first against the
    vehicle's current heading and pitch), ``|theta| <= theta_max``, the depth within
    ``depth_limits`` and ``Gamma_k >= 1`` for every obstacle at the end of each step (the
    envelopes given are the grown planning envelopes). With ``swept_check`` the envelopes are
    checked all along each straight step, the obstacles moving over it, where a path could
    pass its ends just outside an envelope and cut in between them
    (:mod:`fluidnav.rolling.segment`; a first step that starts inside an envelope is judged by
    its end). In 2-D there is no pitch and no depth.
Violation
    The sum over the steps of every excess: turn, pitch-rate and pitch excess in radians,
    depth excess in metres, and ``10 * (1 - Gamma_k)`` for each envelope entered (with
    ``swept_check`` ``Gamma_k`` is its least value along the step; entering an envelope
    outweighs turning too fast); in
    cruise mode also 1 for each step where the flow vanishes short of the goal (the vehicle
    cannot stand still). Feasible means a violation of exactly 0.
Cost
    Predicted path length + ``||P_N - G||`` + ``smoothness_weight * sum(|dpsi| + |dtheta|)``.

The search
----------
The candidates of a cycle are the previous cycle's answer (the warm start, first, so it wins
ties and the coefficients do not flicker), a coarse grid, and a few pattern-search iterations
around the best: each iteration tries one step up and one down in every coordinate and then
halves the steps. ``rho0`` and ``sigma0`` are scale parameters (they enter as
``Gamma^(-1/rho)``), so the grid and the steps are geometric in them; ``theta`` is periodic
and its grid contains 0 (beside the obstacle) and, for an even count, pi. In 2-D the grid takes
both sides ``tau = +-1`` and the refinement keeps the side of the best. "Best" is the feasible
candidate of least cost or, when none is feasible, the one of least violation (flagged).

The whole search is one numba call, and so is every batch of :func:`evaluate_candidates`.
Once a feasible candidate is known (the warm start, usually, which is evaluated first), a
candidate is abandoned at its first violation, or as soon as ``length_j + w_s * turn_j +
||P_j - G||`` exceeds the best cost: that lower bound of the final cost never decreases along
the path, so an abandoned candidate could not have been chosen. This skips many of the
prediction steps and does not change the answer (``benchmarks/bench_rolling.py --no-prune``
measures what it saves).

Obstacles far from the horizon
------------------------------
An obstacle whose bounding sphere stays farther than ``horizon_steps * step_s * U +
cull_margin_m`` from the vehicle over the whole horizon is left out of the predicted flow: the
flow costs O(K^2) for the weights and O(K) transcendental functions for the modulation at every
step of every candidate. Such an obstacle cannot be entered within the horizon, but IFDS
weights fall off slowly (an obstacle's weight relative to a nearer one is about
``(Gamma_near - 1) / (Gamma_far - 1)``, and with ``f -> e`` far away a large ``rho0`` still
repels at 40 m), so leaving it out moves the predicted path a little. Measured over 150 random
scenes with 20 obstacles in a 60-m sensor range and one blocking the way (default grid): with
the default margin of 30 m (13 of the 20 obstacles kept) the chosen prediction moved by at
most 0.08 m at the end of the 15-m horizon (p95 0.04 m), 1 % of the fully scored candidates
changed feasibility and the chosen one was always feasible under the full flow; with 20 m (8
kept): 0.22 m, 2 %, and in 2 scenes the chosen candidate was infeasible under the full flow.
Culling saves more the more obstacles are known (``benchmarks/bench_rolling.py --no-cull``
measures it). The Gamma check itself stays exact for the path predicted: a cruise prediction
cannot leave the ball of radius ``N * step_s * U``, and a ``flow`` prediction that does leave
the culling ball is checked against every obstacle from then on. ``cull_margin_m=None`` keeps
every obstacle.
"""

from .config import RollingConfig
from .kernels import _evaluate_batch as _evaluate_batch
from .optimizer import CandidateScores, RollingOptimizer, RollingResult, evaluate_candidates

__all__ = [
    "RollingConfig",
    "RollingResult",
    "CandidateScores",
    "RollingOptimizer",
    "evaluate_candidates",
]
