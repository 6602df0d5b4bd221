//! The world in hand-set scenes (MODEL 2-3): each sensor, sliding along the door, bodies that
//! never overlap, wall contact, the door's turn, and the kinematics, on the engine's stepper.

mod common;

use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2};

use common::{quiet, scene, scene_with};
use duet_core::engine::Single;
use duet_core::rng::StreamKey;
use duet_core::sim::sensors::{AL1, AL2, FS, IR1, IR3, IR5, SI};
use duet_core::sim::{Environment, Phase, Pose};
use duet_core::task::Outcome;
use duet_core::Config;

const STILL: [[f64; 2]; 2] = [[0.0; 2]; 2];

fn step(s: &mut Single, wheels: [[f64; 2]; 2], speakers: [bool; 2]) -> Option<Outcome> {
    s.step(&wheels, speakers, [false; 2])
}

#[test]
fn ir_reads_the_door_ahead_and_the_wall_beside() {
    // facing the door from 3 cm off its surface; the east wall 4 cm from the body on the right
    let mut s = scene(
        Environment::E10,
        Phase::One,
        [
            Pose::new(25.0 - 5.8 - 4.0 - 0.001, -(5.8 + 0.5 + 3.0), FRAC_PI_2),
            Pose::new(0.0, 40.0, 0.0),
        ],
    );
    let r = s.sense()[0];
    assert!((r[IR3] - 0.7).abs() < 1e-9, "{r:?}");
    assert!((r[IR5] - 0.6).abs() < 1e-3, "{r:?}");
    assert_eq!(r[IR1], 0.0);
}

#[test]
fn ir_sees_the_other_robot() {
    let mut s = scene(
        Environment::E10,
        Phase::One,
        [Pose::new(-5.0, 20.0, 0.0), Pose::new(8.6, 20.0, 0.0)],
    );
    let r = s.sense()[0];
    assert!((r[IR3] - 0.8).abs() < 1e-9, "{r:?}");
}

#[test]
fn ambient_light_follows_distance_and_bearing() {
    // 30 cm below L2 facing it: each sensor at 45 degrees reads (1 - 30/130) cos 45
    let expected = (1.0 - 30.0 / 130.0) * FRAC_1_SQRT_2;
    let poses = |heading| [Pose::new(0.0, -40.0, 0.0), Pose::new(0.0, 30.0, heading)];
    let r = scene(Environment::E10, Phase::One, poses(FRAC_PI_2)).sense()[1];
    assert!(
        (r[AL1] - expected).abs() < 1e-9 && (r[AL2] - expected).abs() < 1e-9,
        "{r:?}"
    );
    // facing away, nothing
    let r = scene(Environment::E10, Phase::One, poses(-FRAC_PI_2)).sense()[1];
    assert_eq!((r[AL1], r[AL2]), (0.0, 0.0));
}

#[test]
fn l3_is_dark_in_phase_one_and_lit_in_phase_two() {
    let poses = [
        Pose::new(0.0, -30.0, FRAC_PI_2),
        Pose::new(0.0, 30.0, -FRAC_PI_2),
    ];
    let r = scene(Environment::E10, Phase::One, poses).sense()[0];
    assert_eq!((r[AL1], r[AL2]), (0.0, 0.0), "L1 is behind, L3 off");
    let r = scene(Environment::E10, Phase::Two, poses).sense()[0];
    let expected = (1.0 - 30.0 / 130.0) * FRAC_1_SQRT_2;
    assert!((r[AL1] - expected).abs() < 1e-9);
}

#[test]
fn floor_and_sound_sensors() {
    let mut s = scene(
        Environment::E10,
        Phase::One,
        [Pose::new(0.0, -50.0, 0.0), Pose::new(0.0, 50.0, 0.0)],
    );
    let [a, b] = s.sense();
    assert_eq!((a[FS], b[FS]), (1.0, 0.5));
    assert_eq!((a[SI], b[SI]), (0.0, 0.0));
    step(&mut s, STILL, [false, true]);
    let [a, b] = s.sense();
    assert_eq!(
        (a[SI], b[SI]),
        (1.0, 1.0),
        "heard by both, the speaker's own included"
    );
    step(&mut s, STILL, [false, false]);
    assert_eq!(s.sense()[0][SI], 0.0);
}

#[test]
fn the_floor_is_painted_only_near_the_side_lights() {
    let floor = |env: Environment, x: f64, y: f64| {
        let other = Pose::new(0.0, if y < 0.0 { 30.0 } else { -30.0 }, 0.0);
        scene(env, Phase::One, [Pose::new(x, y, 0.0), other]).sense()[0][FS]
    };
    assert_eq!(floor(Environment::E10, 0.0, -50.0), 1.0);
    assert_eq!(floor(Environment::E10, 5.0, 50.0), 0.5);
    assert_eq!(floor(Environment::E10, 0.0, -44.0), 0.0);
    assert_eq!(floor(Environment::E10, 0.0, 20.0), 0.0);
    assert_eq!(floor(Environment::E11, 10.0, 50.0), 1.0);
    assert_eq!(floor(Environment::E00, -10.0, -50.0), 0.5);
}

#[test]
fn side_lights_are_seen_only_from_their_side() {
    // below the door facing L2, 70 cm away and within range: dark, as L1 is behind
    let poses = [Pose::new(0.0, -10.0, FRAC_PI_2), Pose::new(15.0, 30.0, 0.0)];
    let r = scene(Environment::E10, Phase::One, poses).sense()[0];
    assert_eq!((r[AL1], r[AL2]), (0.0, 0.0));
    // facing L1 instead: lit
    let poses = [
        Pose::new(0.0, -10.0, -FRAC_PI_2),
        Pose::new(15.0, 30.0, 0.0),
    ];
    let r = scene(Environment::E10, Phase::One, poses).sense()[0];
    assert!(r[AL1] > 0.0 && r[AL2] > 0.0, "{r:?}");
}

#[test]
fn without_its_own_voice_a_robot_hears_only_its_partner() {
    let mut c = quiet();
    c.sensors.hear_own_voice = false;
    let poses = [Pose::new(0.0, -50.0, 0.0), Pose::new(0.0, 50.0, 0.0)];
    let mut s = scene_with(&c, Environment::E10, Phase::One, poses);
    step(&mut s, STILL, [false, true]);
    let [a, b] = s.sense();
    assert_eq!((a[SI], b[SI]), (1.0, 0.0));
}

#[test]
fn additive_noise_reaches_zero_readings_and_multiplicative_does_not() {
    let mut c = Config::default();
    // far from every wall, the door and the other robot: every IR ray reads 0
    let poses = [Pose::new(0.0, -35.0, 0.0), Pose::new(0.0, 35.0, 0.0)];
    let mut s = scene_with(&c, Environment::E10, Phase::One, poses);
    for _ in 0..50 {
        let r = s.sense()[0];
        assert!(r[IR1..=IR5].iter().all(|&x| x == 0.0), "{r:?}");
    }
    c.noise.form = "additive".into();
    let mut s = scene_with(&c, Environment::E10, Phase::One, poses);
    let mut lit = 0;
    for _ in 0..50 {
        let r = s.sense()[0];
        assert!(
            r[IR1..=IR5].iter().all(|&x| (0.0..=0.1).contains(&x)),
            "{r:?}"
        );
        lit += r[IR1..=IR5].iter().filter(|&&x| x > 0.0).count();
    }
    assert!(
        lit > 50,
        "about half the rays read a little noise: {lit} of 250"
    );
}

#[test]
fn robots_slide_along_the_locked_door() {
    let mut s = scene(
        Environment::E10,
        Phase::One,
        [
            Pose::new(5.0, -6.5, FRAC_PI_2 + 0.3),
            Pose::new(0.0, 40.0, 0.0),
        ],
    );
    for _ in 0..20 {
        step(&mut s, [[6.5, 6.5], [0.0, 0.0]], [false; 2]);
    }
    let p = s.poses()[0].position;
    assert!((p.y + 6.3).abs() < 1e-9 && p.x < 5.0 - 1.0, "{p:?}");
    assert_eq!(s.door_angle(), 0.0);
}

#[test]
fn robots_never_overlap() {
    let mut s = scene(
        Environment::E10,
        Phase::One,
        [
            Pose::new(0.0, 20.0, 0.0),
            Pose::new(12.0, 20.0, std::f64::consts::PI),
        ],
    );
    for _ in 0..30 {
        step(&mut s, [[6.5, 6.5], [6.5, 6.5]], [false; 2]);
        let [a, b] = s.poses().map(|p| p.position);
        assert!((a - b).norm() >= 11.6 - 1e-9);
    }
}

#[test]
fn wall_contact_is_a_crash() {
    let mut s = scene(
        Environment::E10,
        Phase::One,
        [Pose::new(18.9, -20.0, 0.0), Pose::new(0.0, 30.0, 0.0)],
    );
    assert_eq!(
        step(&mut s, [[6.5, 6.5], [0.0, 0.0]], [false; 2]),
        Some(Outcome::Crash)
    );
}

#[test]
fn placement_problems_name_what_is_wrong() {
    let mut s = scene(
        Environment::E10,
        Phase::One,
        [Pose::new(0.0, -20.0, 0.0), Pose::new(0.0, 20.0, 0.0)],
    );
    let problem = |s: &mut Single, x: f64, y: f64| {
        s.place(0, Pose::new(x, y, 0.0))
            .err()
            .map(|e| e.to_string())
    };
    assert!(problem(&mut s, 30.0, -20.0)
        .unwrap()
        .contains("inside the arena"));
    assert!(problem(&mut s, 3.0, -2.0).unwrap().contains("door"));
    assert!(problem(&mut s, 3.0, 18.0).unwrap().contains("robot 1"));
    assert!(problem(&mut s, 3.0, -18.0).is_none());
    assert!(s.place(2, Pose::new(3.0, -18.0, 0.0)).is_err());
    let nan = s
        .place(0, Pose::new(f64::NAN, -18.0, 0.0))
        .unwrap_err()
        .to_string();
    assert!(nan.contains("finite"), "{nan}");
}

/// One cycle of `pushes` (wheel speeds giving 0.5 cm straight ahead) from robots square on
/// the bar at `x`: the door's angle after it.
fn one_push(env: Environment, x: [f64; 2], config: &Config) -> f64 {
    let poses = [
        Pose::new(x[0], -6.3, FRAC_PI_2),
        Pose::new(x[1], 6.3, -FRAC_PI_2),
    ];
    let mut s = scene_with(config, env, Phase::Two, poses);
    step(&mut s, [[5.0, 5.0], [5.0, 5.0]], [false; 2]);
    s.door_angle()
}

#[test]
fn both_pushing_the_allowed_way_turn_it_as_far_as_the_slower_contact() {
    // lower robot on the east arm pushing up, upper robot on the west arm pushing down
    let angle = one_push(Environment::E10, [12.0, -10.0], &quiet());
    assert!((angle - 0.5 / 12.0).abs() < 1e-12, "{angle}");
    // the same pushes in a clockwise environment leave it shut
    assert_eq!(one_push(Environment::E11, [12.0, -10.0], &quiet()), 0.0);
    // the mirror pair turns it clockwise
    assert!(one_push(Environment::E00, [-12.0, 10.0], &quiet()) < 0.0);
}

#[test]
fn a_hinge_threshold_holds_pushes_too_close_to_the_pivot() {
    let mut held = quiet();
    held.door.min_lever_sum = 20.0;
    assert_eq!(
        one_push(Environment::E10, [8.0, -8.0], &held),
        0.0,
        "8 + 8 cm is below the 20 cm threshold"
    );
    let angle = one_push(Environment::E10, [12.0, -9.0], &held);
    assert!((angle - 0.5 / 12.0).abs() < 1e-12, "{angle}");
    assert!(one_push(Environment::E10, [8.0, -8.0], &quiet()) > 0.0);
}

#[test]
fn friction_holds_a_press_within_its_cone() {
    // pressing into the bar at 0.3 rad from square: without friction the robot slides along it
    let mut gripped = quiet();
    gripped.door.friction = 1.0;
    let slid = |config: &Config| {
        let poses = [
            Pose::new(10.0, -6.3, FRAC_PI_2 + 0.3),
            Pose::new(0.0, 40.0, 0.0),
        ];
        let mut s = scene_with(config, Environment::E10, Phase::One, poses);
        step(&mut s, [[5.0, 5.0], [0.0, 0.0]], [false; 2]);
        10.0 - s.poses()[0].position.x
    };
    let free = slid(&quiet());
    assert!((free - 0.5 * 0.3f64.sin()).abs() < 1e-9, "{free}");
    assert_eq!(slid(&gripped), 0.0, "within mu * n, no slide at all");
}

#[test]
fn equal_wheels_drive_straight_and_opposite_wheels_turn_in_place() {
    let start = [Pose::new(0.0, -30.0, FRAC_PI_2), Pose::new(0.0, 30.0, 0.0)];
    let mut s = scene(Environment::E10, Phase::One, start);
    step(&mut s, [[5.0, 5.0], [-4.5, 4.5]], [false; 2]);
    let [a, b] = s.poses();
    assert!(a.position.x.abs() < 1e-12 && (a.position.y + 29.5).abs() < 1e-12);
    assert_eq!(a.heading(), FRAC_PI_2);
    assert_eq!(b.position, start[1].position);
    assert!(
        (b.heading() - 0.1).abs() < 1e-12,
        "right faster: anticlockwise"
    );
    // one wheel: half speed, turning
    let mut s = scene(
        Environment::E10,
        Phase::One,
        [Pose::new(0.0, -30.0, 0.0), start[1]],
    );
    step(&mut s, [[6.0, 0.0], [0.0, 0.0]], [false; 2]);
    let a = s.poses()[0];
    assert!((a.position.x - 0.3).abs() < 1e-12 && (a.heading() + 6.0 / 9.0 * 0.1).abs() < 1e-12);
}

#[test]
fn a_new_trial_keeps_the_speakers_and_a_phase_two_start_has_both_zones_done() {
    let mut s = Single::new(
        &quiet(),
        StreamKey::new(3, 0, 0, 0),
        Environment::E01,
        Phase::Two,
    );
    assert_eq!(s.zone_done(), [true, true]);
    assert_eq!(s.trial().phase_two_start, Some(0));
    step(&mut s, STILL, [true, false]);
    s.next_trial(Environment::E00);
    assert_eq!(s.speakers(), [true, false]);
    assert_eq!(s.sense().map(|r| r[SI]), [1.0, 1.0]);
}
