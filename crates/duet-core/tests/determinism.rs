//! Exact determinism: the same seed and actions give the same trace, bit for bit.

use duet_core::controller::ScriptedParams;
use duet_core::drive::scripted::{scripted_run, scripted_trial, scripted_trial_with};
use duet_core::rng::StreamKey;
use duet_core::sim::Environment;
use duet_core::task::{Outcome, Trace};
use duet_core::Config;

fn traced(seed: u64, env: Environment) -> Trace {
    let mut trace = Trace::default();
    scripted_trial(
        &Config::default(),
        StreamKey::new(seed, 0, 0, 0),
        env,
        Some(&mut trace),
    );
    trace
}

#[test]
fn same_seed_same_trace_bit_for_bit() {
    for env in Environment::ALL {
        let (a, b) = (traced(7, env), traced(7, env));
        assert!(!a.rows.is_empty());
        assert_eq!(a, b);
        let bits = |t: &Trace| {
            t.rows
                .iter()
                .map(|r| r.poses[0].position.x.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&a), bits(&b));
    }
}

#[test]
fn another_seed_another_trace() {
    assert_ne!(traced(7, Environment::E10), traced(8, Environment::E10));
}

#[test]
fn the_reference_controller_solves_all_four_environments() {
    let results = scripted_run(&Config::default(), 11, 25);
    for env in Environment::ALL {
        let mine: Vec<_> = results.iter().filter(|r| r.environment == env).collect();
        let wins = mine
            .iter()
            .filter(|r| r.outcome == Outcome::Success)
            .count();
        assert!(
            wins * 100 >= 95 * mine.len(),
            "{}: {wins} of {}",
            env.name(),
            mine.len()
        );
    }
}

#[test]
fn the_reference_controller_needs_the_sound_channel() {
    // a deaf robot knows only its own colour, so it takes Sc = 1 exactly when it stands on black:
    // right for both robots only in E00
    let deaf = ScriptedParams {
        deaf: true,
        ..Default::default()
    };
    for (e, env) in Environment::ALL.into_iter().enumerate() {
        let wins = (0..10)
            .filter(|&k| {
                let key = StreamKey::new(3, e as u64, k, 0);
                scripted_trial_with(&Config::default(), deaf, key, env, None).outcome
                    == Outcome::Success
            })
            .count();
        if env == Environment::E00 {
            assert!(wins >= 9, "E00: {wins} of 10");
        } else {
            assert_eq!(wins, 0, "{}: {wins} of 10 while deaf", env.name());
        }
    }
}

#[test]
fn the_reference_controller_solves_sequences_with_robots_left_in_place() {
    use duet_core::controller::ScriptedController;
    use duet_core::engine::evaluate_group;
    let robot = ScriptedController::new(ScriptedParams::default());
    let (mut wins, mut total) = (0, 0);
    for k in 0..24u64 {
        let mut order = Environment::ALL;
        order.rotate_left((k % 4) as usize);
        order.swap(1 + (k as usize / 4) % 3, 3 - (k as usize / 12));
        let e = evaluate_group(
            &Config::default(),
            &mut [robot.clone(), robot.clone()],
            StreamKey::new(21, 0, k, 0),
            &order,
            None,
        );
        wins += e
            .trials
            .iter()
            .filter(|t| t.outcome == Outcome::Success)
            .count();
        total += e.trials.len();
    }
    assert!(wins * 100 >= 95 * total, "{wins} of {total}");
}
