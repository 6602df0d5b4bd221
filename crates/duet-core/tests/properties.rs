//! Invariants of the world under arbitrary commands (proptest), on the engine's stepper.

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use duet_core::engine::Single;
use duet_core::geometry::Vec2;
use duet_core::rng::StreamKey;
use duet_core::sim::{Environment, Phase, Pose};
use duet_core::Config;
use proptest::prelude::*;
use proptest::strategy::ValueTree;

fn environment() -> impl Strategy<Value = Environment> {
    prop_oneof![
        Just(Environment::E10),
        Just(Environment::E01),
        Just(Environment::E00),
        Just(Environment::E11)
    ]
}

/// Blocks of constant wheel commands: (cycles, [[l0, r0], [l1, r1]]).
fn commands() -> impl Strategy<Value = Vec<(u8, [[f64; 2]; 2])>> {
    let speed = -8.0..8.0f64;
    prop::collection::vec(
        (
            1u8..40,
            [[speed.clone(), speed.clone()], [speed.clone(), speed]],
        ),
        1..12,
    )
}

/// Anywhere valid near the door, one robot per side.
fn poses() -> impl Strategy<Value = [Pose; 2]> {
    (
        (-18.0..18.0f64, 6.5..40.0f64, -PI..PI),
        (-18.0..18.0f64, 6.5..40.0f64, -PI..PI),
    )
        .prop_map(|((x0, y0, h0), (x1, y1, h1))| [Pose::new(x0, -y0, h0), Pose::new(x1, y1, h1)])
}

/// Facing the bar from close by on either side, heading within 0.6 rad of square, inside the
/// arena.
fn pushers() -> impl Strategy<Value = [Pose; 2]> {
    (
        (-19.0..19.0f64, 6.3..7.5f64, -0.6..0.6f64),
        (-19.0..19.0f64, 6.3..7.5f64, -0.6..0.6f64),
    )
        .prop_map(|((x0, y0, h0), (x1, y1, h1))| {
            [
                Pose::new(x0, -y0, FRAC_PI_2 + h0),
                Pose::new(x1, y1, -FRAC_PI_2 + h1),
            ]
        })
}

fn world(env: Environment, phase: Phase, poses: [Pose; 2], noisy: bool, seed: u64) -> Single {
    let mut c = Config::default();
    c.noise.enabled = noisy;
    let mut s = Single::new(&c, StreamKey::new(seed, 0, 0, 0), env, phase);
    s.place_pair(poses).unwrap();
    s
}

/// Distance from `p` to the bar at `angle`, and where along it the nearest point lies.
fn to_bar(p: Vec2, angle: f64) -> (f64, f64) {
    let axis = Vec2::from_angle(angle);
    let s = p.dot(axis).clamp(-24.0, 24.0);
    ((p - axis * s).norm(), s)
}

fn check_invariants(s: &Single) -> Result<(), TestCaseError> {
    let [a, b] = s.poses().map(|p| p.position);
    for p in [a, b] {
        prop_assert!(
            p.x.abs() <= 25.0 - 5.8 + 1e-9 && p.y.abs() <= 60.0 - 5.8 + 1e-9,
            "left the arena: {p:?}"
        );
        let (d, _) = to_bar(p, s.door_angle());
        prop_assert!(d >= 6.3 - 1e-6, "inside the door: {p:?} at {d}");
    }
    prop_assert!((a - b).norm() >= 11.6 - 1e-6, "overlap: {a:?} {b:?}");
    let sign = s.environment().rotation().sign();
    let max = 90f64.to_radians();
    prop_assert!(sign * s.door_angle() >= 0.0 && sign * s.door_angle() <= max + 1e-12);
    Ok(())
}

fn run(mut s: Single, commands: &[(u8, [[f64; 2]; 2])]) -> Result<u32, TestCaseError> {
    let touch = Config::default().robot.radius
        + Config::default().door.half_thickness
        + Config::default().door.touch_margin;
    let mut turned = 0;
    for (cycles, wheels) in commands {
        for _ in 0..*cycles {
            let before = s.clone();
            s.step(wheels, [false; 2], [false; 2]);
            check_invariants(&s)?;
            if s.door_angle() != before.door_angle() {
                turned += 1;
                let sign = s.environment().rotation().sign();
                prop_assert!(before.phase() == Phase::Two, "turned in phase 1");
                prop_assert!(
                    (s.door_angle() - before.door_angle()) * sign > 0.0,
                    "turned the wrong way"
                );
                for p in before.poses() {
                    let (d, along) = to_bar(p.position, before.door_angle());
                    prop_assert!(
                        d <= touch && along != 0.0,
                        "turned while a robot was not on the bar: {p:?}"
                    );
                }
            }
        }
    }
    Ok(turned)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn robots_stay_inside_apart_and_out_of_the_door(
        env in environment(), two in any::<bool>(), poses in poses(), cmds in commands(), seed in any::<u64>(), noisy in any::<bool>()
    ) {
        let phase = if two { Phase::Two } else { Phase::One };
        run(world(env, phase, poses, noisy, seed), &cmds)?;
    }

    #[test]
    fn the_door_turns_only_when_both_push_its_way(
        env in environment(), poses in pushers(), cmds in commands(), seed in any::<u64>(), noisy in any::<bool>()
    ) {
        run(world(env, Phase::Two, poses, noisy, seed), &cmds)?;
    }
}

#[test]
fn the_pusher_strategy_does_turn_the_door_often() {
    // guards the property above against passing vacuously
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut turning_cases = 0;
    for _ in 0..200 {
        let poses = pushers().new_tree(&mut runner).unwrap().current();
        let env = environment().new_tree(&mut runner).unwrap().current();
        let forward = vec![(60u8, [[5.0, 5.0], [5.0, 5.0]])];
        if run(world(env, Phase::Two, poses, true, 1), &forward).unwrap() > 0 {
            turning_cases += 1;
        }
    }
    assert!(
        turning_cases >= 20,
        "only {turning_cases} of 200 cases turned the door"
    );
}
