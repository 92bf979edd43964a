"""Ocean currents: the water's velocity at any position and time (the scenario's ``current``).

Three fields, each a frozen dataclass that is also the scenario file's ``current:`` section
(chosen by its ``kind`` key, generated from these classes like every other section):

- :class:`ConstantCurrent` (``kind: constant``): one velocity everywhere (the old
  ``current_mps: [vx, vy, vz]`` is this one);
- :class:`ProfileCurrent` (``kind: profile``): horizontal velocity against depth, linear in
  between, held beyond the ends;
- :class:`GriddedCurrent` (``kind: netcdf``): eastward and northward velocity on longitude,
  latitude, depth and time, read from a NetCDF file the way ocean models publish them
  (Copernicus Marine ``uo``/``vo``, HYCOM ``water_u``/``water_v``) with xarray
  (``pip install 'fluidnav[currents]'``), interpolated linearly in space and time. The
  scenario gives the geographic origin of its NED frame (``origin_deg: [lat, lon]``) and the
  date of ``t = 0``; positions map to latitude and longitude on the local tangent plane
  (``lat = lat0 + x / R``, ``lon = lon0 + y / (R cos lat0)``, R the mean Earth radius).
  Outside the grid the nearest edge holds; missing values (land, below the seabed) count as
  still water.

The episode asks :meth:`CurrentField.at` for the water's velocity (NED, m/s) at the vehicle's
position and time every step; the vehicle moves through it (the kinematic and point vehicles
drift with it, REMUS 100 feels it as a relative velocity) and the planner is told it.

Examples
--------
>>> field = make_current(ProfileCurrent(depths_m=(0.0, 50.0),
...                                     velocities_mps=((0.5, 0.0), (0.1, 0.0))), dims=3)
>>> field.at(np.array([0.0, 0.0, 25.0]), 0.0).tolist()
[0.3, 0.0, 0.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Protocol

import numpy as np
from numba import njit

from ..errors import FluidnavError, ScenarioError
from ..geometry import FloatArray

__all__ = [
    "ConstantCurrent", "ProfileCurrent", "GriddedCurrent", "CURRENTS", "CurrentField",
    "make_current", "EARTH_RADIUS_M",
]

EARTH_RADIUS_M = 6_371_008.8
"""Mean Earth radius (IUGG), m: the scale of the local tangent plane."""


def _k(default: Any, key: str, doc: str, **bounds: Any) -> Any:
    return field(default=default, metadata={"file_key": key, "doc": doc, **bounds})


@dataclass(frozen=True, slots=True, kw_only=True)
class ConstantCurrent:
    """The same water velocity everywhere and always."""

    kind: Literal["constant"] = "constant"
    velocity_mps: tuple[float, ...] = _k((0.0, 0.0, 0.0), "velocity_mps", "Water velocity "
                                         "[north, east(, down)], m/s.", ge=-20, le=20)


@dataclass(frozen=True, slots=True, kw_only=True)
class ProfileCurrent:
    """Horizontal water velocity against depth (3-D scenes)."""

    kind: Literal["profile"] = "profile"
    depths_m: tuple[float, ...] = _k((0.0,), "depths_m", "Depths of the profile's points, "
                                     "increasing, m.", ge=-1e4, le=1e5)
    velocities_mps: tuple[tuple[float, float], ...] = _k(
        ((0.0, 0.0),), "velocities_mps", "[north, east] water velocity at each depth, m/s.",
        ge=-20, le=20)

    def __post_init__(self) -> None:
        if len(self.depths_m) != len(self.velocities_mps) or not self.depths_m:
            raise ScenarioError(f"current.velocities_mps: must have one [north, east] per depth "
                                f"({len(self.depths_m)}), got {len(self.velocities_mps)}")
        if any(b <= a for a, b in zip(self.depths_m, self.depths_m[1:], strict=False)):
            raise ScenarioError(f"current.depths_m: must increase, got {list(self.depths_m)}")


@dataclass(frozen=True, slots=True, kw_only=True)
class GriddedCurrent:
    """Eastward and northward velocity on a lon-lat-depth-time grid from a NetCDF file."""

    kind: Literal["netcdf"] = "netcdf"
    file: str = _k("", "file", "The NetCDF file (a path relative to the working directory).",
                   min_length=1, max_length=4096)
    eastward: str = _k("uo", "eastward", "Name of the eastward velocity variable (m/s).")
    northward: str = _k("vo", "northward", "Name of the northward velocity variable (m/s).")
    origin_deg: tuple[float, float] = _k((0.0, 0.0), "origin_deg", "[latitude, longitude] of "
                                         "the NED frame's origin, deg.", ge=-180, le=360)
    start_time: str = _k("", "start_time", "Date and time of t = 0 (ISO 8601, the file's "
                         "time zone; empty: the file's first time).", max_length=64)


CURRENTS: dict[str, type] = {"constant": ConstantCurrent, "profile": ProfileCurrent,
                             "netcdf": GriddedCurrent}
"""``kind`` -> the dataclass of that ``current:`` section."""


class CurrentField(Protocol):
    """The water's velocity (NED, m/s, one per scene dimension) at a position and time."""

    def at(self, position: FloatArray, t: float) -> FloatArray:
        """The velocity at ``position`` (D,) m and ``t`` s; the caller must not change it."""
        ...


class _Constant:
    def __init__(self, velocity: FloatArray) -> None:
        self.velocity = velocity

    def at(self, position: FloatArray, t: float) -> FloatArray:
        return self.velocity


class _Profile:
    def __init__(self, spec: ProfileCurrent, dims: int) -> None:
        self.z = np.asarray(spec.depths_m, dtype=np.float64)
        v = np.asarray(spec.velocities_mps, dtype=np.float64)
        self.vn, self.ve = np.ascontiguousarray(v[:, 0]), np.ascontiguousarray(v[:, 1])
        self.dims = dims

    def at(self, position: FloatArray, t: float) -> FloatArray:
        z = float(position[2]) if self.dims == 3 else 0.0
        out = np.zeros(self.dims)
        out[0] = np.interp(z, self.z, self.vn)
        out[1] = np.interp(z, self.z, self.ve)
        return out


@njit(cache=True, inline="always")
def _bracket(axis: FloatArray, x: float) -> tuple[int, float]:  # pragma: no cover - compiled
    """Lower index and weight of ``x`` on the increasing ``axis`` (held at its ends)."""
    n = axis.shape[0]
    if n == 1 or x <= axis[0]:
        return 0, 0.0
    if x >= axis[n - 1]:
        return n - 2, 1.0
    i = int(np.searchsorted(axis, x)) - 1
    return i, float((x - axis[i]) / (axis[i + 1] - axis[i]))


@njit(cache=True)
def _interp4(
    t: FloatArray, z: FloatArray, lat: FloatArray, lon: FloatArray, u: FloatArray, v: FloatArray,
    tq: float, zq: float, latq: float, lonq: float,
) -> tuple[float, float]:  # pragma: no cover - compiled
    """Quadrilinear interpolation of ``u``, ``v`` (nt, nz, nlat, nlon) at one point."""
    it, wt = _bracket(t, tq)
    iz, wz = _bracket(z, zq)
    iy, wy = _bracket(lat, latq)
    ix, wx = _bracket(lon, lonq)
    su = 0.0
    sv = 0.0
    for a in range(2):
        ja = min(it + a, t.shape[0] - 1)
        fa = wt if a else 1.0 - wt
        for b in range(2):
            jb = min(iz + b, z.shape[0] - 1)
            fb = fa * (wz if b else 1.0 - wz)
            for c in range(2):
                jc = min(iy + c, lat.shape[0] - 1)
                fc = fb * (wy if c else 1.0 - wy)
                for d in range(2):
                    jd = min(ix + d, lon.shape[0] - 1)
                    f = fc * (wx if d else 1.0 - wx)
                    if f != 0.0:
                        su += f * u[ja, jb, jc, jd]
                        sv += f * v[ja, jb, jc, jd]
    return su, sv


_NAMES = {
    "lon": ("longitude", "lon", "x", "nav_lon"),
    "lat": ("latitude", "lat", "y", "nav_lat"),
    "depth": ("depth", "depth_m", "z", "lev", "deptht"),
    "time": ("time", "t", "time_counter"),
}


def _open(path: str) -> Any:
    try:
        import xarray as xr
    except ModuleNotFoundError:
        raise FluidnavError("current.kind netcdf needs xarray and netCDF4: pip install "
                            "'fluidnav[currents]'") from None
    if not Path(path).is_file():
        raise ScenarioError(f"current.file: no such file {path!r}")
    try:
        return xr.open_dataset(path, engine="netcdf4")  # the [currents] extra's backend
    except (OSError, ValueError) as exc:
        raise ScenarioError(f"current.file: cannot read {path!r} as NetCDF: "
                            f"{' '.join(str(exc).split())}") from None


def _axis(da: Any, role: str) -> str | None:
    for name in da.dims:
        if str(name).lower() in _NAMES[role]:
            return str(name)
    return None


class _Gridded:
    """A :class:`GriddedCurrent` read into memory (time in s from ``start_time``)."""

    def __init__(self, spec: GriddedCurrent, dims: int) -> None:
        ds = _open(spec.file)
        try:
            for key, name in (("eastward", spec.eastward), ("northward", spec.northward)):
                if name not in ds.variables:
                    raise ScenarioError(f"current.{key}: no variable {name!r} in {spec.file} "
                                        f"(it has {', '.join(map(str, ds.data_vars))})")
            ue, vn = ds[spec.eastward], ds[spec.northward]
            roles = {r: _axis(ue, r) for r in _NAMES}
            if roles["lon"] is None or roles["lat"] is None:
                raise ScenarioError(f"current.eastward: {spec.eastward!r} must vary with "
                                    f"longitude and latitude, has dimensions {list(ue.dims)}")
            extra = [d for d in ue.dims if d not in roles.values()]
            if extra:
                raise ScenarioError(f"current.eastward: unknown dimension {extra[0]!r} of "
                                    f"{spec.eastward!r} (known: time, depth, latitude, "
                                    "longitude)")
            order = [str(roles[r]) for r in ("time", "depth", "lat", "lon")
                     if roles[r] is not None]
            self.axes = [self._coord(ds, roles[r], r, spec) for r in ("time", "depth", "lat",
                                                                      "lon")]
            self.u = self._values(vn, order, roles)  # north
            self.v = self._values(ue, order, roles)  # east
        finally:
            ds.close()
        self.lat0, self.lon0 = (math.radians(a) for a in spec.origin_deg)
        self.dims = dims

    @staticmethod
    def _coord(ds: Any, name: str | None, role: str, spec: GriddedCurrent) -> FloatArray:
        if name is None:
            return np.zeros(1)
        c = ds[name].values
        if role == "time":
            if np.issubdtype(c.dtype, np.datetime64):
                t0 = np.datetime64(spec.start_time) if spec.start_time else c[0]
                c = (c - t0) / np.timedelta64(1, "s")
            elif spec.start_time:
                raise ScenarioError(f"current.start_time: the file's time axis {name!r} has "
                                    f"no dates, got {spec.start_time!r}")
        c = np.asarray(c, dtype=np.float64)
        if role in ("lat", "lon"):
            c = np.radians(c)
        if c.size > 1 and not np.all(np.diff(c) > 0):
            raise ScenarioError(f"current.file: coordinate {name!r} must increase")
        return np.ascontiguousarray(c)

    @staticmethod
    def _values(da: Any, order: list[str], roles: dict[str, str | None]) -> FloatArray:
        arr = np.asarray(da.transpose(*order).values, dtype=np.float64)
        shape = [1 if roles[r] is None else arr.shape[order.index(str(roles[r]))]
                 for r in ("time", "depth", "lat", "lon")]
        arr = np.where(np.isfinite(arr), arr, 0.0)  # land and below the seabed: still water
        return np.ascontiguousarray(arr.reshape(shape))

    def at(self, position: FloatArray, t: float) -> FloatArray:
        lat = self.lat0 + float(position[0]) / EARTH_RADIUS_M
        lon = self.lon0 + float(position[1]) / (EARTH_RADIUS_M * math.cos(self.lat0))
        z = float(position[2]) if self.dims == 3 else 0.0
        ta, za, la, lo = self.axes
        u, v = _interp4(ta, za, la, lo, self.u, self.v, float(t), z, lat, lon)
        out = np.zeros(self.dims)
        out[0], out[1] = u, v
        return out


def make_current(spec: Any, dims: int) -> CurrentField | None:
    """The field of a ``current:`` section (or a ``current_mps`` vector), None for none.

    Raises
    ------
    ScenarioError
        A profile in a 2-D scene, a vector of the wrong length, an unreadable NetCDF file.
    """
    if spec is None:
        return None
    if isinstance(spec, ConstantCurrent):
        spec = spec.velocity_mps
    if isinstance(spec, tuple | list | np.ndarray):
        vec = np.asarray(spec, dtype=np.float64)
        if vec.shape not in ((dims,), (3,)) or (dims == 2 and vec.shape == (3,) and vec[2]):
            raise ScenarioError(f"current.velocity_mps: must have {dims} numbers in a "
                                f"{dims}-D scenario, got {vec.tolist()}")
        return _Constant(np.ascontiguousarray(vec[:dims]))
    if isinstance(spec, ProfileCurrent):
        return _Profile(spec, dims)
    if isinstance(spec, GriddedCurrent):
        return _Gridded(spec, dims)
    raise ScenarioError(f"current: unknown kind {type(spec).__name__}")
