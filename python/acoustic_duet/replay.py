"""Replays of traced trials: a self-contained HTML viewer (no server, no network, data
embedded) and movies rendered with matplotlib (GIF through Pillow, MP4 through ffmpeg)."""

from __future__ import annotations

import json
import math
import shutil
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .config import Config

ZONE_COLOURS = {"E10": ("black", "grey"), "E01": ("grey", "black"), "E00": ("grey", "grey"), "E11": ("black", "black")}


def _round(values, digits: int = 3) -> list:
    return [round(float(v), digits) for v in values]


def trials_of(frame):
    """The trial list of a trace frame: environment, outcome (``running`` if unfinished) and
    cycles of each trial."""
    trials = frame.groupby("trial", sort=True).agg(environment=("environment", "first"),
                                                    outcome=("outcome", "last"), cycles=("cycle", "size"))
    trials["outcome"] = trials.outcome.fillna("running")
    return trials.reset_index()


def arena_of(config: Config) -> dict[str, Any]:
    """The geometry the viewer and the movie draw."""
    return {"width": config["arena.width"], "length": config["arena.length"],
            "light_y": config["arena.side_light_y"], "zone_radius": config["arena.zone_radius"],
            "door_half_length": config["door.half_length"], "door_half_thickness": config["door.half_thickness"],
            "robot_radius": config["robot.radius"], "ir_range": config["sensors.ir_range"],
            "ir_angles": [math.radians(a) for a in config["sensors.ir_angles_deg"]]}


def replay_data(frame, trials=None, config: Config | None = None, title: str = "") -> dict[str, Any]:
    """The compact, JSON-ready form of a trace (from ``duet trace``, ``Simulation.trace()`` or a
    post-evaluation trace) that the viewer and the movie draw from."""
    config = config or Config.preset("paper")
    trials = trials_of(frame) if trials is None else trials
    sensors = ["IR1", "IR2", "IR3", "IR4", "IR5", "SI", "FS", "speaker", "sc"]
    robots = []
    for i in (0, 1):
        r = {"x": _round(frame[f"r{i}_x"]), "y": _round(frame[f"r{i}_y"]), "h": _round(frame[f"r{i}_heading"])}
        for s in sensors:
            name = f"r{i}_{s}"
            if name not in frame:
                r[s] = [0] * len(frame)  # a trace of hand-driven robots has no Sc
                continue
            col = frame[name]
            r[s] = [int(bool(v)) for v in col] if s in ("speaker", "sc") else _round(col)
        robots.append(r)
    boundaries = [int(i) for i in np.flatnonzero(np.diff(frame.trial.to_numpy())) + 1]
    return {
        "title": title,
        "dt": config["trial.dt"],
        "arena": arena_of(config),
        "cycles": len(frame),
        "trial": [int(t) for t in frame.trial],
        "cycle": [int(c) for c in frame.cycle],
        "phase": [int(p) for p in frame.phase],
        "lights": [[int(bool(a)), int(bool(b)), int(bool(c))] for a, b, c in zip(frame.L1, frame.L2, frame.L3)],
        "door": _round(frame.door_angle, 4),
        "robots": robots,
        "trials": [{"environment": t.environment, "outcome": t.outcome, "cycles": int(t.cycles),
                    "zones": ZONE_COLOURS[t.environment]} for t in trials.itertuples()],
        "boundaries": [0] + boundaries,
    }


def write_html(data: dict[str, Any], out: str | Path) -> Path:
    template = resources.files("acoustic_duet").joinpath("viewer/replay.html").read_text()
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    page = template.replace("/*__REPLAY_DATA__*/null", payload)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(page)
    return out


def frames_for(cycles: int, fps: int, speed: float, dt: float) -> list[int]:
    """Indices of the cycles shown, one frame per ``speed / fps`` seconds of simulated time."""
    step = max(1, int(round(speed / (fps * dt))))
    shown = list(range(0, cycles, step))
    if shown[-1] != cycles - 1:
        shown.append(cycles - 1)
    return shown


class Scene:
    """The movie's drawing of the arena: walls, the two painted zones, the lights, the door and
    the robots (a ring while a speaker sounds, a line for the heading, the trail of the trial).
    Drawn on its own Agg canvas, so it needs no display and leaves pyplot's backend alone."""

    def __init__(self, arena: dict[str, Any], figsize: tuple[float, float] = (3.2, 6.6), dpi: float = 100) -> None:
        from matplotlib import patches
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        a = arena
        hw, hl = a["width"] / 2, a["length"] / 2
        self.radius = R = a["robot_radius"]
        self.fig = Figure(figsize=figsize, dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        ax = self.ax = self.fig.add_subplot()
        ax.set(xlim=(-hw - 2, hw + 2), ylim=(-hl - 2, hl + 2), aspect="equal")
        ax.axis("off")
        ax.add_patch(patches.Rectangle((-hw, -hl), 2 * hw, 2 * hl, fill=True, facecolor="white", edgecolor="black"))
        self.zones = [patches.Wedge((0, s * a["light_y"]), a["zone_radius"], 0 if s < 0 else 180, 180 if s < 0 else 360)
                      for s in (-1, 1)]
        for z in self.zones:
            ax.add_patch(z)
        self.lights = [patches.Circle((0, y), 1.6) for y in (-a["light_y"], a["light_y"], 0)]
        for light in self.lights:
            ax.add_patch(light)
        self.door = patches.Rectangle((-a["door_half_length"], -a["door_half_thickness"]), 2 * a["door_half_length"],
                                      2 * a["door_half_thickness"], color="#6b4f2a")
        ax.add_patch(self.door)
        colours = ["#1f4e9c", "#c0392b"]
        self.bodies = [patches.Circle((0, 0), R, color=c, alpha=0.85) for c in colours]
        self.rings = [patches.Circle((0, 0), R + 1.6, fill=False, edgecolor=c, linewidth=1.5) for c in colours]
        for p in self.bodies + self.rings:
            ax.add_patch(p)
        self.noses = [ax.plot([], [], color="white", linewidth=2)[0] for _ in range(2)]
        self.trails = [ax.plot([], [], color=c, linewidth=0.8, alpha=0.5)[0] for c in colours]
        self.label = ax.text(0, hl + 4, "", ha="center", fontsize=8)

    def draw(self, zones: tuple[str, str], lights: Any, door_angle: float, robots: Any, speakers: Any,
             trails: Any, label: str) -> list[Any]:
        """One frame: ``zones`` the colours near L1 and L2, ``robots`` two (x, y, heading),
        ``trails`` two (xs, ys)."""
        import matplotlib.transforms

        for z, colour in zip(self.zones, zones):
            z.set_facecolor("#888888" if colour == "grey" else "#111111")
        for light, on in zip(self.lights, lights):
            light.set_facecolor("#ffd21f" if on else "#dddddd")
        self.door.set_transform(matplotlib.transforms.Affine2D().rotate(door_angle) + self.ax.transData)
        R = self.radius
        for i, (x, y, h) in enumerate(robots):
            self.bodies[i].center = self.rings[i].center = (x, y)
            self.rings[i].set_visible(bool(speakers[i]))
            self.noses[i].set_data([x, x + R * math.cos(h)], [y, y + R * math.sin(h)])
            self.trails[i].set_data(*trails[i])
        self.label.set_text(label)
        return [*self.bodies, *self.rings, *self.noses, *self.trails, self.door, self.label]

    def rgb(self) -> np.ndarray:
        """The frame as an (H, W, 3) uint8 array."""
        self.canvas.draw()  # type: ignore[no-untyped-call]
        rgba = np.asarray(self.canvas.buffer_rgba())  # type: ignore[no-untyped-call]
        return rgba[..., :3].copy()


def write_movie(data: dict[str, Any], out: str | Path, fps: int = 20, speed: float = 5.0) -> tuple[Path, int]:
    """Renders the replay scene frame by frame; returns the path and the number of frames."""
    from matplotlib import animation

    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"--out {str(out)!r}: expected a .gif or .mp4 file")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise ValueError("MP4 needs ffmpeg, which is not installed here (e.g. apt-get install ffmpeg); "
                         "write a .gif instead")
    shown = frames_for(data["cycles"], fps, speed, data["dt"])
    scene = Scene(data["arena"])

    def draw(k: int) -> list[Any]:
        n = shown[k]
        trial = data["trials"][data["trial"][n]]
        start = data["boundaries"][data["trial"][n]]
        robots = data["robots"]
        return scene.draw(
            trial["zones"], data["lights"][n], data["door"][n],
            [(rob["x"][n], rob["y"][n], rob["h"][n]) for rob in robots], [rob["speaker"][n] for rob in robots],
            [(rob["x"][start:n + 1], rob["y"][start:n + 1]) for rob in robots],
            f"trial {data['trial'][n] + 1} {trial['environment']}  t = {data['cycle'][n] * data['dt']:.1f} s  "
            f"phase {data['phase'][n]}")

    movie = animation.FuncAnimation(scene.fig, draw, frames=len(shown), blit=False)
    writer = animation.PillowWriter(fps=fps) if suffix == ".gif" else animation.FFMpegWriter(fps=fps)
    out.parent.mkdir(parents=True, exist_ok=True)
    movie.save(out, writer=writer)
    return out, len(shown)
