//! Scripted scenes for each way a trial can end, and the door's rule seen from outside.

mod common;

use std::f64::consts::FRAC_PI_2;

use common::{quiet, run_constant, scene, scene_with};
use duet_core::sim::{Environment, Phase, Pose};
use duet_core::task::Outcome;

const STILL: [f64; 2] = [0.0, 0.0];
const AHEAD: [f64; 2] = [5.0, 5.0];

/// Lower robot facing the east arm from below, upper robot facing the west arm from above:
/// the pair of pushes that turns the door anticlockwise.
fn anticlockwise_pushers() -> [Pose; 2] {
    [
        Pose::new(12.0, -8.3, FRAC_PI_2),
        Pose::new(-12.0, 8.3, -FRAC_PI_2),
    ]
}

#[test]
fn driving_into_a_wall_is_a_crash() {
    let mut seq = scene(
        Environment::E10,
        Phase::One,
        [Pose::new(10.0, -30.0, 0.0), Pose::new(0.0, 30.0, 0.0)],
    );
    let (outcome, cycles) = run_constant(&mut seq, [AHEAD, STILL]);
    assert_eq!(outcome, Outcome::Crash);
    // 9.2 cm to the wall at 0.5 cm per cycle
    assert_eq!(cycles, 19);
}

#[test]
fn touching_both_arms_in_phase_two_is_trial_and_error() {
    let mut seq = scene(
        Environment::E10,
        Phase::Two,
        [Pose::new(-3.0, -6.35, 0.0), Pose::new(0.0, 30.0, 0.0)],
    );
    let (outcome, cycles) = run_constant(&mut seq, [AHEAD, STILL]);
    assert_eq!(outcome, Outcome::TrialAndError);
    assert_eq!(cycles, 7, "crosses s = 0 after 3 cm");
}

#[test]
fn under_the_press_rule_brushing_along_both_arms_is_not_trial_and_error() {
    let mut config = quiet();
    config.trial.trial_and_error = "press".into();
    // the same robot as above, driving along the bar without pushing into it
    let mut seq = scene_with(
        &config,
        Environment::E10,
        Phase::Two,
        [Pose::new(-3.0, -6.35, 0.0), Pose::new(0.0, 30.0, 0.0)],
    );
    let (outcome, _) = run_constant(&mut seq, [AHEAD, STILL]);
    assert_eq!(outcome, Outcome::Crash, "it reaches the east wall instead");
    // pushing into the bar while crossing the pivot still is
    let mut seq = scene_with(
        &config,
        Environment::E10,
        Phase::Two,
        [Pose::new(-3.0, -6.35, 0.2), Pose::new(0.0, 30.0, 0.0)],
    );
    assert_eq!(
        run_constant(&mut seq, [AHEAD, STILL]).0,
        Outcome::TrialAndError
    );
}

#[test]
fn touching_both_arms_in_phase_one_counts_for_nothing() {
    let mut seq = scene(
        Environment::E10,
        Phase::One,
        [Pose::new(-3.0, -6.35, 0.0), Pose::new(0.0, 30.0, 0.0)],
    );
    for _ in 0..20 {
        assert_eq!(seq.step(&[AHEAD, STILL], [false; 2], [false; 2]), None);
    }
}

#[test]
fn standing_still_times_out_at_the_last_cycle() {
    let mut seq = scene(
        Environment::E00,
        Phase::One,
        [Pose::new(0.0, -20.0, 0.0), Pose::new(0.0, 20.0, 0.0)],
    );
    assert_eq!(
        run_constant(&mut seq, [STILL, STILL]),
        (Outcome::Timeout, 900)
    );
}

#[test]
fn phase_two_starts_after_six_seconds_on_both_zones() {
    let mut seq = scene(
        Environment::E11,
        Phase::One,
        [Pose::new(0.0, -50.0, 0.0), Pose::new(3.0, 50.0, 0.0)],
    );
    for _ in 0..59 {
        seq.step(&[STILL, STILL], [false; 2], [false; 2]);
    }
    assert_eq!(seq.phase(), Phase::One);
    assert_eq!(seq.zone_done(), [false, false]);
    seq.step(&[STILL, STILL], [false; 2], [false; 2]);
    assert_eq!(seq.zone_done(), [true, true]);
    assert_eq!(seq.phase(), Phase::Two);
    assert_eq!(seq.trial().phase_two_start, Some(60));
}

#[test]
fn a_break_in_the_stay_restarts_the_zone_clock() {
    let mut seq = scene(
        Environment::E11,
        Phase::One,
        [Pose::new(0.0, -45.4, -FRAC_PI_2), Pose::new(0.0, 50.0, 0.0)],
    );
    for _ in 0..30 {
        seq.step(&[STILL, STILL], [false; 2], [false; 2]);
    }
    // back out of the zone (radius 15 around y = -60) for two cycles, then return
    for _ in 0..2 {
        seq.step(&[[-5.0, -5.0], STILL], [false; 2], [false; 2]);
    }
    assert_eq!(seq.trial().zone_stay[0], 0);
    for _ in 0..2 {
        seq.step(&[AHEAD, STILL], [false; 2], [false; 2]);
    }
    assert!(seq.trial().zone_stay[0] > 0);
    for _ in 34..60 {
        seq.step(&[STILL, STILL], [false; 2], [false; 2]);
    }
    assert!(
        !seq.zone_done()[0] && seq.zone_done()[1],
        "{:?}",
        seq.trial().zone_stay
    );
    assert_eq!(seq.phase(), Phase::One);
}

#[test]
fn two_robots_pushing_the_allowed_way_open_the_door_and_cross() {
    let mut seq = scene(Environment::E10, Phase::Two, anticlockwise_pushers());
    let mut widest: f64 = 0.0;
    let outcome = loop {
        let o = seq.step(&[AHEAD, AHEAD], [false; 2], [false; 2]);
        widest = widest.max(seq.door_angle());
        if let Some(o) = o {
            break o;
        }
    };
    assert_eq!(outcome, Outcome::Success);
    assert!(
        widest > 50f64.to_radians(),
        "opened to {} degrees",
        widest.to_degrees()
    );
    let [a, b] = seq.poses().map(|p| p.position);
    assert!(a.y > 0.0 && b.y < 0.0, "swapped sides: {a:?} {b:?}");
}

#[test]
fn the_mirror_pair_opens_it_clockwise() {
    let poses = [
        Pose::new(-12.0, -8.3, FRAC_PI_2),
        Pose::new(12.0, 8.3, -FRAC_PI_2),
    ];
    let mut seq = scene(Environment::E11, Phase::Two, poses);
    let (outcome, _) = run_constant(&mut seq, [AHEAD, AHEAD]);
    assert_eq!(outcome, Outcome::Success);
    assert!(seq.door_angle() < -50f64.to_radians());
}

#[test]
fn pushing_the_wrong_way_leaves_it_shut() {
    for env in [Environment::E00, Environment::E11] {
        let mut seq = scene(env, Phase::Two, anticlockwise_pushers());
        assert_eq!(
            run_constant(&mut seq, [AHEAD, AHEAD]),
            (Outcome::Timeout, 900)
        );
        assert_eq!(seq.door_angle(), 0.0);
    }
}

#[test]
fn one_robot_alone_never_turns_it() {
    for (pusher, idle) in [(0usize, 1usize), (1, 0)] {
        let mut seq = scene(Environment::E10, Phase::Two, anticlockwise_pushers());
        let mut wheels = [STILL; 2];
        wheels[pusher] = [6.5, 6.5];
        wheels[idle] = STILL;
        assert_eq!(run_constant(&mut seq, wheels), (Outcome::Timeout, 900));
        assert_eq!(seq.door_angle(), 0.0);
    }
}

#[test]
fn the_door_is_locked_in_phase_one() {
    let mut seq = scene(Environment::E10, Phase::One, anticlockwise_pushers());
    for _ in 0..100 {
        seq.step(&[AHEAD, AHEAD], [false; 2], [false; 2]);
    }
    assert_eq!(seq.door_angle(), 0.0);
}

#[test]
fn after_a_success_robots_stay_and_after_a_failure_they_are_replaced() {
    let mut seq = scene(Environment::E10, Phase::Two, anticlockwise_pushers());
    assert_eq!(run_constant(&mut seq, [AHEAD, AHEAD]).0, Outcome::Success);
    let ended = seq.poses();
    seq.next_trial(Environment::E00);
    assert_eq!(seq.poses(), ended);
    assert_eq!(seq.door_angle(), 0.0, "the door is closed again");
    assert_eq!(
        seq.trial().start_sides,
        [duet_core::sim::Side::Upper, duet_core::sim::Side::Lower]
    );
    // stand still: a timeout, after which the robots are placed anew near L3
    assert_eq!(run_constant(&mut seq, [STILL, STILL]).0, Outcome::Timeout);
    seq.next_trial(Environment::E01);
    let [a, b] = seq.poses().map(|p| p.position);
    assert_ne!(seq.poses(), ended);
    for p in [a, b] {
        assert!(
            p.x.abs() <= 15.0 && (12.0..=20.0).contains(&p.y.abs()),
            "{p:?}"
        );
    }
    assert!(a.y.signum() != b.y.signum(), "one robot per side");
}
