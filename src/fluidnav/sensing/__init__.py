"""What the vehicle knows of the obstacles: the ideal sensor, and a forward-looking sonar with
the perception behind it (SPEC 10).

The rooms:

- :mod:`~fluidnav.sensing.base`: the :class:`Sensor` protocol, :class:`SensorParams`, the
  :class:`WorldView` a sensor looks through, the registry :data:`SENSORS`;
- :mod:`~fluidnav.sensing.ideal`: every obstacle within range as it is (the default);
- :mod:`~fluidnav.sensing.raycast`: beams against envelopes, occlusion;
- :mod:`~fluidnav.sensing.sonar`: the forward-looking sonar's fan and its pings;
- :mod:`~fluidnav.sensing.cluster`: returns into objects;
- :mod:`~fluidnav.sensing.envelope`: envelopes fitted to what was seen;
- :mod:`~fluidnav.sensing.kalman`: the filters (constant velocity, and at rest);
- :mod:`~fluidnav.sensing.measure`: clusters to measurements of tracks;
- :mod:`~fluidnav.sensing.tracks`: the multi-target tracker;
- :mod:`~fluidnav.sensing.perception`: the sonar sensor (ping, perceive, report);
- :mod:`~fluidnav.sensing.record`: what the perception recorded.

Examples
--------
>>> import math
>>> from fluidnav.sensing import SENSORS, SonarConfig
>>> SENSORS.names(), round(math.degrees(SonarConfig().horizontal_fov), 6)
(['ideal', 'sonar'], 130.0)
"""

from __future__ import annotations

from .base import SENSORS, Sensed, Sensor, SensorParams, WorldView, make_sensor
from .config import PerceptionConfig
from .ideal import IdealSensor, SensorConfig
from .record import SensingRecord
from .sonar import SonarConfig

__all__ = [
    "SENSORS",
    "IdealSensor",
    "PerceptionConfig",
    "Sensed",
    "SensingRecord",
    "Sensor",
    "SensorConfig",
    "SensorParams",
    "SonarConfig",
    "WorldView",
    "make_sensor",
]
