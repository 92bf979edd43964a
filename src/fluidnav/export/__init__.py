"""Results that leave fluidnav, each module behind its extra.

:mod:`.ros2` writes a run as a ROS 2 bag (MCAP, ``pip install 'fluidnav[ros2]'``) for RViz and
Foxglove; :mod:`.gym` offers Gymnasium environments (``pip install 'fluidnav[gym]'``) that step
the episode loop itself. Nothing here is imported by ``import fluidnav``.
"""
