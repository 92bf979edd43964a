"""The pictures of a REMUS 100 run in a current: fin and rpm panels against their limits, the
current's arrows in the plan view and in ``fluidnav field``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from matplotlib.figure import Figure  # noqa: E402

from fluidnav.obstacles import sphere  # noqa: E402
from fluidnav.runs import load_run, write_trajectory  # noqa: E402
from fluidnav.sim.config import Scenario  # noqa: E402
from fluidnav.sim.currents import ConstantCurrent  # noqa: E402
from fluidnav.sim.episode import run_episode  # noqa: E402
from fluidnav.vehicles.remus100 import Remus100Params  # noqa: E402
from fluidnav.viz.actuators import has_actuators  # noqa: E402
from fluidnav.viz.currents import GID_CURRENT  # noqa: E402
from fluidnav.viz.field import plot_field  # noqa: E402
from fluidnav.viz.plots import plot_episode  # noqa: E402
from fluidnav.viz.style import GID_LIMIT  # noqa: E402


@pytest.fixture(scope="module")
def remus_run():  # type: ignore[no-untyped-def]
    sc = Scenario(name="remus-in-a-current", vehicle=Remus100Params(), t_max_s=30.0,
                  goal=(70.0, 0.0, 10.0), current=ConstantCurrent(velocity_mps=(0.0, 0.3, 0.0)),
                  obstacles=(sphere((35.0, 2.0, 10.0), 5.0, id="rock"),))
    return run_episode(sc)


def test_trajectory_csv_has_the_model_columns(remus_run, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    write_trajectory(remus_run, tmp_path)
    header = (tmp_path / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header[-8:] == ["phi_deg", "u_mps", "v_mps", "w_mps", "p_dps", "delta_r_deg",
                           "delta_s_deg", "rpm"]
    again = load_run(tmp_path, scenario=remus_run.scenario)
    np.testing.assert_allclose(again.extra["rpm"], remus_run.extra["rpm"])


def test_fin_and_rpm_panels_against_their_limits(remus_run) -> None:  # type: ignore[no-untyped-def]
    assert has_actuators(remus_run)
    fig = plot_episode(remus_run)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert "fins (deg)" in labels and "propeller (rpm)" in labels
    fins = fig.axes[labels.index("fins (deg)")]
    lims = sorted(ln.get_ydata()[0] for ln in fins.get_lines() if ln.get_gid() == GID_LIMIT)
    assert lims == pytest.approx([-15.0, 15.0])
    rpm = fig.axes[labels.index("propeller (rpm)")]
    assert [ln.get_ydata()[0] for ln in rpm.get_lines() if ln.get_gid() == GID_LIMIT] == [1525.0]
    assert fig.axes[-1].get_xlabel() == "time (s)"


def test_current_arrows_in_the_plan_view_and_the_field(remus_run) -> None:  # type: ignore[no-untyped-def]
    fig = plot_episode(remus_run)
    plan = next(ax for ax in fig.axes if ax.get_title() == "plan view (north up)")
    quivers = [c for c in plan.collections if c.get_gid() == GID_CURRENT]
    assert len(quivers) == 1
    q = quivers[0]
    assert np.allclose(q.U, 0.3) and np.allclose(q.V, 0.0)  # east is drawn to the right
    ax = Figure().add_subplot(1, 1, 1)
    plot_field(remus_run.scenario, "x=35", ax=ax)  # a vertical plane: east right, depth down
    arrows = [c for c in ax.collections if c.get_gid() == GID_CURRENT]
    assert len(arrows) == 1 and np.allclose(arrows[0].U, 0.3)
    still = Scenario(t_max_s=1.0)
    assert not [c for c in plot_field(still, ax=Figure().add_subplot(1, 1, 1)).collections
                if c.get_gid() == GID_CURRENT]
    assert math.isfinite(float(remus_run.extra["delta_r_deg"].max()))
