"""A rigid-body reference for the door: the same bar, arena and robots in pymunk (Chipmunk 2D).

The core's door is kinematic (docs/model.md, "The door rule"). The paper simulated it with ODE
(§3) and says only that one robot's push is not enough to open it (§2). This module builds that
statement as physics, so that the kinematic rule can be checked against it
(``experiments/door_physics.py``, docs/model/door_physics.md):

- the **door** is a dynamic bar on a pivot at (0, 0), with Coulomb hinge friction (a motor of
  rate 0 whose torque is capped at the friction torque), a 0..90 degree limit in the direction
  the environment allows and a ratchet against the other;
- each **robot** is a dynamic disc driven through a kinematic control body, as in pymunk's tank
  example: the control body moves at the speed the wheels command, and a pivot joint and a gear
  joint, each with a capped force, drag the robot after it. A robot pushing something that does
  not give way therefore stalls at its traction limit instead of passing through;
- the **walls** are static segments; contact friction comes from the shapes.

Units are cm, s and kg throughout, so a force is in kg cm / s^2 (= 0.01 N, a centinewton) and a
torque in kg cm^2 / s^2 (= 1e-4 N m).

The outcome rules are the core's (docs/model.md, "End of a trial"), checked every 0.1 s cycle on
the state at its end: crash, then trial-and-error (touching both arms), then success, then
timeout. Each cycle is ``substeps`` physics steps. Trials always start in phase 2.

pymunk is optional (``pip install acoustic-duet[physics]``); it is imported only when a
:class:`PhysicsSimulation` is built.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Optional, Sequence

import numpy as np

from .simulation import ANTICLOCKWISE, ENVIRONMENTS

#: Geometry and timing shared with the core's paper preset (cm, s).
ARENA_HALF_WIDTH = 25.0
ARENA_HALF_LENGTH = 60.0
DOOR_HALF_LENGTH = 24.0
DOOR_HALF_THICKNESS = 0.5
ROBOT_RADIUS = 5.8
WHEEL_SEPARATION = 9.0
MAX_WHEEL_SPEED = 6.5
CYCLE = 0.1
MAX_CYCLES = 900
TOUCH_DISTANCE = ROBOT_RADIUS + DOOR_HALF_THICKNESS + 0.1
SUCCESS_DISTANCE = 24.0
GRAVITY = 981.0  # cm / s^2


@dataclass(frozen=True)
class PhysicsParams:
    """Physical constants of the reference (cm, s, kg; forces in kg cm / s^2 = 0.01 N).

    The derived forces follow from these:

    - ``drive_force`` = ``floor_friction`` * ``robot_mass`` * g: the most a robot can push or
      resist being pushed with before its treels slip (traction-limited);
    - ``drive_torque`` = ``drive_force`` * wheel separation / 2: the most its two tracks can
      turn it with, or hold its heading against;
    - ``hinge_torque`` = ``hinge_lever`` * ``drive_force``: the hinge's Coulomb friction, i.e.
      the door needs the push of one robot at ``hinge_lever`` cm from the pivot to turn. Above
      the 24 cm half-length one robot can never open it; below 48 cm two robots can.
    """

    #: An s-bot weighs about 660 g.
    robot_mass: float = 0.66
    #: Treels (rubber tracks) on the arena floor.
    floor_friction: float = 0.5
    #: Robot-bar contact friction (plastic on plastic or wood).
    contact_friction: float = 0.4
    #: Robot-robot contact friction (plastic shells).
    robot_friction: float = 0.5
    #: Hinge friction torque in units of one robot's full push (cm of lever).
    hinge_lever: float = 26.0
    #: A light bar of wood, 48 x 1 x 6 cm.
    door_mass: float = 0.17
    #: Physics steps per 0.1 s cycle.
    substeps: int = 20
    #: Solver iterations per step.
    iterations: int = 20
    #: The door turns one way only: its closed-side limit follows it as it opens.
    ratchet: bool = True

    @property
    def drive_force(self) -> float:
        return self.floor_friction * self.robot_mass * GRAVITY

    @property
    def drive_torque(self) -> float:
        return self.drive_force * WHEEL_SEPARATION / 2.0

    @property
    def hinge_torque(self) -> float:
        return self.hinge_lever * self.drive_force

    def with_(self, **changes: Any) -> "PhysicsParams":
        return replace(self, **changes)


@dataclass
class PhysicsState:
    cycle: int
    door_angle: float
    poses: np.ndarray  # (2, 3): x, y, heading
    outcome: Optional[str]
    arms_touched: tuple[int, int]


def wheels_to_motion(left: float, right: float) -> tuple[float, float]:
    """Forward speed (cm/s) and turning rate (rad/s) of a differential drive."""
    left = max(-MAX_WHEEL_SPEED, min(MAX_WHEEL_SPEED, float(left)))
    right = max(-MAX_WHEEL_SPEED, min(MAX_WHEEL_SPEED, float(right)))
    return 0.5 * (left + right), (right - left) / WHEEL_SEPARATION


def nearest_along(angle: float, p: Sequence[float]) -> tuple[float, float]:
    """Position along the bar (clamped to its half-length) of the point of its axis nearest to
    ``p``, and the distance from ``p`` to that point."""
    c, s = math.cos(angle), math.sin(angle)
    along = max(-DOOR_HALF_LENGTH, min(DOOR_HALF_LENGTH, p[0] * c + p[1] * s))
    dx, dy = p[0] - along * c, p[1] - along * s
    return along, math.hypot(dx, dy)


def touching_arm(angle: float, p: Sequence[float]) -> int:
    """The arm a centre at ``p`` touches: 1 west, 2 east, 0 none (the core's bits)."""
    along, dist = nearest_along(angle, p)
    if dist > TOUCH_DISTANCE or along == 0.0:
        return 0
    return 2 if along > 0.0 else 1


def crashed(p: Sequence[float], tolerance: float = 1e-3) -> bool:
    """Whether a centre at ``p`` is within a radius of a wall (touching it), the core's rule;
    ``tolerance`` absorbs the contact solver's allowed overlap."""
    limit = ROBOT_RADIUS + tolerance
    return ARENA_HALF_WIDTH - abs(p[0]) <= limit or ARENA_HALF_LENGTH - abs(p[1]) <= limit


class PhysicsSimulation:
    """Two robots and the door in pymunk, advanced one 0.1 s cycle per :meth:`step`, always in
    phase 2. Mirrors the stepping part of :class:`acoustic_duet.Simulation`."""

    def __init__(self, environment: str = "E10", params: PhysicsParams | None = None):
        if environment not in ENVIRONMENTS:
            raise ValueError(f"environment {environment!r} is unknown; expected one of {', '.join(ENVIRONMENTS)}")
        try:
            import pymunk
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("the physics reference needs pymunk: pip install 'acoustic-duet[physics]'") from e
        self._pm = pymunk
        self.environment = environment
        self.params = p = params or PhysicsParams()
        self.sign = 1.0 if environment in ANTICLOCKWISE else -1.0
        self.h = CYCLE / p.substeps

        space = pymunk.Space()
        space.iterations = p.iterations
        space.collision_slop = 0.01
        space.gravity = (0.0, 0.0)
        self.space = space
        static = space.static_body

        # friction of a contact is the product of the two shapes' coefficients
        robot_shape_mu = math.sqrt(p.robot_friction)
        for a, b in (((-25, -60), (25, -60)), ((25, -60), (25, 60)), ((25, 60), (-25, 60)), ((-25, 60), (-25, -60))):
            wall = pymunk.Segment(static, a, b, 0.0)
            wall.friction = 1.0
            wall.elasticity = 0.0
            space.add(wall)

        length = 2 * DOOR_HALF_LENGTH
        thickness = 2 * DOOR_HALF_THICKNESS
        door_moment = p.door_mass * (length**2 + thickness**2) / 12.0
        self.door = pymunk.Body(p.door_mass, door_moment)
        self.door.position = (0.0, 0.0)
        bar = pymunk.Segment(self.door, (-DOOR_HALF_LENGTH, 0.0), (DOOR_HALF_LENGTH, 0.0), DOOR_HALF_THICKNESS)
        bar.friction = p.contact_friction / robot_shape_mu
        bar.elasticity = 0.0
        hinge = pymunk.PivotJoint(static, self.door, (0.0, 0.0))
        friction = pymunk.SimpleMotor(static, self.door, 0.0)
        friction.max_force = p.hinge_torque
        lo, hi = (0.0, math.pi / 2) if self.sign > 0 else (-math.pi / 2, 0.0)
        self.limit = pymunk.RotaryLimitJoint(static, self.door, lo, hi)
        space.add(self.door, bar, hinge, friction, self.limit)

        self.robots = []
        self.controls = []
        robot_moment = 0.5 * p.robot_mass * ROBOT_RADIUS**2
        for i in range(2):
            body = pymunk.Body(p.robot_mass, robot_moment)
            body.position = (0.0, (-40.0, 40.0)[i])
            disc = pymunk.Circle(body, ROBOT_RADIUS)
            disc.friction = robot_shape_mu
            disc.elasticity = 0.0
            control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            control.position = body.position
            drive = pymunk.PivotJoint(control, body, (0.0, 0.0), (0.0, 0.0))
            drive.max_bias = 0.0
            drive.max_force = p.drive_force
            steer = pymunk.GearJoint(control, body, 0.0, 1.0)
            steer.max_bias = 0.0
            steer.max_force = p.drive_torque
            space.add(body, disc, control, drive, steer)
            self.robots.append(body)
            self.controls.append(control)

        self.cycle = 0
        self.outcome: Optional[str] = None
        self.arms_touched = [0, 0]
        self.start_sides = [0, 1]
        self.door_angles: list[float] = [0.0]

    def place(self, robot: int, x: float, y: float, heading: float) -> None:
        """Puts ``robot`` at rest at (x, y) facing ``heading``, and records its starting side."""
        body = self.robots[robot]
        body.position = (float(x), float(y))
        body.angle = float(heading)
        body.velocity = (0.0, 0.0)
        body.angular_velocity = 0.0
        control = self.controls[robot]
        control.position = body.position
        control.angle = body.angle
        self.space.reindex_shapes_for_body(body)
        self.start_sides[robot] = 0 if y < 0 else 1

    def set_door_angle(self, angle: float) -> None:
        """Turns the door (at rest) to ``angle`` radians, within the allowed direction; the
        ratchet then holds it from closing again."""
        angle = float(angle)
        if not 0.0 <= self.sign * angle <= math.pi / 2:
            raise ValueError(f"door angle {angle!r} is outside the allowed 0..90 degrees of this environment")
        self.door.angle = angle
        self.door.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(self.door)
        if self.params.ratchet:
            if self.sign > 0:
                self.limit.min = angle
            else:
                self.limit.max = angle
        self.door_angles[-1] = angle

    @property
    def door_angle(self) -> float:
        return float(self.door.angle)

    def poses(self) -> np.ndarray:
        return np.array([[b.position.x, b.position.y, b.angle] for b in self.robots])

    @property
    def state(self) -> PhysicsState:
        return PhysicsState(self.cycle, self.door_angle, self.poses(), self.outcome, tuple(self.arms_touched))

    def step(self, wheels: Sequence[Sequence[float]]) -> Optional[str]:
        """One cycle with ``wheels`` = ((left, right), (left, right)) in cm/s; returns the
        outcome if the trial has just ended."""
        if self.outcome is not None:
            raise RuntimeError("the trial has ended")
        motion = [wheels_to_motion(*w) for w in wheels]
        for _ in range(self.params.substeps):
            for body, control, (v, w) in zip(self.robots, self.controls, motion):
                heading = body.angle
                control.velocity = (v * math.cos(heading), v * math.sin(heading))
                control.angular_velocity = w
            self.space.step(self.h)
        for body, control in zip(self.robots, self.controls):
            control.position = body.position
        angle = self.door_angle
        if self.params.ratchet:
            if self.sign > 0:
                self.limit.min = max(self.limit.min, angle)
            else:
                self.limit.max = min(self.limit.max, angle)
        self.cycle += 1
        self.door_angles.append(angle)
        self.outcome = self._judge(angle)
        return self.outcome

    def _judge(self, angle: float) -> Optional[str]:
        centres = [(b.position.x, b.position.y) for b in self.robots]
        if any(crashed(p) for p in centres):
            return "crash"
        both = False
        for i, p in enumerate(centres):
            self.arms_touched[i] |= touching_arm(angle, p)
            both |= self.arms_touched[i] == 3
        if both:
            return "trial_and_error"
        if all((0 if p[1] < 0 else 1) != self.start_sides[i] and math.hypot(*p) >= SUCCESS_DISTANCE
               for i, p in enumerate(centres)):
            return "success"
        if self.cycle >= MAX_CYCLES:
            return "timeout"
        return None


# --- the comparison grid, shared by experiments/door_physics.py and the tests -----------------

#: Distance of a starting centre from the closed bar's axis (cm).
START_OFF = 15.0
#: Where a centre is when its body touches the closed bar.
CONTACT_OFF = ROBOT_RADIUS + DOOR_HALF_THICKNESS
CLASSES = ("opens", "blocked", "trial_and_error", "crash", "timeout")
BLOCKED_DEG = 5.0


@dataclass(frozen=True)
class Cell:
    """One start of the grid: both robots driving straight (``kind`` "push") or homing on the
    pivot ("homing"). ``s`` are the contact points along the bar each robot aims at (cm from the
    pivot, lower robot first), ``tilt`` the heading's tilt from square to the bar (radians,
    positive towards the pivot), ``rotation`` "anticlockwise" or "clockwise". For homing, ``s``
    is the starting offset across the arena and ``start_off`` the distance from the bar."""

    kind: str
    rotation: str
    s: tuple[float, float]
    tilt: float = 0.0
    start_off: float = START_OFF

    @property
    def environment(self) -> str:
        return "E10" if self.rotation == "anticlockwise" else "E00"

    @property
    def label(self) -> str:
        if self.kind == "homing":
            return f"homing x={self.s[0]:g} d={self.start_off:g} {self.rotation}"
        return f"s={self.s[0]:g}/{self.s[1]:g} tilt={self.tilt:+.2f} {self.rotation}"

    def poses(self) -> list[tuple[float, float, float]]:
        """Start poses (x, y, heading) of robot 0 (lower side) and robot 1 (upper side).

        Anticlockwise: the lower robot takes the east arm and the upper robot the west arm;
        clockwise: the mirror image. A straight pusher starts ``start_off`` from the bar, placed
        so that its straight course first touches the bar at ``s``."""
        east = 1.0 if self.rotation == "anticlockwise" else -1.0
        out = []
        for i, (side, arm) in enumerate(((-1.0, east), (1.0, -east))):
            if self.kind == "homing":
                out.append((arm * self.s[i], side * self.start_off, -side * math.pi / 2))
                continue
            # heading square to the bar is +y for the lower robot, -y for the upper; tilting
            # towards the pivot turns it towards x = 0
            square = -side * math.pi / 2
            direction = square - self.tilt * arm * side
            run = self.start_off - CONTACT_OFF
            x0 = arm * (self.s[i] + run * math.tan(self.tilt))
            out.append((x0, side * self.start_off, direction))
        return out

    def valid(self) -> bool:
        """Whether both bodies start clear of the side walls."""
        return all(abs(x) < ARENA_HALF_WIDTH - ROBOT_RADIUS - 0.05 for x, _, _ in self.poses())


def homing_wheels(pose: Sequence[float], gain: float = 8.0) -> list[float]:
    """Wheel speeds steering a robot at (x, y, heading) straight at the pivot: full speed, the
    inner wheel slowed in proportion to the bearing error."""
    x, y, heading = pose
    bearing = math.atan2(-y, -x) - heading
    bearing = math.atan2(math.sin(bearing), math.cos(bearing))
    turn = gain * bearing
    left = MAX_WHEEL_SPEED - max(0.0, turn)
    right = MAX_WHEEL_SPEED + min(0.0, turn)
    return [max(-MAX_WHEEL_SPEED, left), max(-MAX_WHEEL_SPEED, right)]


@dataclass
class CellResult:
    outcome: str
    cls: str
    cycles: int
    max_door_deg: float
    door_deg: list[float] = field(repr=False)


def classify(outcome: str, max_door_deg: float) -> str:
    if outcome == "success":
        return "opens"
    if outcome == "timeout":
        return "blocked" if max_door_deg < BLOCKED_DEG else "timeout"
    return outcome


def _wheels_for(cell: Cell, poses: np.ndarray) -> list[list[float]]:
    if cell.kind == "homing":
        return [homing_wheels(poses[0]), homing_wheels(poses[1])]
    return [[MAX_WHEEL_SPEED, MAX_WHEEL_SPEED], [MAX_WHEEL_SPEED, MAX_WHEEL_SPEED]]


def _finish(outcome: str, cycles: int, door: list[float]) -> CellResult:
    deg = [math.degrees(abs(a)) for a in door]
    top = max(deg)
    return CellResult(outcome, classify(outcome, top), cycles, top, deg)


def run_physics(cell: Cell, params: PhysicsParams | None = None, still_cycles: int = 50) -> CellResult:
    """Runs ``cell`` on the physics reference. A run whose robots and door have stood still
    (moved less than 0.01 cm and 0.01 degrees) for ``still_cycles`` cycles is ended there as the
    timeout it would reach, its door held at its last angle."""
    sim = PhysicsSimulation(cell.environment, params)
    for i, (x, y, h) in enumerate(cell.poses()):
        sim.place(i, x, y, h)
    history: list[np.ndarray] = []
    while sim.outcome is None:
        poses = sim.poses()
        sim.step(_wheels_for(cell, poses))
        now = np.append(sim.poses()[:, :2].ravel(), math.degrees(sim.door_angle))
        history.append(now)
        if still_cycles and len(history) > still_cycles and sim.outcome is None:
            if np.max(np.abs(history[-1] - history[-1 - still_cycles])) < 0.01:
                door = sim.door_angles + [sim.door_angle] * (MAX_CYCLES - sim.cycle)
                return _finish("timeout", MAX_CYCLES, door)
    return _finish(sim.outcome, sim.cycle, sim.door_angles)


def run_kinematic(cell: Cell, min_lever_sum: float = 0.0, friction: float = 0.0, config: Any = None) -> CellResult:
    """Runs ``cell`` on the core's kinematic door with the given hinge threshold and contact
    friction, noise off. A run that reaches a fixed point (poses and door unchanged over a cycle,
    with wheel speeds that depend only on the poses) is ended there as the timeout it would be."""
    from .simulation import Simulation

    overrides = {"door": {"min_lever_sum": float(min_lever_sum), "friction": float(friction)}}
    if config is not None:
        overrides = config | overrides
    sim = Simulation(environment=cell.environment, seed=0, noise=False, start_phase=2, config=overrides)
    sim.place(0, 0.0, -45.0, 0.0)
    sim.place(1, 0.0, 45.0, 0.0)
    for i, (x, y, h) in enumerate(cell.poses()):
        sim.place(i, x, y, h)
    door = [0.0]
    state = sim.state
    while state.outcome is None:
        before = state.poses.copy()
        sim.step(_wheels_for(cell, before), [False, False])
        state = sim.state
        door.append(state.door_angle)
        if state.outcome is None and door[-1] == door[-2] and np.array_equal(state.poses, before):
            door += [door[-1]] * (MAX_CYCLES - state.cycle)
            return _finish("timeout", MAX_CYCLES, door)
    return _finish(state.outcome, state.cycle, door)


def straight(rotation: str, s0: float, s1: Optional[float] = None, tilt: float = 0.0) -> Cell:
    return Cell("push", rotation, (float(s0), float(s0 if s1 is None else s1)), float(tilt))


def grid(
    s_values: Sequence[float] = tuple(range(2, 21, 2)),
    tilts: Sequence[float] = (-0.3, -0.15, 0.0, 0.15, 0.3),
    asymmetric: Sequence[tuple[float, float]] = ((2, 18), (4, 18), (6, 16), (8, 16), (10, 18), (12, 16), (16, 8), (18, 10)),
    homing: Sequence[tuple[float, float]] = ((3, 15), (6, 15), (10, 15), (3, 30), (6, 30), (10, 30)),
    rotations: Sequence[str] = ("anticlockwise", "clockwise"),
) -> list[Cell]:
    """The comparison grid; cells whose robots would start against a side wall are left out."""
    cells: list[Cell] = []
    for rotation in rotations:
        for tilt in tilts:
            for s in s_values:
                cells.append(straight(rotation, s, tilt=tilt))
        for s0, s1 in asymmetric:
            cells.append(straight(rotation, s0, s1))
        for x, d in homing:
            cells.append(Cell("homing", rotation, (float(x), float(x)), 0.0, float(d)))
    return [c for c in cells if c.valid()]

