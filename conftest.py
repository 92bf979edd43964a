"""pytest at the root: the docstring examples of modules whose optional extra is missing are
not collected (the tests of that extra skip with the reason, see tests/)."""

from __future__ import annotations

import importlib.util

OPTIONAL = {
    # module of fluidnav -> the package its extra installs
    "src/fluidnav/export/ros2.py": "rosbags",
    "src/fluidnav/export/gym.py": "gymnasium",
    "src/fluidnav/sim/netcdf.py": "xarray",
    "src/fluidnav/bench/dask.py": "distributed",
    "src/fluidnav/planners/orca.py": "pyrvo",
}

collect_ignore = [path for path, package in OPTIONAL.items()
                  if importlib.util.find_spec(package) is None]
