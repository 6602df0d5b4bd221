//! The fitness components in scripted trials (MODEL 6).

use duet_core::controller::{Action, Controller, ScriptedController, ScriptedParams};
use duet_core::rng::StreamKey;
use duet_core::sim::{Environment, Readings};
use duet_core::task::scripted::scripted_run;
use duet_core::task::{evaluate_group, Outcome};
use duet_core::Config;

/// The reference controller, but reporting the opposite Sc.
#[derive(Clone)]
struct WrongSc(ScriptedController);

impl Controller for WrongSc {
    fn reset(&mut self) {
        self.0.reset();
    }
    fn act(&mut self, r: &Readings) -> Action {
        let a = self.0.act(r);
        Action { sc: !a.sc, ..a }
    }
}

/// Full speed ahead, whatever happens.
#[derive(Clone)]
struct Reckless;

impl Controller for Reckless {
    fn reset(&mut self) {}
    fn act(&mut self, _: &Readings) -> Action {
        Action { wheels: [6.5, 6.5], speaker: false, sc: false }
    }
}

#[test]
fn a_solved_trial_with_sc_always_right_scores_the_maximum() {
    for r in scripted_run(&Config::default(), 2, 3) {
        assert_eq!(r.outcome, Outcome::Success);
        for c in r.score.robots {
            assert_eq!((c.a, c.b, c.c), (1.0, 1.0, 1.0));
        }
        assert!((r.score.f - 3.4).abs() < 1e-12, "{}", r.score.f);
    }
}

#[test]
fn a_solved_trial_loses_exactly_what_its_sc_misses() {
    let config = Config::default();
    let robot = WrongSc(ScriptedController::new(ScriptedParams::default()));
    for env in Environment::ALL {
        let mut trace = duet_core::task::Trace::default();
        let e = evaluate_group(&config, &mut [robot.clone(), robot.clone()], StreamKey::new(5, 0, 0, 0), &[env], Some(&mut trace));
        let t = e.trials[0];
        assert_eq!(t.outcome, Outcome::Success, "{}", env.name());
        let tc = trace.rows.iter().position(|r| r.phase == 2).unwrap() as f64;
        // wrong in every phase-2 cycle; only the cycles after the success count as right
        let c = (900.0 - t.cycles as f64) / (900.0 - tc);
        for r in t.score.robots {
            assert_eq!((r.a, r.b), (1.0, 1.0));
            assert!((r.c - c).abs() < 1e-12, "{} vs {c}", r.c);
        }
        assert!((t.score.f - (2.4 + c)).abs() < 1e-12);
        assert!(t.score.f < 3.4);
    }
}

#[test]
fn a_crash_in_phase_one_keeps_only_a() {
    let config = Config::default();
    let mut crashes = 0;
    for k in 0..20 {
        let e = evaluate_group(&config, &mut [Reckless, Reckless], StreamKey::new(1, 0, k, 0), &[Environment::E10], None);
        let t = e.trials[0];
        if t.outcome != Outcome::Crash {
            continue;
        }
        crashes += 1;
        for r in t.score.robots {
            assert!((0.0..1.0).contains(&r.a));
            assert_eq!((r.b, r.c), (0.0, 0.0));
        }
        let a: f64 = t.score.robots.iter().map(|r| r.a).sum();
        assert!((t.score.f - 0.6 * a).abs() < 1e-12);
    }
    assert!(crashes >= 10, "{crashes} crashes in 20");
}

#[test]
fn the_evaluation_is_the_mean_of_its_trials() {
    let config = Config::default();
    let robot = ScriptedController::new(ScriptedParams::default());
    let order = [Environment::E10, Environment::E00, Environment::E11, Environment::E01];
    let e = evaluate_group(&config, &mut [robot.clone(), robot], StreamKey::new(8, 0, 0, 0), &order, None);
    assert_eq!(e.trials.len(), 4);
    let mean = e.trials.iter().map(|t| t.score.f).sum::<f64>() / 4.0;
    assert_eq!(e.fitness, mean);
    // robots left in place after a success start the next trial from where they stand
    assert!(e.trials.iter().all(|t| t.outcome == Outcome::Success), "{:?}", e.trials);
}
