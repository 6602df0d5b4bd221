//! The configuration tree. `Config::default()` is the `paper` preset (docs/model.md).
//!
//! Every field is declared once, with its unit, its origin (`paper` when the paper states it,
//! `chosen` when the paper is silent) and its meaning; `Config::schema()` lists them so that the
//! Python side can print a fully commented configuration without repeating any of it.

use serde::{Deserialize, Serialize};

use crate::error::Error;

/// One documented configuration field, as listed by [`Config::schema`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldDoc {
    pub section: &'static str,
    pub name: &'static str,
    pub unit: &'static str,
    pub origin: &'static str,
    pub doc: &'static str,
}

macro_rules! config_section {
    (
        $(#[$meta:meta])*
        $section:literal => pub struct $name:ident {
            $( $field:ident : $ty:ty = $default:expr, $unit:literal, $origin:literal, $doc:literal; )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct $name {
            $( #[doc = $doc] pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $default, )* }
            }
        }

        impl $name {
            pub const FIELDS: &'static [FieldDoc] = &[
                $( FieldDoc { section: $section, name: stringify!($field), unit: $unit,
                              origin: $origin, doc: $doc }, )*
            ];
        }
    };
}

config_section! {
    /// The rectangular arena, its lights and its painted floor zones (MODEL 1).
    "arena" => pub struct ArenaConfig {
        width: f64 = 50.0, "cm", "paper",
            "Extent of the arena along x (the side the door spans).";
        length: f64 = 120.0, "cm", "paper",
            "Extent of the arena along y; the door divides it into a lower (y < 0) and an upper (y > 0) side.";
        side_light_y: f64 = 60.0, "cm", "chosen",
            "L1 stands at (0, -side_light_y) and L2 at (0, +side_light_y); L3 is above the pivot at (0, 0).";
        zone_radius: f64 = 15.0, "cm", "paper",
            "Floor within this distance of L1 or L2 is painted grey or black; the rest is white.";
    }
}

config_section! {
    /// The revolving door: a bar pivoting about the arena's centre (MODEL 2).
    "door" => pub struct DoorConfig {
        half_length: f64 = 24.0, "cm", "chosen",
            "Distance from the pivot to each tip of the bar (leaves a gap too narrow for a robot at the walls).";
        half_thickness: f64 = 0.5, "cm", "chosen",
            "Half the thickness of the bar.";
        max_angle_deg: f64 = 90.0, "deg", "paper",
            "The door stops once it has turned this far from horizontal.";
        touch_margin: f64 = 0.1, "cm", "chosen",
            "A robot touches the bar when its body is within this distance of the bar's surface.";
        min_lever: f64 = 1.0, "cm", "chosen",
            "Smallest lever arm used when converting a push into a rotation (avoids dividing by ~0 at the pivot).";
        sweep_halvings: u32 = 8, "", "chosen",
            "How many times a rotation step that would sweep the bar into a robot is halved before it is dropped.";
        min_lever_sum: f64 = 0.0, "cm", "chosen",
            "Hinge friction in units of one robot's push: the door turns only while the two pushers' distances from the pivot add up to at least this (0: any two pushers turn it, the paper preset).";
        friction: f64 = 0.0, "mu", "chosen",
            "Robot-bar contact friction: a pressing robot's motion along the bar is cut by mu times its motion into the bar, so within that cone it does not slide (0: frictionless, the paper preset).";
    }
}

config_section! {
    /// The two s-bots: cylinders with a differential drive (MODEL 3.1-3.2).
    "robot" => pub struct RobotConfig {
        radius: f64 = 5.8, "cm", "paper",
            "Radius of each robot's cylindrical body.";
        wheel_separation: f64 = 9.0, "cm", "chosen",
            "Distance between the two driving wheels.";
        max_wheel_speed: f64 = 6.5, "cm/s", "paper",
            "Commanded wheel speeds are clipped to [-max, +max].";
    }
}

config_section! {
    /// Infrared and ambient-light sensor geometry (MODEL 3.3).
    "sensors" => pub struct SensorConfig {
        ir_range: f64 = 10.0, "cm", "chosen",
            "An IR ray reads 1 at the body's surface, falling linearly to 0 at this distance beyond it.";
        ir_angles_deg: [f64; 5] = [90.0, 45.0, 0.0, -45.0, -90.0], "deg", "chosen",
            "Directions of IR1..IR5 relative to the heading (positive = left).";
        light_angles_deg: [f64; 2] = [45.0, -45.0], "deg", "chosen",
            "Directions of AL1 (left) and AL2 (right) relative to the heading.";
        light_range: f64 = 130.0, "cm", "chosen",
            "A lit, visible light contributes (1 - distance / light_range) times the cosine of its bearing.";
        hear_own_voice: bool = true, "", "chosen",
            "Whether a robot's microphone hears its own speaker as well as its partner's (false: the partner's only).";
    }
}

config_section! {
    /// Multiplicative uniform noise: a value x becomes x (1 + u), u uniform in [-a, a] (MODEL 3.4).
    "noise" => pub struct NoiseConfig {
        enabled: bool = true, "", "paper",
            "Switches every noise source below on or off.";
        form: String = "multiplicative".to_string(), "", "chosen",
            "multiplicative: a reading or wheel speed x becomes x (1 + u); additive: an IR or light reading becomes x + u (clipped to [0, 1]) and a wheel speed x + u times the wheels' full range (2 max_wheel_speed), u uniform in [-amplitude, amplitude]. Position noise is multiplicative in both.";
        ir: f64 = 0.1, "fraction", "paper",
            "Amplitude on each IR reading.";
        light: f64 = 0.1, "fraction", "paper",
            "Amplitude on each ambient-light reading.";
        motor: f64 = 0.1, "fraction", "paper",
            "Amplitude on each commanded wheel speed.";
        position: f64 = 0.1, "fraction", "paper",
            "Amplitude on each cycle's displacement and, separately, on its heading change.";
    }
}

config_section! {
    /// Timing, zones, success and start placement of a trial (MODEL 5.1-5.5).
    "trial" => pub struct TrialConfig {
        dt: f64 = 0.1, "s", "paper",
            "Duration of one simulation cycle (also the controllers' Euler step).";
        max_cycles: u32 = 900, "cycles", "paper",
            "A trial that has not ended by then is a timeout.";
        zone_cycles: u32 = 60, "cycles", "paper",
            "Unbroken stay on the painted zone that completes a robot's phase 1 (6 s).";
        success_distance: f64 = 24.0, "cm", "paper",
            "Success needs both robots in the side opposite their start, each at least this far from L3.";
        place_x_max: f64 = 15.0, "cm", "chosen",
            "Placement draws x uniformly in [-place_x_max, place_x_max].";
        place_y_min: f64 = 12.0, "cm", "chosen",
            "Placement draws |y| uniformly in [place_y_min, place_y_max], one robot per side.";
        place_y_max: f64 = 20.0, "cm", "chosen",
            "See place_y_min.";
        trial_and_error: String = "touch".to_string(), "", "chosen",
            "What ends a trial as trial-and-error in phase 2: a robot that has touched both arms of the door (touch, the paper preset) or pressed on both, i.e. touched each while driving into it (press).";
        after_success: String = "stay".to_string(), "", "paper",
            "Where the trial after a success starts: stay (the robots are left where the success put them, the paper) or replace (placed at random near L3, as after a failure; for arenas whose zones reach the success line, docs/model.md).";
    }
}

config_section! {
    /// How the 67 genes in [0, 1] map to network parameters (MODEL 4.4-4.5).
    "controller" => pub struct ControllerConfig {
        weight_min: f64 = -10.0, "", "chosen", "MC's connection weights map linearly from [0, 1] to [weight_min, weight_max].";
        weight_max: f64 = 10.0, "", "chosen", "See weight_min.";
        bias_min: f64 = -5.0, "", "chosen", "Biases map linearly to [bias_min, bias_max].";
        bias_max: f64 = 5.0, "", "chosen", "See bias_min.";
        gain_min: f64 = 1.0, "", "chosen", "MC's input gain maps linearly to [gain_min, gain_max].";
        gain_max: f64 = 13.0, "", "chosen", "See gain_min.";
        tau_log10_min: f64 = -1.0, "log10 s", "chosen", "Decay constants map to 10^x for x linear in [tau_log10_min, tau_log10_max] (0.1 s to 100 s).";
        tau_log10_max: f64 = 2.0, "log10 s", "chosen", "See tau_log10_min.";
        mm_weight_min: f64 = -10.0, "", "chosen", "MM's connection weights map linearly to [mm_weight_min, mm_weight_max] (the paper preset: MC's range).";
        mm_weight_max: f64 = 10.0, "", "chosen", "See mm_weight_min.";
        mm_gain_min: f64 = 1.0, "", "chosen", "MM's input gain maps linearly to [mm_gain_min, mm_gain_max] (the paper preset: MC's range).";
        mm_gain_max: f64 = 13.0, "", "chosen", "See mm_gain_min.";
        mm_form: String = "shared".to_string(), "", "paper",
            "How MM's inputs fire: shared (one gain and one bias for all eight inputs, equation 2 of the paper) or per_input (each input its own gain and bias, an analysis variant: input 1 keeps genes 16-17, inputs 2-8 take genes 18-31, which are MC's, so it needs an sc_source, oracle or oracle_phase2, under which MC cannot reach MM).";
        fs_neuron: u32 = 1, "neuron", "chosen",
            "MC's neuron (1-6) that takes the floor sensor as its input g FS (equation 1); neuron 5 drives the speaker, neuron 6 Sc.";
        si_neuron: u32 = 2, "neuron", "chosen",
            "MC's neuron (1-6) that takes the microphone as its input g SI; the same neuron as fs_neuron adds both.";
        sc_source: String = "network".to_string(), "", "chosen",
            "Where MM's Sc comes from: network (MC's neuron 6, the paper) or oracle (the right category of the trial's environment at every cycle, 1 in E10/E01 and 0 in E00/E11; MC still runs and drives the speaker), to study MM's part of the task alone; or oracle_phase2 (Sc = 0 through phase 1 and the right category from the first cycle of phase 2).";
        oracle_generations: u32 = 0, "generations", "chosen",
            "Incremental evolution: for the first N generations of a run MM's Sc comes from the oracle (the right category through the whole trial), then from sc_source, after oracle_handover; the run's champion is chosen among the generations after the stage and the handover. 0 (the paper): never.";
        oracle_handover: u32 = 0, "generations", "chosen",
            "After the oracle_generations, the oracle hands over to sc_source over this many generations: the first ceil(n (1 - k / oracle_handover)) of an evaluation's n trials still take the oracle's Sc in the k-th of them. 0: at once.";
        oracle_kept: u32 = 0, "trials", "chosen",
            "After the handover, the first N trials of every evaluation of a run's generations still take the oracle's Sc (oracle_stage_source) to the run's end, so that some trials always ask MM for both pushes; evaluations apart from a run's generations (re-evaluation, screening, post-evaluation) take none, and the champion is judged there. 0: none.";
        oracle_stage_source: String = "oracle".to_string(), "", "chosen",
            "The oracle of the oracle_generations and of the handover's and the kept (oracle_kept) oracle trials: oracle (the right category through the whole trial) or oracle_phase2 (Sc = 0 through phase 1, the category from the first cycle of phase 2; the oracle the MM-only screens evolved their two-way MMs under).";
    }
}

impl ControllerConfig {
    /// How many of the first trials of an evaluation in `generation` of a run take the
    /// oracle's Sc (`oracle_generations`, `oracle_handover`, `oracle_kept`); evaluations keyed
    /// apart from any generation of a run (from [`FIRST_GENERATION_APART`] on) take none.
    pub fn oracle_trials(&self, generation: u64, trials: usize) -> usize {
        if generation >= FIRST_GENERATION_APART {
            return 0;
        }
        let kept = trials.min(self.oracle_kept as usize);
        let (stage, handover) = (
            u64::from(self.oracle_generations),
            u64::from(self.oracle_handover),
        );
        if generation < stage {
            return trials;
        }
        let k = generation - stage;
        if k >= handover {
            return kept;
        }
        let n = trials as u64;
        kept.max((n * (handover - k)).div_ceil(handover) as usize)
    }

    /// Where Sc comes from in the trials of the oracle stage, and in the others.
    pub fn sc_sources(&self) -> ScSources {
        let parse = |s: &str| ScSource::parse(s).expect("validated config");
        ScSources {
            stage: parse(&self.oracle_stage_source),
            network: parse(&self.sc_source),
        }
    }

    /// The first generation of a run that can give its champion: the first after the oracle's
    /// stage and handover (its trials take the oracle only if `oracle_kept` > 0).
    pub fn first_champion_generation(&self) -> u64 {
        u64::from(self.oracle_generations) + u64::from(self.oracle_handover)
    }
}

/// Stream keys from this generation number on are evaluations apart from any run's generations
/// (a run has fewer than 2^32): re-evaluations and screenings of stored genotypes, and
/// post-evaluations. None of them takes the oracle's Sc.
pub const FIRST_GENERATION_APART: u64 = 1 << 32;

/// Where Sc comes from (`ControllerConfig::sc_sources`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScSources {
    stage: ScSource,
    network: ScSource,
}

impl ScSources {
    /// The source of a trial, `oracle_trial` in the oracle stage or the handover's share.
    pub fn of_trial(self, oracle_trial: bool) -> ScSource {
        if oracle_trial {
            self.stage
        } else {
            self.network
        }
    }
}

impl FitnessConfig {
    /// Whether c_i counts MC's own Sc rather than the one MM receives.
    pub fn scores_network_sc(&self) -> bool {
        CategorisationSc::parse(&self.categorisation_sc).expect("validated config")
            == CategorisationSc::Network
    }
}

config_section! {
    /// The per-trial fitness (MODEL 6): F = w_a (a1 + a2) + w_b (b1 + b2) + w_c (c1 + c2).
    "fitness" => pub struct FitnessConfig {
        phase1_weight: f64 = 0.6, "", "chosen", "Weight w_a of each robot's phase-1 score a_i (reaching and staying on its zone).";
        phase2_weight: f64 = 0.6, "", "chosen", "Weight w_b of each robot's phase-2 score b_i (getting through the door to the far side).";
        categorisation_weight: f64 = 0.5, "", "paper", "Weight w_c of each robot's Sc score c_i (fraction of phase-2 cycles with Sc correct); 2 w_c = 1 is the paper's Fc <= 1.";
        phase2_shaping: String = "push_point".to_string(), "", "chosen",
            "Partial phase-2 credit when a robot does not reach its goal: push_point, door, goal_distance or press_credit (docs/model.md).";
        categorisation_span: String = "to_cycle_900".to_string(), "", "chosen",
            "Cycles c_i is a fraction of: to_cycle_900 (t_c to cycle 900; after a success the rest count as right, after a crash or trial-and-error as wrong), to_trial_end (only the phase-2 cycles the trial lasted), or unbroken (as to_cycle_900, counting only the cycles before Sc was first wrong) (docs/model.md).";
        categorisation_unbroken_share: f64 = 0.0, "", "chosen",
            "Share of c_i taken from the unbroken reading, the rest from categorisation_span's: c_i = (1 - s) c_span + s c_unbroken, so that an Sc right from the phase switch on earns more than one that turns right later, which still earns (1 - s) of its share. 0: categorisation_span alone (docs/model.md).";
        categorisation_sc: String = "received".to_string(), "", "chosen",
            "Whose Sc c_i scores: received (the Sc MM acts on, an oracle's where one gives it) or network (MC's own neuron 6 in every trial, so that under an oracle, or in the oracle stage of incremental evolution, c_i still pays MC for categorising while MM acts on the oracle's Sc). A hand-written controller has one Sc, counted either way (docs/model.md).";
        trial_and_error_b: String = "zero".to_string(), "", "chosen",
            "Phase-2 score b_i of a trial that ended in trial-and-error: zero (forfeited, as after a crash) or earned (the partial credit earned until then is kept, so the penalty is the rest of the trial lost) (docs/model.md).";
        push_point_along: f64 = 12.0, "cm", "chosen", "push_point shaping: distance of the push point from the pivot along the closed bar.";
        push_point_off: f64 = 6.3, "cm", "chosen", "push_point shaping: distance of the push point from the bar's axis.";
        opening_target_deg: f64 = 60.0, "deg", "chosen", "push_point, door and press_credit shaping: the opening credit is full at this door angle, and beyond counts from it.";
        press_cycles: u32 = 30, "cycles", "chosen", "press_credit shaping: an unbroken press of this long on the arm the environment needs, with its torque, earns the full press credit (3 s).";
    }
}

config_section! {
    /// The evaluation of one genotype (MODEL 5.6).
    "evaluation" => pub struct EvaluationConfig {
        trials_per_environment: u32 = 2, "trials", "paper", "Trials in each of the four environments per evaluation, in an order drawn once per generation.";
        sequences: String = "one".to_string(), "", "paper",
            "How an evaluation's trials follow each other: one (a single sequence, the controllers reset only at its start, the robots placed at its start and after failures; the paper) or per_round (trials_per_environment separate sequences of four trials, one per environment in an order of its own, each from reset controllers and a fresh placement, as each evaluation of the post-evaluation is; docs/model.md).";
    }
}

config_section! {
    /// The genetic algorithm (MODEL 7).
    "ga" => pub struct GaConfig {
        population: u32 = 80, "genotypes", "paper", "Genotypes per generation.";
        generations: u32 = 4800, "generations", "paper", "Generations per evolutionary run.";
        elite: u32 = 3, "genotypes", "paper", "Best genotypes copied unchanged into the next generation.";
        parents: u32 = 64, "genotypes", "paper", "Roulette selection draws parents from this many best genotypes.";
        selection_baseline: String = "left_out".to_string(), "", "chosen", "What roulette selection subtracts from each parent's fitness: left_out, the fitness of the best genotype left out of the parents, f_(parents+1) (after the authors' later code; the top parents take most children), or zero, the weight is the fitness itself (plain fitness-proportional selection, as the paper words it; far gentler among parents whose F are close).";
        selection_epsilon: f64 = 1e-6, "", "chosen", "Added to every roulette weight so that equal fitnesses can still be drawn.";
        crossover_probability: f64 = 0.3, "", "chosen", "Probability that a child is a one-point crossover of two parents rather than a copy of one.";
        mutation_probability: f64 = 0.05, "", "chosen", "Per-gene probability of a Gaussian mutation.";
        mutation_sd: f64 = 0.1, "", "chosen", "Standard deviation of a mutation; genes are then clipped to [0, 1].";
    }
}

/// The whole model. `Default` is the paper preset.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    pub arena: ArenaConfig,
    pub door: DoorConfig,
    pub robot: RobotConfig,
    pub sensors: SensorConfig,
    pub noise: NoiseConfig,
    pub trial: TrialConfig,
    pub controller: ControllerConfig,
    pub fitness: FitnessConfig,
    pub evaluation: EvaluationConfig,
    pub ga: GaConfig,
}

/// A config field that names one of a few choices: the enum, its `parse` from the field's
/// text, and the one-line error that lists the choices.
macro_rules! named_choice {
    (
        $(#[$meta:meta])*
        $field:literal => pub enum $name:ident { $( $variant:ident = $text:literal, )+ }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum $name { $( $variant, )+ }

        impl $name {
            pub const NAMES: &'static [&'static str] = &[$( $text, )+];

            pub fn parse(name: &str) -> Result<Self, Error> {
                match name {
                    $( $text => Ok(Self::$variant), )+
                    other => Err(Error::invalid(
                        $field,
                        format!("{other:?}"),
                        &format!("one of {}", Self::NAMES.join(", ")),
                    )),
                }
            }
        }
    };
}

named_choice! {
    /// Partial phase-2 credit (MODEL 6, the `fitness.phase2_shaping` field).
    "fitness.phase2_shaping" => pub enum Phase2Shaping {
        PushPoint = "push_point",
        Door = "door",
        GoalDistance = "goal_distance",
        PressCredit = "press_credit",
    }
}

named_choice! {
    /// Which cycles the categorisation score c_i counts (MODEL 6, the
    /// `fitness.categorisation_span` field).
    "fitness.categorisation_span" => pub enum CategorisationSpan {
        ToCycle900 = "to_cycle_900",
        ToTrialEnd = "to_trial_end",
        Unbroken = "unbroken",
    }
}

named_choice! {
    /// Whose Sc c_i scores (MODEL 6, the `fitness.categorisation_sc` field).
    "fitness.categorisation_sc" => pub enum CategorisationSc {
        Received = "received",
        Network = "network",
    }
}

named_choice! {
    /// What a trial ended by trial-and-error keeps of b_i (MODEL 6, the
    /// `fitness.trial_and_error_b` field).
    "fitness.trial_and_error_b" => pub enum TrialAndErrorCredit {
        Zero = "zero",
        Earned = "earned",
    }
}

named_choice! {
    /// How noise enters a reading or a wheel speed (the `noise.form` field).
    "noise.form" => pub enum NoiseForm {
        Multiplicative = "multiplicative",
        Additive = "additive",
    }
}

named_choice! {
    /// Where MM's Sc comes from (MODEL 4.6, the `controller.sc_source` field).
    "controller.sc_source" => pub enum ScSource {
        Network = "network",
        Oracle = "oracle",
        OraclePhase2 = "oracle_phase2",
    }
}

named_choice! {
    /// How MM's inputs fire (the `controller.mm_form` field).
    "controller.mm_form" => pub enum MmForm {
        Shared = "shared",
        PerInput = "per_input",
    }
}

named_choice! {
    /// Where the trial after a success starts (MODEL 5.5, the `trial.after_success` field).
    "trial.after_success" => pub enum AfterSuccess {
        Stay = "stay",
        Replace = "replace",
    }
}

named_choice! {
    /// How an evaluation's trials follow each other (MODEL 5.6, the `evaluation.sequences`
    /// field).
    "evaluation.sequences" => pub enum Sequences {
        One = "one",
        PerRound = "per_round",
    }
}

named_choice! {
    /// What roulette selection subtracts from a parent's fitness (the `ga.selection_baseline`
    /// field).
    "ga.selection_baseline" => pub enum SelectionBaseline {
        LeftOut = "left_out",
        Zero = "zero",
    }
}

named_choice! {
    /// What counts as working an arm of the door for trial-and-error (the
    /// `trial.trial_and_error` field).
    "trial.trial_and_error" => pub enum TrialAndErrorRule {
        Touch = "touch",
        Press = "press",
    }
}

fn non_negative(section: &str, name: &str, value: f64) -> Result<(), Error> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            format!("{section}.{name}"),
            value,
            "a finite number >= 0",
        ))
    }
}

fn positive(section: &str, name: &str, value: f64) -> Result<(), Error> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            format!("{section}.{name}"),
            value,
            "a finite number > 0",
        ))
    }
}

fn fraction(section: &str, name: &str, value: f64) -> Result<(), Error> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(Error::invalid(
            format!("{section}.{name}"),
            value,
            "a number in [0, 1]",
        ))
    }
}

impl Config {
    /// Every field of every section, in declaration order.
    pub fn schema() -> Vec<FieldDoc> {
        [
            ArenaConfig::FIELDS,
            DoorConfig::FIELDS,
            RobotConfig::FIELDS,
            SensorConfig::FIELDS,
            NoiseConfig::FIELDS,
            TrialConfig::FIELDS,
            ControllerConfig::FIELDS,
            FitnessConfig::FIELDS,
            EvaluationConfig::FIELDS,
            GaConfig::FIELDS,
        ]
        .concat()
    }

    /// Parses a JSON document (missing fields take their defaults) and validates it.
    pub fn from_json(text: &str) -> Result<Config, Error> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let config: Config = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner().to_string();
            let inner = inner
                .split(" at line ")
                .next()
                .unwrap_or_default()
                .to_string();
            Error::Config(if path == "." {
                inner
            } else {
                format!("{path}: {inner}")
            })
        })?;
        config.validate()?;
        Ok(config)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a Config always serialises")
    }

    /// Checks every constraint the simulation relies on; the message names the bad field.
    pub fn validate(&self) -> Result<(), Error> {
        let a = &self.arena;
        positive("arena", "width", a.width)?;
        positive("arena", "length", a.length)?;
        positive("arena", "zone_radius", a.zone_radius)?;
        positive("arena", "side_light_y", a.side_light_y)?;
        let d = &self.door;
        positive("door", "half_length", d.half_length)?;
        positive("door", "half_thickness", d.half_thickness)?;
        positive("door", "min_lever", d.min_lever)?;
        non_negative("door", "min_lever_sum", d.min_lever_sum)?;
        non_negative("door", "friction", d.friction)?;
        if !(d.touch_margin.is_finite() && d.touch_margin >= 0.0) {
            return Err(Error::invalid(
                "door.touch_margin",
                d.touch_margin,
                "a finite number >= 0",
            ));
        }
        if !(d.max_angle_deg > 0.0 && d.max_angle_deg <= 90.0) {
            return Err(Error::invalid(
                "door.max_angle_deg",
                d.max_angle_deg,
                "a number in (0, 90]",
            ));
        }
        if d.half_length >= a.width / 2.0 + a.length / 2.0 {
            return Err(Error::invalid(
                "door.half_length",
                d.half_length,
                "a bar that fits in the arena",
            ));
        }
        let r = &self.robot;
        positive("robot", "radius", r.radius)?;
        positive("robot", "wheel_separation", r.wheel_separation)?;
        positive("robot", "max_wheel_speed", r.max_wheel_speed)?;
        let s = &self.sensors;
        positive("sensors", "ir_range", s.ir_range)?;
        positive("sensors", "light_range", s.light_range)?;
        for (name, angles) in [
            ("ir_angles_deg", &s.ir_angles_deg[..]),
            ("light_angles_deg", &s.light_angles_deg[..]),
        ] {
            if let Some(bad) = angles.iter().find(|x| !x.is_finite()) {
                return Err(Error::invalid(
                    format!("sensors.{name}"),
                    *bad,
                    "finite angles in degrees",
                ));
            }
        }
        let n = &self.noise;
        NoiseForm::parse(&n.form)?;
        fraction("noise", "ir", n.ir)?;
        fraction("noise", "light", n.light)?;
        fraction("noise", "motor", n.motor)?;
        fraction("noise", "position", n.position)?;
        let t = &self.trial;
        positive("trial", "dt", t.dt)?;
        if t.max_cycles == 0 {
            return Err(Error::invalid("trial.max_cycles", 0.0, "an integer >= 1"));
        }
        positive("trial", "success_distance", t.success_distance)?;
        if !(t.place_x_max >= 0.0 && t.place_x_max + r.radius < a.width / 2.0) {
            return Err(Error::invalid(
                "trial.place_x_max",
                t.place_x_max,
                "a range that keeps robots off the side walls",
            ));
        }
        let clearance = d.half_thickness + r.radius;
        if !(t.place_y_min >= clearance && t.place_y_min <= t.place_y_max) {
            return Err(Error::invalid(
                "trial.place_y_min",
                t.place_y_min,
                &format!("a number in [{clearance}, place_y_max] (clear of the door)"),
            ));
        }
        if t.place_y_max + r.radius >= a.length / 2.0 {
            return Err(Error::invalid(
                "trial.place_y_max",
                t.place_y_max,
                "a range that keeps robots off the end walls",
            ));
        }
        TrialAndErrorRule::parse(&t.trial_and_error)?;
        AfterSuccess::parse(&t.after_success)?;
        let c = &self.controller;
        let sc_source = ScSource::parse(&c.sc_source)?;
        if ScSource::parse(&c.oracle_stage_source)? == ScSource::Network {
            return Err(Error::invalid(
                "controller.oracle_stage_source",
                "\"network\"",
                "oracle or oracle_phase2",
            ));
        }
        if MmForm::parse(&c.mm_form)? == MmForm::PerInput && sc_source == ScSource::Network {
            return Err(Error::invalid(
                "controller.mm_form",
                "\"per_input\"",
                "shared while controller.sc_source is network (per_input borrows MC's genes)",
            ));
        }
        for (name, neuron) in [("fs_neuron", c.fs_neuron), ("si_neuron", c.si_neuron)] {
            if !(1..=6).contains(&neuron) {
                return Err(Error::invalid(
                    format!("controller.{name}"),
                    neuron,
                    "a neuron of MC, 1 to 6",
                ));
            }
        }
        for (name, lo, hi) in [
            ("weight", c.weight_min, c.weight_max),
            ("bias", c.bias_min, c.bias_max),
            ("gain", c.gain_min, c.gain_max),
            ("tau_log10", c.tau_log10_min, c.tau_log10_max),
            ("mm_weight", c.mm_weight_min, c.mm_weight_max),
            ("mm_gain", c.mm_gain_min, c.mm_gain_max),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(Error::invalid(
                    format!("controller.{name}_max"),
                    hi,
                    &format!("a finite number >= controller.{name}_min ({lo})"),
                ));
            }
        }
        let f = &self.fitness;
        for (name, w) in [
            ("phase1_weight", f.phase1_weight),
            ("phase2_weight", f.phase2_weight),
            ("categorisation_weight", f.categorisation_weight),
        ] {
            if !(w.is_finite() && w >= 0.0) {
                return Err(Error::invalid(
                    format!("fitness.{name}"),
                    w,
                    "a finite number >= 0",
                ));
            }
        }
        Phase2Shaping::parse(&f.phase2_shaping)?;
        CategorisationSpan::parse(&f.categorisation_span)?;
        CategorisationSc::parse(&f.categorisation_sc)?;
        fraction("fitness", "categorisation_unbroken_share", f.categorisation_unbroken_share)?;
        TrialAndErrorCredit::parse(&f.trial_and_error_b)?;
        positive("fitness", "push_point_along", f.push_point_along)?;
        positive("fitness", "push_point_off", f.push_point_off)?;
        if f.press_cycles == 0 {
            return Err(Error::invalid("fitness.press_cycles", 0, "an integer >= 1"));
        }
        if !(f.opening_target_deg > 0.0 && f.opening_target_deg <= d.max_angle_deg) {
            return Err(Error::invalid(
                "fitness.opening_target_deg",
                f.opening_target_deg,
                "a number in (0, door.max_angle_deg]",
            ));
        }
        if self.evaluation.trials_per_environment == 0 {
            return Err(Error::invalid(
                "evaluation.trials_per_environment",
                0,
                "an integer >= 1",
            ));
        }
        if Sequences::parse(&self.evaluation.sequences)? == Sequences::PerRound
            && (self.controller.oracle_generations > 0 || self.controller.oracle_kept > 0)
        {
            // the oracle's handover counts trials through one whole sequence
            return Err(Error::invalid(
                "evaluation.sequences",
                "\"per_round\"",
                "one while controller.oracle_generations or oracle_kept > 0",
            ));
        }
        let g = &self.ga;
        if g.population < 4 {
            return Err(Error::invalid(
                "ga.population",
                g.population,
                "an integer >= 4",
            ));
        }
        if g.elite >= g.population {
            return Err(Error::invalid(
                "ga.elite",
                g.elite,
                &format!("an integer < ga.population ({})", g.population),
            ));
        }
        if g.parents == 0 || g.parents > g.population {
            return Err(Error::invalid(
                "ga.parents",
                g.parents,
                &format!("an integer in [1, ga.population = {}]", g.population),
            ));
        }
        SelectionBaseline::parse(&g.selection_baseline)?;
        if !(g.selection_epsilon.is_finite() && g.selection_epsilon > 0.0) {
            return Err(Error::invalid(
                "ga.selection_epsilon",
                g.selection_epsilon,
                "a finite number > 0",
            ));
        }
        fraction("ga", "crossover_probability", g.crossover_probability)?;
        fraction("ga", "mutation_probability", g.mutation_probability)?;
        if !(g.mutation_sd.is_finite() && g.mutation_sd >= 0.0) {
            return Err(Error::invalid(
                "ga.mutation_sd",
                g.mutation_sd,
                "a finite number >= 0",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips_through_json() {
        let config = Config::default();
        config.validate().unwrap();
        assert_eq!(Config::from_json(&config.to_json()).unwrap(), config);
    }

    #[test]
    fn unknown_field_is_rejected_by_name() {
        let err = Config::from_json(r#"{"door": {"half_lenght": 3}}"#).unwrap_err();
        assert!(err.to_string().contains("half_lenght"), "{err}");
    }

    #[test]
    fn wrong_type_names_its_field() {
        let err = Config::from_json(r#"{"robot": {"radius": "big"}}"#).unwrap_err();
        assert!(
            err.to_string()
                .starts_with("config: robot.radius: invalid type"),
            "{err}"
        );
    }

    #[test]
    fn impossible_value_names_its_field() {
        let err = Config::from_json(r#"{"trial": {"dt": -0.1}}"#).unwrap_err();
        assert!(err.to_string().contains("trial.dt"), "{err}");
        let err = Config::from_json(r#"{"noise": {"motor": 1.5}}"#).unwrap_err();
        assert!(err.to_string().contains("noise.motor"), "{err}");
        let err = Config::from_json(r#"{"evaluation": {"sequences": "rounds"}}"#).unwrap_err();
        assert!(err.to_string().contains("evaluation.sequences"), "{err}");
        let staged = r#"{"evaluation": {"sequences": "per_round"}, "controller": {"oracle_generations": 5}}"#;
        let err = Config::from_json(staged).unwrap_err();
        assert!(err.to_string().contains("evaluation.sequences"), "{err}");
        assert!(Config::from_json(r#"{"evaluation": {"sequences": "per_round"}}"#).is_ok());
    }

    #[test]
    fn schema_lists_every_serialised_field() {
        let json: serde_json::Value = serde_json::from_str(&Config::default().to_json()).unwrap();
        let schema = Config::schema();
        let mut count = 0;
        for (section, fields) in json.as_object().unwrap() {
            for name in fields.as_object().unwrap().keys() {
                assert!(
                    schema
                        .iter()
                        .any(|f| f.section == section && f.name == name),
                    "{section}.{name}"
                );
                count += 1;
            }
        }
        assert_eq!(count, schema.len());
    }
}
