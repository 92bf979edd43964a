"""Animation of one run: ``animation.gif`` always, ``animation.mp4`` with imageio-ffmpeg.

Each frame shows the plan view (east right, north up) with the obstacles that exist at that
instant where they are, the vehicle and its trail coloured by mode, the sensor range, and while
the vehicle evades, the collision cone (the two lines from the vehicle tangent to the bounding
circle of the threat's planning envelope) and the guidance point; a clock; for a 3-D run also
the depth profile along the track with the vehicle on it.

Frames are rendered once with the Agg canvas and written to both files: the GIF with Pillow
(a dependency of matplotlib, so no extra is needed) on one fixed palette, which lets Pillow
store only the part of each frame that changed; the MP4 through the ffmpeg binary that
``imageio-ffmpeg`` ships (extra ``[viz]``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import FluidnavError, OutputError
from ..geometry import FloatArray
from .panels import plot_depth
from .shapes import (
    _grow_distance,
    along_track,
    envelope_outline,
    obstacle_centers,
    obstacle_exists,
    obstacle_names,
)
from .style import GID_OBSTACLE, MODE_COLORS, MOVING_COLOR, OBSTACLE_COLOR, _agg

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.result import EpisodeResult

__all__ = ["animate_run", "frame_indices", "mp4_available", "MP4_HINT"]

MP4_HINT = "pip install 'fluidnav[viz]'"
CONE_COLOR = "#ff7f0e"
SENSOR_COLOR = "#17becf"


def mp4_available() -> bool:
    """Whether ``imageio-ffmpeg`` and its ffmpeg binary are usable."""
    try:
        import imageio_ffmpeg

        imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError, OSError):
        return False
    return True


def frame_indices(n: int, max_frames: int) -> np.ndarray:
    """Sample indices of the frames: at most ``max_frames``, evenly spaced, first and last kept.

    Examples
    --------
    >>> frame_indices(11, 3).tolist()
    [0, 5, 10]
    """
    if n <= 0:
        return np.zeros(0, dtype=np.int64)
    m = max(1, min(int(max_frames), n))
    if m == 1:
        return np.array([n - 1], dtype=np.int64)
    return np.unique(np.round(np.linspace(0, n - 1, m)).astype(np.int64))


def _cone_polygon(
    p: FloatArray, c: FloatArray, radius: float, reach: float
) -> FloatArray | None:
    """The collision cone in the plan view as a triangle (east, north): apex at the vehicle.

    ``p`` and ``c`` are (north, east) of the vehicle and of the threat's centre; the edges are
    tangent to the circle of ``radius`` about ``c`` and ``reach`` long. None when the vehicle is
    inside the circle.
    """
    r = np.array([c[1] - p[1], c[0] - p[0]])  # east, north
    d = float(np.hypot(r[0], r[1]))
    if d <= radius or d == 0.0:
        return None
    beta = math.asin(radius / d)
    u = r / d
    out = [np.array([p[1], p[0]])]
    for sgn in (1.0, -1.0):
        cb, sb = math.cos(sgn * beta), math.sin(sgn * beta)
        edge = np.array([cb * u[0] - sb * u[1], sb * u[0] + cb * u[1]])
        out.append(out[0] + reach * edge)
    return np.asarray(out)


def _vehicle_glyph(p: FloatArray, psi: float, size: float) -> FloatArray:
    """A triangle (east, north) at ``p`` (north, east) pointing along heading ``psi``."""
    fwd = np.array([math.sin(psi), math.cos(psi)])
    side = np.array([fwd[1], -fwd[0]])
    base = np.array([p[1], p[0]])
    return np.asarray([base + size * fwd, base - 0.5 * size * fwd + 0.45 * size * side,
                       base - 0.5 * size * fwd - 0.45 * size * side])


class _Scene:
    """The figure and the artists that change from frame to frame."""

    def __init__(self, result: EpisodeResult, frames: np.ndarray, dpi: int) -> None:
        self.result = result
        lo, hi = self._extent(result, result.t[frames])
        span = float(np.max(hi - lo))
        left, width, height = self._layout(result, lo, hi, dpi)
        self._draw_static(result)
        self._add_dynamic(result, span, left, width, height)
        self._add_legend()
        self._add_depth(result)

        self.dynamic: list[Any] = [*self.patches, self.cone, self.bound, self.sensor, self.trail,
                                   self.edge1, self.edge2, self.guide_line, self.guide,
                                   self.vehicle, self.clock]
        if self.depth_path is not None:
            self.dynamic += [self.depth_path, self.depth_dot]
        self.dynamic.sort(key=lambda a: a.get_zorder())  # blitting draws in this order
        for a in self.dynamic:
            a.set_animated(True)
        self.canvas.draw()  # everything static, once
        self.background = self.canvas.copy_from_bbox(self.fig.bbox)

    def _extent(self, result: EpisodeResult, ft: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The scene's (north, east) extent over every frame (at times ``ft``).

        Keeps each obstacle's outline about its centre, its centres and whether it exists at
        each frame.
        """
        sc = result.scenario
        p = result.position
        pts = [p[:, :2], np.asarray([sc.start[:2], sc.goal[:2]])]
        if sc.waypoints:
            pts.append(np.asarray(sc.waypoints)[:, :2])
        lo = np.min(np.vstack(pts), axis=0)
        hi = np.max(np.vstack(pts), axis=0)
        self.rings: list[FloatArray] = []
        self.centers: list[FloatArray] = []
        self.exists: list[np.ndarray] = []
        for o in sc.obstacles:
            c = obstacle_centers(o, ft)
            ex = obstacle_exists(o, ft)
            self.centers.append(c)
            self.exists.append(ex)
            ring = envelope_outline(o, np.zeros(o.dim))[:, :2]
            self.rings.append(ring)
            if np.any(ex):
                lo = np.minimum(lo, np.min(c[ex, :2], axis=0) + ring.min(axis=0))
                hi = np.maximum(hi, np.max(c[ex, :2], axis=0) + ring.max(axis=0))
        return lo, hi

    def _layout(
        self, result: EpisodeResult, lo: FloatArray, hi: FloatArray, dpi: int
    ) -> tuple[float, float, float]:
        """The figure, its plan axes (and depth axes for a 3-D run) and the title.

        Returns the left margin, the width and the height of the figure (in).
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        sc = result.scenario
        three = result.dims == 3
        # figure size from the scene's shape (plan box at most 7 in), in whole 16 px blocks
        ext = np.maximum(hi - lo, 1e-6) * 1.08
        aspect = float(ext[1] / ext[0])  # east span over north span
        if aspect >= 1.0:
            w_ax, h_ax = 7.0, float(np.clip(7.0 / aspect, 3.0, 7.0))
        else:
            w_ax, h_ax = float(np.clip(7.0 * aspect, 4.6, 7.0)), 7.0
        left, right, top, bottom, gap, h_depth = 0.8, 0.25, 0.62, 0.6, 0.75, 1.6
        width = left + w_ax + right
        height = top + h_ax + bottom + ((gap + h_depth) if three else 0.0)
        width = round(width * dpi / 16.0) * 16.0 / dpi
        height = round(height * dpi / 16.0) * 16.0 / dpi
        w_ax = width - left - right
        fig = Figure(figsize=(width, height), dpi=dpi)
        self.canvas = FigureCanvasAgg(fig)
        self.fig = fig
        ax = fig.add_axes((left / width, 1.0 - (top + h_ax) / height, w_ax / width,
                           h_ax / height))
        self.axd: Any = None
        if three:
            self.axd = fig.add_axes((left / width, bottom / height, w_ax / width,
                                     h_depth / height))
        self.ax = ax
        ax.update_datalim([(lo[1], lo[0]), (hi[1], hi[0])])
        ax.margins(0.04)
        ax.autoscale_view()
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("east y (m)")
        ax.set_ylabel("north x (m)")
        ax.grid(True, lw=0.3, alpha=0.5)
        fig.text(left / width, 1.0 - 0.08 / height, f"{sc.name}: {result.status}", ha="left",
                 va="top", fontsize=11, fontweight="bold")
        return left, width, height

    def _draw_static(self, result: EpisodeResult) -> None:
        """What does not move: tracks of moving obstacles, start, goal, waypoints."""
        sc = result.scenario
        t = result.t
        ax = self.ax
        for o in sc.obstacles:
            if o.is_moving:
                ex = obstacle_exists(o, t)
                if np.any(ex):
                    c = obstacle_centers(o, t[ex])
                    ax.plot(c[:, 1], c[:, 0], ls=":", lw=0.9, color=MOVING_COLOR, alpha=0.7)
        ax.plot(sc.start[1], sc.start[0], "o", color="k", ms=5, zorder=6)
        ax.plot(sc.goal[1], sc.goal[0], "*", color="gold", mec="k", ms=13, zorder=6)
        if sc.waypoints:
            w = np.asarray(sc.waypoints)
            ax.plot(w[:, 1], w[:, 0], "D", color="w", mec="k", ms=5, zorder=6)

    def _add_dynamic(
        self, result: EpisodeResult, span: float, left: float, width: float, height: float
    ) -> None:
        """The artists :meth:`update` moves: obstacles, trail, vehicle, sensor, cone, clock."""
        from matplotlib.collections import LineCollection
        from matplotlib.patches import Circle, Polygon

        sc = result.scenario
        p = result.position
        ax = self.ax
        self.patches = []
        for o in sc.obstacles:
            color = MOVING_COLOR if o.is_moving else OBSTACLE_COLOR
            patch = Polygon(np.zeros((3, 2)), closed=True, facecolor=color, edgecolor=color,
                            alpha=0.7, lw=1.0, zorder=3, visible=False)
            patch.set_gid(GID_OBSTACLE)
            ax.add_artist(patch)  # moving: no effect on the limits
            self.patches.append(patch)
        en = p[:, [1, 0]]
        self.segs = np.stack([en[:-1], en[1:]], axis=1)
        self.colors = [MODE_COLORS.get(str(m), "k") for m in np.asarray(result.mode)[:-1]]
        self.trail = LineCollection([], linewidths=2.0, zorder=4, capstyle="round",
                                    joinstyle="round")
        ax.add_collection(self.trail, autolim=False)
        self.glyph_size = max(1.0, span / 50.0)
        self.vehicle = Polygon(np.zeros((3, 2)), closed=True, facecolor="k", edgecolor="k",
                               zorder=7)
        ax.add_artist(self.vehicle)
        self.sensor = Circle((0.0, 0.0), sc.sensor.range_m, fill=False, ls="--", lw=0.9,
                             color=SENSOR_COLOR, zorder=3)
        ax.add_artist(self.sensor)
        self.cone = Polygon(np.zeros((3, 2)), closed=True, facecolor=CONE_COLOR, alpha=0.2,
                            edgecolor="none", zorder=1.5, visible=False)
        ax.add_artist(self.cone)
        (self.edge1,) = ax.plot([], [], color=CONE_COLOR, lw=1.3, zorder=5)
        (self.edge2,) = ax.plot([], [], color=CONE_COLOR, lw=1.3, zorder=5)
        self.bound = Circle((0.0, 0.0), 1.0, fill=False, ls="--", lw=0.9, color=CONE_COLOR,
                            zorder=5, visible=False)
        ax.add_artist(self.bound)
        (self.guide_line,) = ax.plot([], [], ls=":", lw=1.0, color=MODE_COLORS["evade"],
                                     zorder=6)
        (self.guide,) = ax.plot([], [], "X", color=MODE_COLORS["evade"], mec="k", ms=9,
                                zorder=8)
        self.clock = self.fig.text(left / width, 1.0 - 0.34 / height, "", ha="left",
                                   va="top", fontsize=10, family="monospace", zorder=9)
        self.grow = _grow_distance(result)
        self.names = obstacle_names(sc.obstacles)
        self.bound_radius = [o.grown(self.grow).bounding_radius for o in sc.obstacles]
        self.reach = 0.0

    def _add_legend(self) -> None:
        """A legend of the modes, the sensor range, the cone and the guidance point."""
        from matplotlib.lines import Line2D

        handles = [Line2D([], [], color=MODE_COLORS[m], lw=2, label=m) for m in MODE_COLORS]
        handles += [
            Line2D([], [], color=SENSOR_COLOR, ls="--", lw=0.9, label="sensor range"),
            Line2D([], [], color=CONE_COLOR, lw=1.3, label="collision cone"),
            Line2D([], [], marker="X", color=MODE_COLORS["evade"], mec="k", ls="", ms=8,
                   label="guidance point"),
        ]
        self.ax.legend(handles=handles, fontsize=7, loc="lower right", framealpha=0.85, ncol=2)

    def _add_depth(self, result: EpisodeResult) -> None:
        """For a 3-D run: the depth profile, its path drawn frame by frame, the vehicle dot."""
        self.depth_path: Any = None
        self.depth_dot: Any = None
        if self.axd is not None:
            drawn = plot_depth(self.axd, result)
            self.depth_path = drawn["path"]
            self.depth_segs = self.depth_path.get_segments()
            self.depth_path.set_segments([])
            self.s = along_track(result)
            (self.depth_dot,) = self.axd.plot([], [], "o", color="k", ms=6, zorder=8)
            self.axd.set_title("")
            self.axd.tick_params(labelsize=8)

    def update(self, frame: int, j: int) -> None:
        """Move every dynamic artist to sample ``j`` (frame number ``frame``)."""
        res = self.result
        p = res.position[j]
        t = float(res.t[j])
        for k, patch in enumerate(self.patches):
            ex = bool(self.exists[k][frame])
            patch.set_visible(ex)
            if ex:
                c = self.centers[k][frame]
                patch.set_xy(self.rings[k][:, ::-1] + np.array([c[1], c[0]]))
        self.trail.set_segments(list(self.segs[:j]))
        self.trail.set_color(self.colors[:j])
        self.vehicle.set_xy(_vehicle_glyph(p, float(res.psi[j]), self.glyph_size))
        self.sensor.center = (p[1], p[0])
        mode = str(res.mode[j])
        k = int(res.threat[j])
        cone = None
        if mode == "evade" and 0 <= k < len(self.patches):
            c = self.centers[k][frame]
            rad = self.bound_radius[k]
            d = float(np.hypot(c[0] - p[0], c[1] - p[1]))
            reach = math.sqrt(max(d * d - rad * rad, 0.0)) + rad
            cone = _cone_polygon(p, c, rad, reach)
            self.bound.center = (c[1], c[0])
            self.bound.set_radius(rad)
        self.bound.set_visible(cone is not None)
        self.cone.set_visible(cone is not None)
        if cone is not None:
            self.cone.set_xy(cone)
            self.edge1.set_data(cone[[0, 1], 0], cone[[0, 1], 1])
            self.edge2.set_data(cone[[0, 2], 0], cone[[0, 2], 1])
        else:
            self.edge1.set_data([], [])
            self.edge2.set_data([], [])
        tgt = res.target[j]
        if mode == "evade" and np.all(np.isfinite(tgt)):
            self.guide.set_data([tgt[1]], [tgt[0]])
            self.guide_line.set_data([p[1], tgt[1]], [p[0], tgt[0]])
        else:
            self.guide.set_data([], [])
            self.guide_line.set_data([], [])
        label = f"t = {t:6.1f} s  {mode}"
        if mode == "evade" and 0 <= k < len(self.names):
            label += f" ({self.names[k]})"
        self.clock.set_text(label)
        if self.depth_path is not None:
            self.depth_path.set_segments(self.depth_segs[:j])
            self.depth_path.set_color(self.colors[:j])
            self.depth_dot.set_data([self.s[j]], [p[2]])

    def render(self) -> np.ndarray:
        """The current frame as an (h, w, 3) uint8 array (static background + dynamic)."""
        self.canvas.restore_region(self.background)
        for a in self.dynamic:
            if a.get_visible():
                self.fig.draw_artist(a)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


def animate_run(
    result: EpisodeResult, out_dir: str | Path, *, mp4: bool | None = None, fps: int = 12,
    max_frames: int = 150, dpi: int = 80, progress: Callable[[float], None] | None = None,
) -> list[Path]:
    """Write ``animation.gif`` (and ``animation.mp4``) of a run into ``out_dir``.

    Parameters
    ----------
    result : EpisodeResult
    out_dir : str or Path
        An existing directory (a run directory).
    mp4 : bool or None
        None: also write the MP4 when imageio-ffmpeg is available; True: require it (else
        :class:`~fluidnav.errors.FluidnavError` naming the extra); False: GIF only.
    fps : int
        Frames per second of both files.
    max_frames : int
        At most this many frames, evenly spaced over the run (a 300 s run at the default 150
        frames is one frame per 2 s of simulated time).
    dpi : int
        Pixels per inch (the figure is 8 x 8 in for a 3-D run, 8 x 7 in for a 2-D run).
    progress : callable, optional
        Called with the fraction of the frames drawn, after each frame.

    Returns
    -------
    list of Path
        The files written, the GIF first.
    """
    out = Path(out_dir)
    if not out.is_dir():
        raise OutputError(f"{out}: not a directory")
    if fps <= 0 or max_frames <= 0 or dpi <= 0:
        raise FluidnavError(f"animate: fps, max_frames and dpi must be > 0, got {fps}, "
                            f"{max_frames}, {dpi}")
    if len(result) == 0:
        raise FluidnavError("animate: the run has no samples")
    want_mp4 = mp4_available() if mp4 is None else bool(mp4)
    if want_mp4 and not mp4_available():
        raise FluidnavError(f"animation.mp4 needs imageio-ffmpeg: {MP4_HINT}")
    _agg()
    from PIL import Image

    frames = frame_indices(len(result), max_frames)
    scene = _Scene(result, frames, dpi)
    gif_path = out / "animation.gif"
    mp4_path = out / "animation.mp4"
    writer: Any = None
    palette: Any = None
    images = []
    try:
        for f, j in enumerate(frames):
            scene.update(f, int(j))
            rgb = scene.render()
            if writer is None and want_mp4:
                writer = _mp4_writer(mp4_path, rgb.shape, fps)
            if writer is not None:
                writer.send(_even(rgb).tobytes())
            img = Image.fromarray(rgb)
            if palette is None:
                palette = _palette(rgb)
            images.append(img.quantize(palette=palette, dither=Image.Dither.NONE))
            if progress is not None:
                progress((f + 1) / len(frames))
    finally:
        if writer is not None:
            writer.close()
    duration = max(20, int(round(1000.0 / fps)))
    images[0].save(gif_path, save_all=True, append_images=images[1:], duration=duration,
                   loop=0)
    return [gif_path, mp4_path] if want_mp4 else [gif_path]


#: Colours every frame may use; the GIF palette always holds them and their blends with white.
_KEY_COLORS = (*MODE_COLORS.values(), CONE_COLOR, SENSOR_COLOR, MOVING_COLOR, OBSTACLE_COLOR,
               "#ffd700", "#000000", "#ffffff")


def _palette(rgb: np.ndarray) -> Any:
    """A 256-colour palette image from the first frame plus swatches of the key colours.

    Median cut weighs colours by their pixel count, so a thin red line of the first frame would
    otherwise get no entry of its own; the swatches give every key colour and its translucent
    blends (alpha 0.5, 0.2) a block of pixels.
    """
    from matplotlib.colors import to_rgb
    from PIL import Image

    block = 12
    blends = []
    for c in _KEY_COLORS:
        base = np.asarray(to_rgb(c))
        for alpha in (1.0, 0.7, 0.5, 0.2):
            blends.append(alpha * base + (1.0 - alpha) * 1.0)
    sw = np.repeat(np.round(np.asarray(blends) * 255.0).astype(np.uint8), block, axis=0)
    sw = np.repeat(sw[:, None, :], rgb.shape[1], axis=1)
    composite = np.concatenate([rgb, sw], axis=0)
    return Image.fromarray(composite).quantize(colors=256, method=Image.Quantize.MEDIANCUT,
                                               dither=Image.Dither.NONE)


def _even(rgb: np.ndarray) -> np.ndarray:
    """Pad an image with white to even width and height (what yuv420p needs)."""
    h, w = rgb.shape[:2]
    ph, pw = h % 2, w % 2
    if ph or pw:
        rgb = np.pad(rgb, ((0, ph), (0, pw), (0, 0)), constant_values=255)
    return np.ascontiguousarray(rgb)


def _mp4_writer(path: Path, shape: tuple[int, ...], fps: int) -> Any:
    """A primed imageio-ffmpeg generator that takes RGB frames of ``shape`` (h, w, 3)."""
    import imageio_ffmpeg

    h, w = shape[0] + shape[0] % 2, shape[1] + shape[1] % 2
    gen = imageio_ffmpeg.write_frames(
        str(path), (w, h), fps=fps, codec="libx264", pix_fmt_in="rgb24",
        pix_fmt_out="yuv420p", macro_block_size=1, ffmpeg_log_level="error",
        output_params=["-crf", "26"],
    )
    gen.send(None)
    return gen
