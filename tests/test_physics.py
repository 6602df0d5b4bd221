"""The rigid-body door reference (acoustic_duet.physics) and what it says about the kinematic door."""

import math

import pytest

import acoustic_duet as ad

pytest.importorskip("pymunk")

from acoustic_duet.physics import (  # noqa: E402
    CONTACT_OFF,
    PhysicsParams,
    PhysicsSimulation,
    run_kinematic,
    run_physics,
    straight,
)

#: The door.min_lever_sum and door.friction that best match the physics (docs/model/door_physics.md).
LEVER_SUM = 25.0
FRICTION = 0.5
AHEAD = [[6.5, 6.5], [6.5, 6.5]]


def test_the_reference_uses_the_paper_preset_geometry():
    from acoustic_duet import physics as ph

    c = ad.Config().to_dict()
    assert (ph.ARENA_HALF_WIDTH * 2, ph.ARENA_HALF_LENGTH * 2) == (c["arena"]["width"], c["arena"]["length"])
    assert (ph.DOOR_HALF_LENGTH, ph.DOOR_HALF_THICKNESS) == (c["door"]["half_length"], c["door"]["half_thickness"])
    assert ph.TOUCH_DISTANCE == c["robot"]["radius"] + c["door"]["half_thickness"] + c["door"]["touch_margin"]
    assert (ph.ROBOT_RADIUS, ph.WHEEL_SEPARATION, ph.MAX_WHEEL_SPEED) == (
        c["robot"]["radius"], c["robot"]["wheel_separation"], c["robot"]["max_wheel_speed"])
    assert (ph.CYCLE, ph.MAX_CYCLES, ph.SUCCESS_DISTANCE) == (
        c["trial"]["dt"], c["trial"]["max_cycles"], c["trial"]["success_distance"])
    p = PhysicsParams()
    assert 24.0 * p.drive_force < p.hinge_torque < 2 * 19.2 * p.drive_force, \
        "one push at the tip falls short; two at 19.2 cm, as far out as a body reaches on the shut door, beat it"


def lone_pusher(door_angle=0.0, params=None, environment="E10"):
    """Robot 0 against the lower face of the bar at its far end, pushing square to it; robot 1
    parked out of the way in the upper end."""
    sim = PhysicsSimulation(environment, params)
    sim.set_door_angle(door_angle)
    sim.place(1, 0.0, 45.0, 0.0)
    return sim


def test_one_robot_alone_never_opens_the_physical_door_even_at_the_tip():
    # closed: the farthest a body reaches from the pivot is 19.2 cm (the side wall)
    sim = lone_pusher()
    sim.place(0, 19.1, -CONTACT_OFF - 1.0, math.pi / 2)
    for _ in range(20):
        sim.step([[6.5, 6.5], [0.0, 0.0]])
    bumped = sim.door_angle  # the impact at 6.5 cm/s turns it a fraction of a degree
    assert 0.0 <= bumped < math.radians(0.5)
    for _ in range(80):
        sim.step([[6.5, 6.5], [0.0, 0.0]])
    assert sim.outcome is None and abs(sim.door_angle - bumped) < 1e-6, "a steady push does not move it"
    # opened to 60 degrees by two robots and left to one, which pushes right at the tip (24 cm)
    angle = math.radians(60)
    sim = lone_pusher(angle)
    normal = angle + math.pi / 2  # the lower face's outward normal points at angle - pi/2
    tip = (24.0 * math.cos(angle), 24.0 * math.sin(angle))
    x, y = tip[0] - (CONTACT_OFF + 0.5) * math.cos(normal), tip[1] - (CONTACT_OFF + 0.5) * math.sin(normal)
    sim.place(0, x, y, normal)
    for _ in range(20):
        sim.step([[6.5, 6.5], [0.0, 0.0]])
    bumped = sim.door_angle  # the impact turns it by about a degree, then the hinge holds
    assert angle <= bumped < angle + math.radians(2.0), math.degrees(bumped)
    for _ in range(80):
        sim.step([[6.5, 6.5], [0.0, 0.0]])
    assert sim.outcome is None and abs(sim.door_angle - bumped) < 1e-6
    # the hinge is what holds it: a weaker one, below one tip push, gives way to the same robot
    sim = lone_pusher(angle, PhysicsParams(hinge_lever=20.0))
    sim.place(0, x, y, normal)
    for _ in range(30):
        sim.step([[6.5, 6.5], [0.0, 0.0]])
    assert sim.door_angle > angle + math.radians(5)


def test_two_square_pushes_far_out_open_the_door_and_the_robots_cross_but_not_at_mid_arm():
    for rotation, sign in (("anticlockwise", 1.0), ("clockwise", -1.0)):
        cell = straight(rotation, 18)
        sim = PhysicsSimulation(cell.environment)
        for i, pose in enumerate(cell.poses()):
            sim.place(i, *pose)
        while sim.outcome is None:
            sim.step(AHEAD)
        assert sim.outcome == "success", rotation
        assert sim.cycle < 100 and sign * sim.door_angle > math.radians(45)
        (x0, y0, _), (x1, y1, _) = sim.poses()
        assert y0 > 0 > y1, "each robot ends on the other side"
    # at 12 cm each the two levers add up to 24 cm, short of the 26 cm hinge: blocked
    result = run_physics(straight("anticlockwise", 12))
    assert result.cls == "blocked" and result.max_door_deg < 2.0


def test_a_push_in_the_disallowed_direction_does_not_move_the_physical_door():
    # the clockwise pair in an anticlockwise environment, far out where an allowed push opens it
    cell = straight("clockwise", 18)
    sim = PhysicsSimulation("E10")
    for i, pose in enumerate(cell.poses()):
        sim.place(i, *pose)
    for _ in range(100):
        sim.step(AHEAD)
    assert sim.outcome is None and sim.door_angle > -1e-3 and sim.door_angle < math.radians(0.5)


def test_the_physical_contact_friction_cone_holds_or_lets_slide_a_tilted_lone_push():
    def lone(tilt):
        sim = lone_pusher()
        sim.place(0, 6.0, -CONTACT_OFF - 0.2, math.pi / 2 + tilt)  # tilted towards the pivot
        for _ in range(60):
            if sim.step([[6.5, 6.5], [0.0, 0.0]]):
                break
        return sim

    held = lone(0.3)  # tan 0.3 = 0.31 < 0.4: within the friction cone
    assert held.outcome is None and abs(held.poses()[0][0] - 6.0) < 0.3
    slid = lone(0.6)  # tan 0.6 = 0.68 > 0.4: slides to the pivot and onto the other arm
    assert slid.outcome == "trial_and_error"


def test_kinematic_hinge_threshold_blocks_pushes_near_the_pivot_and_lets_far_ones_open():
    for s in (4, 8, 12):
        r = run_kinematic(straight("anticlockwise", s), LEVER_SUM, FRICTION)
        assert r.cls == "blocked" and r.max_door_deg == 0.0, (s, r.cls)
        # the paper preset opens it from anywhere on the arm
        assert run_kinematic(straight("anticlockwise", s)).cls == "opens"
    for s in (16, 18):
        for rotation in ("anticlockwise", "clockwise"):
            assert run_kinematic(straight(rotation, s), LEVER_SUM, FRICTION).cls == "opens", (s, rotation)
    # as on the physical door, two levers just at the threshold stall part-way as the door turns
    r = run_kinematic(straight("anticlockwise", 14), LEVER_SUM, FRICTION)
    assert r.cls == "timeout" and 5.0 < r.max_door_deg < 30.0
    assert run_physics(straight("anticlockwise", 14)).cls == "timeout"


def kinematic_lone_pusher(friction, tilt):
    """Robot 0 alone against the closed bar 4 cm from the pivot, tilted towards it."""
    sim = ad.Simulation(environment="E10", seed=0, noise=False, start_phase=2,
                        config={"door": {"min_lever_sum": LEVER_SUM, "friction": friction}})
    sim.place(1, 0.0, 45.0, 0.0)
    sim.place(0, 4.0, -CONTACT_OFF - 0.2, math.pi / 2 + tilt)
    xs = []
    for _ in range(100):
        sim.step([[6.5, 6.5], [0.0, 0.0]], [False, False])
        xs.append(sim.state.poses[0][0])
        if sim.state.outcome is not None:
            break
    return sim.state, xs


def test_kinematic_friction_stops_a_tilted_push_sliding_to_the_pivot():
    # a lone robot on the shut door: without friction it slides along the bar past the pivot
    assert kinematic_lone_pusher(0.0, 0.3)[0].outcome == "trial_and_error"
    held, xs = kinematic_lone_pusher(FRICTION, 0.3)
    assert held.outcome is None and len(xs) == 100
    assert xs[10] == xs[-1] and abs(xs[-1] - 4.0) < 0.3, "held where it met the bar"
    # beyond the cone (tan 0.6 = 0.68 > 0.5) it still slides, as a physical robot does
    assert kinematic_lone_pusher(FRICTION, 0.6)[0].outcome == "trial_and_error"
    # two robots tilted like that, 4 cm out: the paper preset lets them slide onto the other arm,
    # the chosen rule holds them against a door too strong for them, as the physics does
    tilted = straight("anticlockwise", 4, tilt=0.3)
    assert run_kinematic(tilted).cls == "trial_and_error"
    assert run_kinematic(tilted, LEVER_SUM, FRICTION).cls == "blocked"
    assert run_physics(tilted).cls == "blocked"
