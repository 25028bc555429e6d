//! Learner parameters, checked once at construction (the pattern of the `linfa` crates): each
//! struct here is the unchecked form with public fields; `Lion::new`, `QLearner::new` and
//! `VarianceSubtraction::new` reject a bad value with a [`ParamError`] naming the field and range.
//!
//! The readings of Figure 7 that the paper leaves open (docs/model.md section 9) are enums here,
//! each default the literal reading; docs/model.md and docs/reproduction.md say why each default is
//! what it is. The two-valued readings that configs have always written as `true`/`false`
//! ([`NonLionsWhenSuppressed`], [`RestoreView`], [`Spread`]) are still written so, and read from
//! either the bool or the variant's name.

use serde::de::{self, Deserializer, Unexpected, Visitor};
use serde::{Deserialize, Serialize, Serializer};

/// A parameter outside its allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// γ must be in [0, 1).
    #[error("gamma = {0}: must be in [0, 1)")]
    Gamma(f64),
    /// α must be in (0, 1].
    #[error("alpha = {0}: must be in (0, 1]")]
    Alpha(f64),
    /// α' must be in [0, α].
    #[error("alpha_prime = {value}: must be in [0, alpha] = [0, {alpha}]")]
    AlphaPrime {
        /// The given α'.
        value: f64,
        /// The given α.
        alpha: f64,
    },
    /// p must be in [0, 1].
    #[error("p = {0}: must be in [0, 1]")]
    P(f64),
    /// p' must be in [0, 1].
    #[error("p_prime = {0}: must be in [0, 1]")]
    PPrime(f64),
    /// The initial value must be finite.
    #[error("initial_value = {0}: must be finite")]
    InitialValue(f64),
    /// A suppression threshold must be finite and ≥ 0.
    #[error("suppression threshold = {0}: must be finite and >= 0")]
    Threshold(f64),
    /// A partial-suppression fraction must be in [0, 1].
    #[error("suppression fraction = {0}: must be in [0, 1]")]
    Fraction(f64),
    /// The variance weight k must be finite and ≥ 0.
    #[error("k = {0}: must be finite and >= 0")]
    K(f64),
    /// A variable cycle's `min` must be at most `cycle_length`.
    #[error("cycle.min = {min}: must be in 0..=cycle_length = 0..={length}")]
    CycleMin {
        /// The given `min`.
        min: u32,
        /// The given `cycle_length`.
        length: u32,
    },
    /// A variable cycle's `cap` must be at least `cycle_length`.
    #[error("cycle.cap = {cap}: must be >= cycle_length = {length}")]
    CycleCap {
        /// The given `cap`.
        cap: u32,
        /// The given `cycle_length`.
        length: u32,
    },
    /// A variable cycle's trust window must be at least 1.
    #[error("cycle.window = {0}: must be >= 1")]
    CycleWindow(u32),
    /// A linear exploration schedule needs at least one trial.
    #[error("exploration.trials = {0}: must be >= 1")]
    ExplorationTrials(u32),
    /// An exponential exploration schedule's half-life must be finite and > 0.
    #[error("exploration.half_life = {0}: must be finite and > 0")]
    HalfLife(f64),
    /// The p an exploration schedule ends at must be in [0, 1].
    #[error("exploration.p_end = {0}: must be in [0, 1]")]
    PEnd(f64),
    /// The p' an exploration schedule ends at must be in [0, 1].
    #[error("exploration.p_prime_end = {0}: must be in [0, 1]")]
    PPrimeEnd(f64),
    /// Sarsa(λ)'s trace decay λ must be in [0, 1].
    #[error("lambda = {0}: must be in [0, 1]")]
    Lambda(f64),
    /// Sarsa(λ)'s trace cutoff must be in [0, 1).
    #[error("min_trace = {0}: must be in [0, 1)")]
    MinTrace(f64),
    /// Windowed Q's window must hold 1..=[`MAX_WINDOW`] internal states.
    #[error("window = {0}: must be in 1..={max}", max = MAX_WINDOW)]
    Window(u32),
    /// Utile Suffix Memory's fringe depth must be in 1..=[`MAX_FRINGE_DEPTH`].
    #[error("fringe_depth = {0}: must be in 1..={max}", max = MAX_FRINGE_DEPTH)]
    FringeDepth(u32),
    /// Utile Suffix Memory's significance level must be in (0, 1).
    #[error("significance = {0}: must be in (0, 1)")]
    Significance(f64),
    /// Utile Suffix Memory's minimum instances per tested distribution must be at least 1.
    #[error("min_instances = {0}: must be >= 1")]
    MinInstances(u32),
    /// Utile Suffix Memory's split-test period must be at least 1 trial.
    #[error("split_every = {0}: must be >= 1")]
    SplitEvery(u32),
    /// Utile Suffix Memory's instance cap must be in 1..=[`MAX_USM_INSTANCES`].
    #[error("max_instances = {0}: must be in 1..={max}", max = MAX_USM_INSTANCES)]
    MaxInstances(u32),
    /// Utile Suffix Memory's leaf cap must be at least 1.
    #[error("max_leaves = {0}: must be >= 1")]
    MaxLeaves(u32),
    /// A learner needs at least one overt action, and at most [`MAX_ACTIONS`] internal actions in
    /// all (an `InternalAction` is a `u8`): the environment's sizes given to its constructor.
    #[error("n_overt = {n_overt}: {}", actions_allowed(*n_perceptual))]
    Actions {
        /// The given number of overt actions.
        n_overt: usize,
        /// The given number of perceptual actions.
        n_perceptual: usize,
    },
}

/// Most internal actions (overt plus perceptual) a learner takes: an `InternalAction` is a `u8`.
pub const MAX_ACTIONS: usize = 256;

/// [`ParamError::Actions`]'s allowed range, in words.
fn actions_allowed(n_perceptual: usize) -> String {
    format!(
        "must be in 1..={} (at most {MAX_ACTIONS} internal actions, with n_perceptual = \
         {n_perceptual})",
        MAX_ACTIONS.saturating_sub(n_perceptual)
    )
}

/// The sizes a learner's constructor is given: at least one overt action, and at most
/// [`MAX_ACTIONS`] in all.
pub(crate) fn check_actions(n_overt: usize, n_perceptual: usize) -> Result<(), ParamError> {
    if n_overt == 0 || n_overt.saturating_add(n_perceptual) > MAX_ACTIONS {
        return Err(ParamError::Actions {
            n_overt,
            n_perceptual,
        });
    }
    Ok(())
}

/// Deepest fringe of Utile Suffix Memory ([`UsmParams::fringe_depth`]), in history elements
/// (observations and actions) below a leaf.
pub const MAX_FRINGE_DEPTH: u32 = 8;

/// Most instances Utile Suffix Memory stores ([`UsmParams::max_instances`]): about 30 bytes each,
/// so at most about 300 MB per run.
pub const MAX_USM_INSTANCES: u32 = 10_000_000;

/// Most internal states in windowed Q's window ([`WindowedQParams::window`]): with 14 actions a
/// longer window has more keys than any run could visit.
pub const MAX_WINDOW: u32 = 16;

/// What a parameter may be, as data ([`ParamError::range`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Allowed {
    /// A real number from `min` to `max`, an end excluded when it is open; infinite ends are
    /// always open, so that `(-inf, inf)` is any finite number.
    Real {
        /// The lowest end.
        min: f64,
        /// Whether `min` itself is excluded.
        min_open: bool,
        /// The highest end.
        max: f64,
        /// Whether `max` itself is excluded.
        max_open: bool,
    },
    /// An integer from `min` to `max` inclusive; no upper bound when `max` is `None`.
    Integer {
        /// The smallest allowed.
        min: u64,
        /// The largest allowed, if there is one.
        max: Option<u64>,
    },
}

impl Allowed {
    /// Whether `value` is allowed (NaN never is).
    pub fn contains(&self, value: f64) -> bool {
        match *self {
            Allowed::Real {
                min,
                min_open,
                max,
                max_open,
            } => {
                value.is_finite()
                    && (if min_open { value > min } else { value >= min })
                    && (if max_open { value < max } else { value <= max })
            }
            Allowed::Integer { min, max } => {
                value.fract() == 0.0 && value >= min as f64 && max.is_none_or(|m| value <= m as f64)
            }
        }
    }
}

impl ParamError {
    /// The field's path within the learner's TOML table (`alpha`, `suppression.threshold`, …).
    pub fn field(&self) -> &'static str {
        match self {
            Self::Gamma(_) => "gamma",
            Self::Alpha(_) => "alpha",
            Self::AlphaPrime { .. } => "alpha_prime",
            Self::P(_) => "p",
            Self::PPrime(_) => "p_prime",
            Self::InitialValue(_) => "initial_value",
            Self::Threshold(_) => "suppression.threshold",
            Self::Fraction(_) => "suppression.fraction",
            Self::K(_) => "k",
            Self::CycleMin { .. } => "cycle.min",
            Self::CycleCap { .. } => "cycle.cap",
            Self::CycleWindow(_) => "cycle.window",
            Self::ExplorationTrials(_) => "exploration.trials",
            Self::HalfLife(_) => "exploration.half_life",
            Self::PEnd(_) => "exploration.p_end",
            Self::PPrimeEnd(_) => "exploration.p_prime_end",
            Self::Lambda(_) => "lambda",
            Self::MinTrace(_) => "min_trace",
            Self::Window(_) => "window",
            Self::FringeDepth(_) => "fringe_depth",
            Self::Significance(_) => "significance",
            Self::MinInstances(_) => "min_instances",
            Self::SplitEvery(_) => "split_every",
            Self::MaxInstances(_) => "max_instances",
            Self::MaxLeaves(_) => "max_leaves",
            Self::Actions { .. } => "n_overt",
        }
    }

    /// The value given.
    pub fn value(&self) -> f64 {
        match *self {
            Self::Gamma(v)
            | Self::Alpha(v)
            | Self::P(v)
            | Self::PPrime(v)
            | Self::InitialValue(v)
            | Self::Threshold(v)
            | Self::Fraction(v)
            | Self::K(v)
            | Self::HalfLife(v)
            | Self::PEnd(v)
            | Self::PPrimeEnd(v)
            | Self::Lambda(v)
            | Self::MinTrace(v)
            | Self::Significance(v) => v,
            Self::AlphaPrime { value, .. } => value,
            Self::CycleMin { min, .. } => min as f64,
            Self::CycleCap { cap, .. } => cap as f64,
            Self::CycleWindow(n)
            | Self::ExplorationTrials(n)
            | Self::Window(n)
            | Self::FringeDepth(n)
            | Self::MinInstances(n)
            | Self::SplitEvery(n)
            | Self::MaxInstances(n)
            | Self::MaxLeaves(n) => n as f64,
            Self::Actions { n_overt, .. } => n_overt as f64,
        }
    }

    /// What is allowed, as data ([`Allowed`]): the range [`ParamError::allowed`] states in words,
    /// which the value given ([`ParamError::value`]) is outside of.
    pub fn range(&self) -> Allowed {
        let real = |min: f64, min_open: bool, max: f64, max_open: bool| Allowed::Real {
            min,
            min_open,
            max,
            max_open,
        };
        let int = |min: u64, max: Option<u64>| Allowed::Integer { min, max };
        let inf = f64::INFINITY;
        match *self {
            Self::Gamma(_) | Self::MinTrace(_) => real(0.0, false, 1.0, true),
            Self::Alpha(_) => real(0.0, true, 1.0, false),
            Self::AlphaPrime { alpha, .. } => real(0.0, false, alpha, false),
            Self::P(_)
            | Self::PPrime(_)
            | Self::Fraction(_)
            | Self::PEnd(_)
            | Self::PPrimeEnd(_)
            | Self::Lambda(_) => real(0.0, false, 1.0, false),
            Self::Significance(_) => real(0.0, true, 1.0, true),
            Self::InitialValue(_) => real(-inf, true, inf, true),
            Self::Threshold(_) | Self::K(_) => real(0.0, false, inf, true),
            Self::HalfLife(_) => real(0.0, true, inf, true),
            Self::Window(_) => int(1, Some(u64::from(MAX_WINDOW))),
            Self::FringeDepth(_) => int(1, Some(u64::from(MAX_FRINGE_DEPTH))),
            Self::MaxInstances(_) => int(1, Some(u64::from(MAX_USM_INSTANCES))),
            Self::MinInstances(_)
            | Self::SplitEvery(_)
            | Self::MaxLeaves(_)
            | Self::CycleWindow(_)
            | Self::ExplorationTrials(_) => int(1, None),
            Self::CycleMin { length, .. } => int(0, Some(u64::from(length))),
            Self::CycleCap { length, .. } => int(u64::from(length), None),
            Self::Actions { n_perceptual, .. } => {
                int(1, Some(MAX_ACTIONS.saturating_sub(n_perceptual) as u64))
            }
        }
    }

    /// What is allowed, as the message says it (e.g. `must be in [0, 1)`).
    pub fn allowed(&self) -> String {
        match self {
            Self::Gamma(_) => "must be in [0, 1)".to_string(),
            Self::Alpha(_) => "must be in (0, 1]".to_string(),
            Self::AlphaPrime { alpha, .. } => format!("must be in [0, alpha] = [0, {alpha}]"),
            Self::P(_)
            | Self::PPrime(_)
            | Self::Fraction(_)
            | Self::PEnd(_)
            | Self::PPrimeEnd(_)
            | Self::Lambda(_) => "must be in [0, 1]".to_string(),
            Self::MinTrace(_) => "must be in [0, 1)".to_string(),
            Self::Window(_) => format!("must be in 1..={MAX_WINDOW}"),
            Self::FringeDepth(_) => format!("must be in 1..={MAX_FRINGE_DEPTH}"),
            Self::Significance(_) => "must be in (0, 1)".to_string(),
            Self::MaxInstances(_) => format!("must be in 1..={MAX_USM_INSTANCES}"),
            Self::MinInstances(_) | Self::SplitEvery(_) | Self::MaxLeaves(_) => {
                "must be >= 1".to_string()
            }
            Self::InitialValue(_) => "must be finite".to_string(),
            Self::Threshold(_) | Self::K(_) => "must be finite and >= 0".to_string(),
            Self::CycleMin { length, .. } => {
                format!("must be in 0..=cycle_length = 0..={length}")
            }
            Self::CycleCap { length, .. } => format!("must be >= cycle_length = {length}"),
            Self::CycleWindow(_) | Self::ExplorationTrials(_) => "must be >= 1".to_string(),
            Self::HalfLife(_) => "must be finite and > 0".to_string(),
            Self::Actions { n_perceptual, .. } => actions_allowed(*n_perceptual),
        }
    }
}

/// How ties among equal action values are broken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TieBreak {
    /// Uniformly at random among the maxima (the default, our choice: the paper is silent).
    #[default]
    Random,
    /// The first maximum in index order.
    First,
    /// Uniformly at random among the maxima, as `Random`, but with one draw per decision, made
    /// only when several values tie at the maximum: the same distribution of choices from another
    /// random stream, so other records than `Random`'s (docs/model.md section 9.3).
    RandomOnce,
}

/// Which error moves the non-lion views (Figure 7, Update-Overt-Q-Estimates step 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NonLionError {
    /// The lion's error, as written: `Q(s, a) += α'·error_lion`.
    #[default]
    Lions,
    /// Each view's own 1-step error: `Q(s, a) += α'·(target − Q(s, a))`.
    Own,
}

/// What `V_I(s)` maximizes over.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ValueOver {
    /// Overt actions only (the default: the value of a view is what it promises to do).
    #[default]
    Overt,
    /// All internal actions, perceptual ones included.
    All,
}

/// The target used when a trial is cut off by `n_quit`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Truncation {
    /// Look once more (a perceptual cycle on the last state) and bootstrap from `V_E` as on any
    /// step (the default: giving up is not a state of zero value).
    #[default]
    Bootstrap,
    /// Make no update for the last overt action.
    Skip,
    /// Treat the cut-off like a terminal state of value 0.
    Zero,
}

/// Serde for a two-valued reading that configs write as a bool: serialized as that bool (so the
/// config.toml of existing results stays as it was), deserialized from the bool or from a
/// variant's kebab-case name. Also gives the reading a `name()` and its config bool, `as_bool()`.
macro_rules! two_valued_reading {
    ($ty:ident: true = $yes:ident $yes_name:literal, false = $no:ident $no_name:literal) => {
        impl $ty {
            /// The variant's name in configs (configs may also give it as a bool).
            pub fn name(self) -> &'static str {
                match self {
                    $ty::$yes => $yes_name,
                    $ty::$no => $no_name,
                }
            }

            /// The bool configs write for it.
            pub fn as_bool(self) -> bool {
                self == $ty::$yes
            }
        }

        impl Serialize for $ty {
            fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                serializer.serialize_bool(self.as_bool())
            }
        }

        impl<'de> Deserialize<'de> for $ty {
            fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                deserializer.deserialize_any(BoolOrName {
                    yes: ($ty::$yes, $yes_name),
                    no: ($ty::$no, $no_name),
                })
            }
        }
    };
}

/// Reads a two-valued reading from `true`/`false` or from one of its two names.
struct BoolOrName<T> {
    yes: (T, &'static str),
    no: (T, &'static str),
}

impl<T> Visitor<'_> for BoolOrName<T> {
    type Value = T;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "true, false, {:?} or {:?}", self.yes.1, self.no.1)
    }

    fn visit_bool<E: de::Error>(self, v: bool) -> Result<T, E> {
        Ok(if v { self.yes.0 } else { self.no.0 })
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<T, E> {
        if v == self.yes.1 {
            Ok(self.yes.0)
        } else if v == self.no.1 {
            Ok(self.no.0)
        } else {
            Err(E::invalid_value(Unexpected::Str(v), &self))
        }
    }
}

/// Whether the non-lion views move when the lion is suppressed (Figure 7,
/// Update-Overt-Q-Estimates step 3 after a suppression in step 2). In configs `true` (or
/// `"move"`) and `false` (or `"stay"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NonLionsWhenSuppressed {
    /// They move as after any lion update (as written: step 3 does not depend on step 2's branch).
    #[default]
    Move,
    /// They stay: a suppression ends the update.
    Stay,
}

two_valued_reading!(NonLionsWhenSuppressed: true = Move "move", false = Stay "stay");

/// Which configuration the overt action runs in (Figure 7, Overt Cycle step 6). In configs
/// `false` (or `"off"`) and `true` (or `"lions-view"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RestoreView {
    /// Wherever the perceptual cycle left the markers (the default, literal: "Execute oact").
    #[default]
    Off,
    /// The one in which the lion's view was first seen, restored just before the overt action.
    LionsView,
}

two_valued_reading!(RestoreView: true = LionsView "lions-view", false = Off "off");

/// The spread that variance subtraction subtracts, `k` times, from a decision's mean. In configs
/// `true` (or `"std"`) and `false` (or `"variance"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Spread {
    /// The standard deviation (the default).
    #[default]
    Std,
    /// The variance.
    Variance,
}

two_valued_reading!(Spread: true = Std "std", false = Variance "variance");

/// What happens to a lion whose 1-step error is negative (Section 4.2 and the Section 6.1 variants).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Suppression {
    /// Reset to 0 on any negative error (the paper's lion algorithm).
    Full,
    /// Reset to 0 only when the error is below −threshold; otherwise the 1-step rule (Section 6.1).
    Threshold {
        /// The allowed overestimation.
        threshold: f64,
    },
    /// Reset to `fraction` of the 1-step target ("some fraction (say 95%) of the lower estimate").
    Partial {
        /// The fraction, e.g. 0.95.
        fraction: f64,
    },
    /// The Section 6.1 threshold relative to the lion's own value: reset to 0 only when the error
    /// is below −fraction·|Q(s, a)|; otherwise the 1-step rule. Scale-free: a slip costs every
    /// decision the same share 1 − γ of its value, whatever its distance to the goal
    /// (docs/model.md, "Tolerant suppression").
    RelativeThreshold {
        /// The allowed overestimation as a share of |Q(s, a)|, in [0, 1].
        fraction: f64,
    },
    /// Never suppress: the 1-step rule always (the ablation).
    Off,
}

/// Which oracle a lion reads (see [`crate::oracle`]): a diagnostic that reads the task's exact
/// consistency labels, not a reading of the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OracleMode {
    /// No oracle: the lion of Figure 7 (the default).
    #[default]
    Off,
    /// Update-Overt-Q-Estimates suppresses exactly the inconsistent lions, whatever the error's
    /// sign, and gives a consistent lion the 1-step rule even when its error is negative.
    Suppression,
    /// After the perceptual cycle, a consistent view of the world state is added to `S_t` when
    /// none of the collected views is consistent and one exists.
    View,
    /// Both.
    Both,
}

impl OracleMode {
    /// Whether this is [`OracleMode::Off`] (the default, left out of written configs).
    pub fn is_off(&self) -> bool {
        *self == OracleMode::Off
    }

    /// The name used in configs: "off", "suppression", "view" or "both".
    pub fn name(self) -> &'static str {
        match self {
            OracleMode::Off => "off",
            OracleMode::Suppression => "suppression",
            OracleMode::View => "view",
            OracleMode::Both => "both",
        }
    }

    /// Whether the suppression reads the labels.
    pub fn suppression(self) -> bool {
        matches!(self, OracleMode::Suppression | OracleMode::Both)
    }

    /// Whether the perceptual cycle is completed with a consistent view.
    pub fn view(self) -> bool {
        matches!(self, OracleMode::View | OracleMode::Both)
    }
}

/// How the lion organizes its perceptual and overt actions (docs/model.md sections 9.11, 9.17 and
/// 9.18). In configs the table `[learner.cycle]` with a `kind`; the default, `fixed`, is not written
/// to a config.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Cycle {
    /// Figure 7: after each overt action a perceptual cycle of exactly `cycle_length` actions (the
    /// default, the paper's implementation).
    #[default]
    Fixed,
    /// The variable-length perceptual cycle of §4.3 and note 11 ("the cycle either terminates as
    /// soon as a consistent internal state is found or increases when inconsistent states are
    /// encountered"), with an observable stand-in for consistency: at least `min` and at most
    /// `cap` perceptual actions; after each (from `min` on) the cycle stops if a view of `S_t` is
    /// *trusted* (one of its best overt decisions was not suppressed in its last `window` lion
    /// updates), else once `cycle_length` actions are taken if the views of `S_t` agree (share a
    /// best overt action). docs/model.md section 9.17 defines it exactly.
    Variable {
        /// Fewest perceptual actions per cycle, in 0..=`cycle_length`.
        min: u32,
        /// Most perceptual actions per cycle, ≥ `cycle_length`.
        cap: u32,
        /// Lion updates without a suppression that make a decision trusted, ≥ 1.
        window: u32,
    },
    /// Note 11's single integrated cycle ("the action (either overt or perceptual) with the highest
    /// utility is chosen"): each internal action is the best of all internal actions of the
    /// current view with probability p (else a uniform one of them); after `cap` perceptual actions
    /// since the last overt one, only overt actions are allowed. The lion update runs at overt
    /// steps over the views seen since the previous one. `cycle_length` is not used.
    /// docs/model.md section 9.18 defines it exactly.
    Single {
        /// Most perceptual actions between two overt actions.
        cap: u32,
    },
}

impl Cycle {
    /// Whether this is [`Cycle::Fixed`] (the default, left out of written configs).
    pub fn is_fixed(&self) -> bool {
        *self == Cycle::Fixed
    }
}

/// How the probabilities of following the policy, p and p', change over a run's learning trials
/// (docs/model.md section 9.2). The schedule reads k, the number of learning trials
/// ([`crate::TrialMode::Learn`]) the learner has finished before the current one; greedy trials do
/// not count. With λ(k) rising from 0 to 1, p(k) = (1 − λ)·p + λ·p_end, and p'(k) likewise toward
/// `p_prime_end` (p' stays constant when it is not given). In configs the table
/// `[learner.exploration]` with a `kind`; the default, `constant`, is not written to a config.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Exploration {
    /// p and p' as given, every trial (the paper's rule; the default).
    #[default]
    Constant,
    /// λ(k) = min(k, trials) / trials: linear over the first `trials` learning trials.
    Linear {
        /// Learning trials until p reaches `p_end`, ≥ 1.
        trials: u32,
        /// Where p ends, in [0, 1].
        p_end: f64,
        /// Where p' ends, in [0, 1]; p' stays constant when absent.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        p_prime_end: Option<f64>,
    },
    /// λ(k) = 1 − 2^(−k / half_life): the distance to `p_end` halves every `half_life` trials.
    Exponential {
        /// Learning trials per halving of the distance to `p_end`, finite and > 0.
        half_life: f64,
        /// Where p tends, in [0, 1].
        p_end: f64,
        /// Where p' tends, in [0, 1]; p' stays constant when absent.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        p_prime_end: Option<f64>,
    },
}

impl Exploration {
    /// Whether this is [`Exploration::Constant`] (the default, left out of written configs).
    pub fn is_constant(&self) -> bool {
        *self == Exploration::Constant
    }

    /// (p, p') for the learning trial that follows `k` finished learning trials, starting from
    /// the configured `p` and `p_prime`. [`Exploration::Constant`] returns them unchanged.
    ///
    /// ```
    /// use deictic_learners::Exploration;
    ///
    /// let linear = Exploration::Linear { trials: 100, p_end: 1.0, p_prime_end: None };
    /// assert_eq!(linear.at(0, 0.9, 0.9), (0.9, 0.9));
    /// assert!((linear.at(50, 0.9, 0.9).0 - 0.95).abs() < 1e-12);
    /// assert_eq!(linear.at(100, 0.9, 0.9), (1.0, 0.9));
    /// assert_eq!(linear.at(5000, 0.9, 0.9), (1.0, 0.9));
    /// ```
    pub fn at(&self, k: u64, p: f64, p_prime: f64) -> (f64, f64) {
        let (lambda, p_end, p_prime_end) = match *self {
            Exploration::Constant => return (p, p_prime),
            Exploration::Linear {
                trials,
                p_end,
                p_prime_end,
            } => (
                k.min(trials as u64) as f64 / trials as f64,
                p_end,
                p_prime_end,
            ),
            Exploration::Exponential {
                half_life,
                p_end,
                p_prime_end,
            } => (1.0 - (-(k as f64) / half_life).exp2(), p_end, p_prime_end),
        };
        let mix = |start: f64, end: f64| (1.0 - lambda) * start + lambda * end;
        (
            mix(p, p_end),
            p_prime_end.map_or(p_prime, |end| mix(p_prime, end)),
        )
    }
}

/// Parameters of plain 1-step Q-learning (Figure 2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlainQParams {
    /// Learning rate α, in (0, 1].
    pub alpha: f64,
    /// Discount γ, in [0, 1).
    pub gamma: f64,
    /// Probability of following the policy, in [0, 1].
    pub p: f64,
    /// Initial action value.
    pub initial_value: f64,
    /// Tie-breaking.
    pub ties: TieBreak,
    /// Target at a truncated step.
    pub truncation: Truncation,
}

impl Default for PlainQParams {
    fn default() -> Self {
        Self {
            alpha: 0.5,
            gamma: 0.9,
            p: 0.9,
            initial_value: 0.0,
            ties: TieBreak::Random,
            truncation: Truncation::Bootstrap,
        }
    }
}

/// Parameters of the lion algorithm (Figure 7).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LionParams {
    /// Learning rate α of the lion and of perceptual decisions, in (0, 1].
    pub alpha: f64,
    /// Learning rate α' of the non-lion views, in [0, α].
    pub alpha_prime: f64,
    /// Discount γ, in [0, 1).
    pub gamma: f64,
    /// Probability p of following the overt policy.
    pub p: f64,
    /// Probability p' of following the perceptual policy.
    pub p_prime: f64,
    /// The perceptual cycle's length: perceptual actions per cycle (the paper's n = 4). Configs
    /// may still call it `n_perceptual`.
    #[serde(alias = "n_perceptual")]
    pub cycle_length: u32,
    /// Initial action value.
    pub initial_value: f64,
    /// Tie-breaking.
    pub ties: TieBreak,
    /// What a negative lion error does.
    pub suppression: Suppression,
    /// Which error moves the non-lion views.
    pub non_lion_error: NonLionError,
    /// Whether non-lion views move when the lion is suppressed (as written: they do).
    pub non_lions_when_suppressed: NonLionsWhenSuppressed,
    /// What V_I maximizes over.
    pub value_over: ValueOver,
    /// Whether the configuration is put back to the one the lion's view was seen in before the
    /// overt action.
    pub restore_view: RestoreView,
    /// Target at a truncated step.
    pub truncation: Truncation,
    /// The oracle diagnostic (off by default; not written to a config when off). A lion with an
    /// oracle on needs one attached with [`crate::Lion::with_oracle`].
    #[serde(skip_serializing_if = "OracleMode::is_off")]
    pub oracle: OracleMode,
    /// How perceptual and overt actions are organized: Figure 7's fixed perceptual cycle (the
    /// default; not written to a config), the variable-length cycle (§4.3, note 11) or the single
    /// integrated cycle (note 11).
    #[serde(skip_serializing_if = "Cycle::is_fixed")]
    pub cycle: Cycle,
    /// How p and p' change over the learning trials (constant by default; not written to a
    /// config when constant).
    #[serde(skip_serializing_if = "Exploration::is_constant")]
    pub exploration: Exploration,
}

impl Default for LionParams {
    fn default() -> Self {
        Self {
            alpha: 0.5,
            alpha_prime: 0.05,
            gamma: 0.9,
            p: 0.9,
            p_prime: 0.9,
            cycle_length: 4,
            initial_value: 0.0,
            ties: TieBreak::Random,
            suppression: Suppression::Full,
            non_lion_error: NonLionError::Lions,
            non_lions_when_suppressed: NonLionsWhenSuppressed::Move,
            value_over: ValueOver::Overt,
            restore_view: RestoreView::Off,
            truncation: Truncation::Bootstrap,
            oracle: OracleMode::Off,
            cycle: Cycle::Fixed,
            exploration: Exploration::Constant,
        }
    }
}

/// Parameters of variance subtraction (Section 4.3, after Grefenstette's SAMUEL).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VarianceParams {
    /// Learning rate α of the chosen decision's running mean and variance, in (0, 1].
    pub alpha: f64,
    /// Learning rate of the other views' statistics, in [0, α].
    pub alpha_prime: f64,
    /// Discount γ, in [0, 1).
    pub gamma: f64,
    /// Probability p of following the overt policy.
    pub p: f64,
    /// Probability p' of following the perceptual policy.
    pub p_prime: f64,
    /// The perceptual cycle's length: perceptual actions per cycle. Configs may still call it
    /// `n_perceptual`.
    #[serde(alias = "n_perceptual")]
    pub cycle_length: u32,
    /// Weight k of the spread in the ranking mean − k·spread.
    pub k: f64,
    /// The spread in the ranking: the standard deviation or the variance. Its config key is
    /// `use_std` (`true` for the standard deviation), as it always was.
    #[serde(rename = "use_std")]
    pub spread: Spread,
    /// Tie-breaking.
    pub ties: TieBreak,
    /// Target at a truncated step.
    pub truncation: Truncation,
}

impl Default for VarianceParams {
    fn default() -> Self {
        Self {
            alpha: 0.5,
            alpha_prime: 0.05,
            gamma: 0.9,
            p: 0.9,
            p_prime: 0.9,
            cycle_length: 4,
            k: 1.0,
            spread: Spread::Std,
            ties: TieBreak::Random,
            truncation: Truncation::Bootstrap,
        }
    }
}

pub(crate) fn check_common(alpha: f64, gamma: f64, p: f64) -> Result<(), ParamError> {
    if !(alpha > 0.0 && alpha <= 1.0) {
        return Err(ParamError::Alpha(alpha));
    }
    check_gamma_p(gamma, p)
}

/// The discount γ in [0, 1) and the probability p of following the policy in [0, 1]: the part of
/// [`check_common`] that Utile Suffix Memory, which has no learning rate, checks too.
pub(crate) fn check_gamma_p(gamma: f64, p: f64) -> Result<(), ParamError> {
    if !(0.0..1.0).contains(&gamma) {
        return Err(ParamError::Gamma(gamma));
    }
    if !(0.0..=1.0).contains(&p) {
        return Err(ParamError::P(p));
    }
    Ok(())
}

pub(crate) fn check_alpha_prime(alpha_prime: f64, alpha: f64) -> Result<(), ParamError> {
    if !(alpha_prime >= 0.0 && alpha_prime <= alpha) {
        return Err(ParamError::AlphaPrime {
            value: alpha_prime,
            alpha,
        });
    }
    Ok(())
}

/// λ in [0, 1] and the trace cutoff in [0, 1), for both Sarsa(λ)s.
pub(crate) fn check_trace(lambda: f64, min_trace: f64) -> Result<(), ParamError> {
    if !(0.0..=1.0).contains(&lambda) {
        return Err(ParamError::Lambda(lambda));
    }
    if !(0.0..1.0).contains(&min_trace) {
        return Err(ParamError::MinTrace(min_trace));
    }
    Ok(())
}

/// Checks an initial action value: any finite number.
pub(crate) fn check_initial(initial_value: f64) -> Result<(), ParamError> {
    if !initial_value.is_finite() {
        return Err(ParamError::InitialValue(initial_value));
    }
    Ok(())
}

pub(crate) fn check_p_prime(p_prime: f64) -> Result<(), ParamError> {
    if !(0.0..=1.0).contains(&p_prime) {
        return Err(ParamError::PPrime(p_prime));
    }
    Ok(())
}

impl PlainQParams {
    /// Checks every field against its range.
    pub fn check(&self) -> Result<(), ParamError> {
        check_common(self.alpha, self.gamma, self.p)?;
        check_initial(self.initial_value)?;
        Ok(())
    }
}

/// Parameters of Sarsa(λ) with replacing traces (Loch & Singh, ICML 1998; the traces of Singh &
/// Sutton 1996), run over all internal actions in one cycle as plain Q is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SarsaLambdaParams {
    /// Learning rate α, in (0, 1].
    pub alpha: f64,
    /// Discount γ, in [0, 1).
    pub gamma: f64,
    /// Trace decay λ, in [0, 1]: every trace is multiplied by γλ per internal action; λ = 0 is
    /// 1-step Sarsa.
    pub lambda: f64,
    /// Probability of following the policy, in [0, 1] (the rule of plain Q: otherwise an action
    /// drawn uniformly from all internal actions).
    pub p: f64,
    /// Initial action value.
    pub initial_value: f64,
    /// Tie-breaking.
    pub ties: TieBreak,
    /// Target at a truncated step.
    pub truncation: Truncation,
    /// Traces that decay below this are dropped, in [0, 1) (our choice, 1e-6 by default: it bounds
    /// the trace list to about ln(1e-6)/ln(γλ) entries; 0 keeps every nonzero trace).
    pub min_trace: f64,
}

impl Default for SarsaLambdaParams {
    fn default() -> Self {
        Self {
            alpha: 0.5,
            gamma: 0.9,
            lambda: 0.9,
            p: 0.9,
            initial_value: 0.0,
            ties: TieBreak::Random,
            truncation: Truncation::Bootstrap,
            min_trace: 1e-6,
        }
    }
}

impl SarsaLambdaParams {
    /// Checks every field against its range.
    pub fn check(&self) -> Result<(), ParamError> {
        check_common(self.alpha, self.gamma, self.p)?;
        check_trace(self.lambda, self.min_trace)?;
        check_initial(self.initial_value)?;
        Ok(())
    }
}

/// Parameters of Sarsa(λ) with replacing traces in the overt/perceptual architecture of Figure 7
/// ([`crate::OvertSarsa`], docs/model.md section 9.19a): the lion's perceptual cycle and policy
/// decision (Equation 17), with the traced Sarsa(λ) update of the chosen (view, overt action)
/// pairs in place of Update-Overt-Q-Estimates. The defaults are the calibrated lion's α, γ, p, p',
/// n and restored view, with the flat Sarsa(λ)'s λ and trace cutoff (none of them tuned for it).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OvertSarsaParams {
    /// Learning rate α of the overt update and of perceptual decisions, in (0, 1].
    pub alpha: f64,
    /// Discount γ, in [0, 1).
    pub gamma: f64,
    /// Trace decay λ, in [0, 1]: every trace is multiplied by γλ per overt step; λ = 0 is 1-step
    /// Sarsa on the chosen views.
    pub lambda: f64,
    /// Probability p of following the overt policy (the policy decision, Equation 17).
    pub p: f64,
    /// Probability p' of following the perceptual policy.
    pub p_prime: f64,
    /// The perceptual cycle's length: perceptual actions per cycle (the paper's n).
    pub cycle_length: u32,
    /// Initial action value.
    pub initial_value: f64,
    /// Tie-breaking.
    pub ties: TieBreak,
    /// Target at a truncated step.
    pub truncation: Truncation,
    /// Whether the configuration the chosen view was seen in is restored before the overt action
    /// (the lion's `restore_view`, with the chosen view in the lion's place).
    pub restore_view: RestoreView,
    /// Traces that decay below this are dropped, in [0, 1) (as [`SarsaLambdaParams::min_trace`]).
    pub min_trace: f64,
}

impl Default for OvertSarsaParams {
    fn default() -> Self {
        Self {
            alpha: 0.1,
            gamma: 0.95,
            lambda: 0.9,
            p: 0.9,
            p_prime: 0.9,
            cycle_length: 4,
            initial_value: 0.0,
            ties: TieBreak::Random,
            truncation: Truncation::Bootstrap,
            restore_view: RestoreView::LionsView,
            min_trace: 1e-6,
        }
    }
}

impl OvertSarsaParams {
    /// Checks every field against its range.
    pub fn check(&self) -> Result<(), ParamError> {
        check_common(self.alpha, self.gamma, self.p)?;
        check_p_prime(self.p_prime)?;
        check_trace(self.lambda, self.min_trace)?;
        check_initial(self.initial_value)?;
        Ok(())
    }
}

/// Parameters of windowed Q-learning (Lin & Mitchell 1992): plain 1-step Q over the last `window`
/// internal states and the actions between them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WindowedQParams {
    /// Learning rate α, in (0, 1].
    pub alpha: f64,
    /// Discount γ, in [0, 1).
    pub gamma: f64,
    /// Probability of following the policy, in [0, 1].
    pub p: f64,
    /// Internal states in the window, in 1..=[`MAX_WINDOW`]: k = 1 is plain Q.
    pub window: u32,
    /// Initial action value.
    pub initial_value: f64,
    /// Tie-breaking.
    pub ties: TieBreak,
    /// Target at a truncated step.
    pub truncation: Truncation,
}

impl Default for WindowedQParams {
    fn default() -> Self {
        Self {
            alpha: 0.5,
            gamma: 0.9,
            p: 0.9,
            window: 2,
            initial_value: 0.0,
            ties: TieBreak::Random,
            truncation: Truncation::Bootstrap,
        }
    }
}

impl WindowedQParams {
    /// Checks every field against its range.
    pub fn check(&self) -> Result<(), ParamError> {
        check_common(self.alpha, self.gamma, self.p)?;
        if !(1..=MAX_WINDOW).contains(&self.window) {
            return Err(ParamError::Window(self.window));
        }
        check_initial(self.initial_value)?;
        Ok(())
    }

    /// The same parameters as plain Q's (the window aside).
    pub fn plain(&self) -> PlainQParams {
        PlainQParams {
            alpha: self.alpha,
            gamma: self.gamma,
            p: self.p,
            initial_value: self.initial_value,
            ties: self.ties,
            truncation: self.truncation,
        }
    }
}

/// Parameters of Utile Suffix Memory (McCallum, ICML 1995; [`crate::UtileSuffixMemory`]), run
/// over all internal actions in one cycle as plain Q is. It has no learning rate: its action
/// values are estimated from the stored instances (docs/model.md section 9.22).
///
/// Defaults (every one but γ, p, the initial value, ties and truncation is our choice; McCallum
/// set his per task or left them open):
///
/// | field | default |
/// |---|---|
/// | `gamma` | 0.9 |
/// | `p` | 0.9 |
/// | `initial_value` | 0 |
/// | `ties` | `random` |
/// | `truncation` | `bootstrap` |
/// | `fringe_depth` | 2 |
/// | `significance` | 0.001 |
/// | `min_instances` | 20 |
/// | `split_every` | 10 |
/// | `max_instances` | 100 000 |
/// | `max_leaves` | 20 000 |
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UsmParams {
    /// Discount γ, in [0, 1).
    pub gamma: f64,
    /// Probability of following the policy, in [0, 1] (the rule of plain Q: otherwise an action
    /// drawn uniformly from all internal actions).
    pub p: f64,
    /// The value of an action never taken in a leaf (and of every action of a leaf never seen),
    /// finite.
    pub initial_value: f64,
    /// Tie-breaking.
    pub ties: TieBreak,
    /// Target of the last instance of a trial cut off by a time limit.
    pub truncation: Truncation,
    /// How many history elements (an older action, then the observation before it, and so on)
    /// below a leaf its fringe reaches, in 1..=[`MAX_FRINGE_DEPTH`]. A split makes permanent the
    /// distinctions down to the fringe node that tested significant.
    pub fringe_depth: u32,
    /// Significance level of the Kolmogorov–Smirnov test, in (0, 1): a fringe node is promoted
    /// when its distribution of instance values differs from the rest of its leaf's with a p-value
    /// below this.
    pub significance: f64,
    /// Fewest instances (of one action) on each side of a test, ≥ 1: a fringe node with fewer, or
    /// whose leaf has fewer others, is not tested.
    pub min_instances: u32,
    /// The split test runs after every `split_every`-th learning trial, ≥ 1, over the leaves that
    /// got new instances since they were last tested.
    pub split_every: u32,
    /// Most instances stored, in 1..=[`MAX_USM_INSTANCES`]: past it the oldest trials are forgotten
    /// whole (their instances leave the leaves' estimates), so memory is bounded.
    pub max_instances: u32,
    /// No split is made once the tree has this many leaves, ≥ 1 (leaves are also created, without
    /// a split, for observations or actions never seen under an internal node).
    pub max_leaves: u32,
}

impl Default for UsmParams {
    fn default() -> Self {
        Self {
            gamma: 0.9,
            p: 0.9,
            initial_value: 0.0,
            ties: TieBreak::Random,
            truncation: Truncation::Bootstrap,
            fringe_depth: 2,
            significance: 0.001,
            min_instances: 20,
            split_every: 10,
            max_instances: 100_000,
            max_leaves: 20_000,
        }
    }
}

impl UsmParams {
    /// Checks every field against its range.
    pub fn check(&self) -> Result<(), ParamError> {
        check_gamma_p(self.gamma, self.p)?;
        check_initial(self.initial_value)?;
        if !(1..=MAX_FRINGE_DEPTH).contains(&self.fringe_depth) {
            return Err(ParamError::FringeDepth(self.fringe_depth));
        }
        if !(self.significance > 0.0 && self.significance < 1.0) {
            return Err(ParamError::Significance(self.significance));
        }
        if self.min_instances == 0 {
            return Err(ParamError::MinInstances(self.min_instances));
        }
        if self.split_every == 0 {
            return Err(ParamError::SplitEvery(self.split_every));
        }
        if !(1..=MAX_USM_INSTANCES).contains(&self.max_instances) {
            return Err(ParamError::MaxInstances(self.max_instances));
        }
        if self.max_leaves == 0 {
            return Err(ParamError::MaxLeaves(self.max_leaves));
        }
        Ok(())
    }
}

impl LionParams {
    /// The toolkit's calibrated lion, the outcome of the calibration study (docs/reproduction.md,
    /// "The calibration study"; `cargo xtask calibrate`): α = 0.1, α' = 0.05, γ = 0.95, and two
    /// readings of Figure 7 that differ from the literal one: non-lion views move by their own
    /// 1-step error ([`NonLionError::Own`]), and the view the lion saw is restored before the
    /// overt action ([`RestoreView::LionsView`]). Everything else (p = p' = 0.9, n = 4, full
    /// suppression) is Figure 7's, as in [`LionParams::default`], which stays the literal reading.
    /// The learner of the `lion` experiments of deictic-experiments.
    pub fn calibrated() -> Self {
        LionParams {
            alpha: 0.1,
            alpha_prime: 0.05,
            gamma: 0.95,
            non_lion_error: NonLionError::Own,
            restore_view: RestoreView::LionsView,
            ..LionParams::default()
        }
    }

    /// Checks every field against its range.
    pub fn check(&self) -> Result<(), ParamError> {
        check_common(self.alpha, self.gamma, self.p)?;
        check_alpha_prime(self.alpha_prime, self.alpha)?;
        check_p_prime(self.p_prime)?;
        check_initial(self.initial_value)?;
        match self.suppression {
            Suppression::Threshold { threshold }
                if !(threshold.is_finite() && threshold >= 0.0) =>
            {
                Err(ParamError::Threshold(threshold))
            }
            Suppression::Partial { fraction } | Suppression::RelativeThreshold { fraction }
                if !(0.0..=1.0).contains(&fraction) =>
            {
                Err(ParamError::Fraction(fraction))
            }
            _ => Ok(()),
        }?;
        if let Cycle::Variable { min, cap, window } = self.cycle {
            let length = self.cycle_length;
            if min > length {
                return Err(ParamError::CycleMin { min, length });
            }
            if cap < length {
                return Err(ParamError::CycleCap { cap, length });
            }
            if window == 0 {
                return Err(ParamError::CycleWindow(window));
            }
        }
        let (p_end, p_prime_end) = match self.exploration {
            Exploration::Constant => return Ok(()),
            Exploration::Linear {
                trials,
                p_end,
                p_prime_end,
            } => {
                if trials == 0 {
                    return Err(ParamError::ExplorationTrials(trials));
                }
                (p_end, p_prime_end)
            }
            Exploration::Exponential {
                half_life,
                p_end,
                p_prime_end,
            } => {
                if !(half_life.is_finite() && half_life > 0.0) {
                    return Err(ParamError::HalfLife(half_life));
                }
                (p_end, p_prime_end)
            }
        };
        if !(0.0..=1.0).contains(&p_end) {
            return Err(ParamError::PEnd(p_end));
        }
        match p_prime_end {
            Some(v) if !(0.0..=1.0).contains(&v) => Err(ParamError::PPrimeEnd(v)),
            _ => Ok(()),
        }
    }
}

impl VarianceParams {
    /// Checks every field against its range.
    pub fn check(&self) -> Result<(), ParamError> {
        check_common(self.alpha, self.gamma, self.p)?;
        check_alpha_prime(self.alpha_prime, self.alpha)?;
        check_p_prime(self.p_prime)?;
        if !(self.k.is_finite() && self.k >= 0.0) {
            return Err(ParamError::K(self.k));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The field, value and range as data say what the message says.
    #[test]
    fn param_errors_expose_field_value_and_range_as_in_their_message() {
        let all = [
            ParamError::Gamma(1.0),
            ParamError::Alpha(0.0),
            ParamError::AlphaPrime {
                value: 0.9,
                alpha: 0.5,
            },
            ParamError::P(1.5),
            ParamError::PPrime(-0.1),
            ParamError::InitialValue(f64::INFINITY),
            ParamError::Threshold(-1.0),
            ParamError::Fraction(2.0),
            ParamError::K(f64::NAN),
            ParamError::CycleMin { min: 5, length: 4 },
            ParamError::CycleCap { cap: 3, length: 4 },
            ParamError::CycleWindow(0),
            ParamError::ExplorationTrials(0),
            ParamError::HalfLife(-1.0),
            ParamError::PEnd(1.5),
            ParamError::PPrimeEnd(-0.5),
            ParamError::Lambda(1.5),
            ParamError::MinTrace(1.0),
            ParamError::Window(0),
            ParamError::FringeDepth(9),
            ParamError::Significance(1.0),
            ParamError::MinInstances(0),
            ParamError::SplitEvery(0),
            ParamError::MaxInstances(0),
            ParamError::MaxLeaves(0),
            ParamError::Actions {
                n_overt: 0,
                n_perceptual: 6,
            },
            ParamError::Actions {
                n_overt: 200,
                n_perceptual: 100,
            },
        ];
        for e in all {
            let text = e.to_string().replacen("suppression ", "suppression.", 1);
            let expected = format!("{} = {}: {}", e.field(), e.value(), e.allowed());
            assert_eq!(text, expected);
            assert!(
                !e.range().contains(e.value()),
                "{e}: the value refused is outside the range as data"
            );
        }
        // The range as data agrees with the checks at their edges.
        let p = LionParams::default();
        assert!(Allowed::Real {
            min: 0.0,
            min_open: false,
            max: 1.0,
            max_open: true
        }
        .contains(0.0));
        assert!(ParamError::Gamma(0.0).range().contains(0.999));
        assert!(!ParamError::Gamma(0.0).range().contains(1.0));
        assert!(ParamError::Alpha(0.0).range().contains(1.0));
        assert!(ParamError::InitialValue(0.0).range().contains(-1e300));
        assert!(ParamError::Window(0)
            .range()
            .contains(f64::from(MAX_WINDOW)));
        assert!(!ParamError::Window(0).range().contains(1.5));
        assert!(ParamError::CycleCap { cap: 0, length: 4 }
            .range()
            .contains(1e9));
        assert!(ParamError::Gamma(0.0).range().contains(p.gamma));
        assert!(ParamError::Alpha(0.0).range().contains(p.alpha));
        assert_eq!(
            ParamError::AlphaPrime {
                value: 0.9,
                alpha: 0.5
            }
            .allowed(),
            "must be in [0, alpha] = [0, 0.5]"
        );
    }

    #[test]
    fn the_sarsa_lambdas_and_windowed_q_refuse_each_bad_value_by_name() {
        assert_eq!(SarsaLambdaParams::default().check(), Ok(()));
        let sarsa = |f: fn(&mut SarsaLambdaParams)| {
            let mut p = SarsaLambdaParams::default();
            f(&mut p);
            p.check().unwrap_err().field()
        };
        assert_eq!(sarsa(|p| p.lambda = -0.1), "lambda");
        assert_eq!(sarsa(|p| p.lambda = f64::NAN), "lambda");
        assert_eq!(sarsa(|p| p.min_trace = 1.0), "min_trace");
        assert_eq!(sarsa(|p| p.min_trace = -1e-9), "min_trace");
        assert_eq!(sarsa(|p| p.alpha = 0.0), "alpha");
        assert_eq!(sarsa(|p| p.gamma = 1.0), "gamma");
        assert_eq!(sarsa(|p| p.p = 1.1), "p");
        assert_eq!(sarsa(|p| p.initial_value = f64::NAN), "initial_value");
        let ok = SarsaLambdaParams {
            lambda: 1.0,
            min_trace: 0.0,
            ..SarsaLambdaParams::default()
        };
        assert_eq!(
            ok.check(),
            Ok(()),
            "both ends of lambda's range and min_trace 0"
        );
        assert_eq!(OvertSarsaParams::default().check(), Ok(()));
        let overt = |f: fn(&mut OvertSarsaParams)| {
            let mut p = OvertSarsaParams::default();
            f(&mut p);
            p.check().unwrap_err().field()
        };
        assert_eq!(overt(|p| p.lambda = 1.5), "lambda");
        assert_eq!(overt(|p| p.min_trace = 1.0), "min_trace");
        assert_eq!(overt(|p| p.alpha = 1.5), "alpha");
        assert_eq!(overt(|p| p.gamma = -0.1), "gamma");
        assert_eq!(overt(|p| p.p = -0.1), "p");
        assert_eq!(overt(|p| p.p_prime = 1.5), "p_prime");
        assert_eq!(overt(|p| p.initial_value = f64::INFINITY), "initial_value");
        assert_eq!(WindowedQParams::default().check(), Ok(()));
        let windowed = |window| WindowedQParams {
            window,
            ..WindowedQParams::default()
        };
        assert_eq!(windowed(0).check(), Err(ParamError::Window(0)));
        assert_eq!(
            windowed(MAX_WINDOW + 1).check(),
            Err(ParamError::Window(17))
        );
        assert_eq!(windowed(1).check(), Ok(()));
        assert_eq!(windowed(MAX_WINDOW).check(), Ok(()));
        assert_eq!(
            ParamError::Window(0).to_string(),
            "window = 0: must be in 1..=16"
        );
    }

    #[test]
    fn usm_refuses_each_bad_value_by_name() {
        assert_eq!(UsmParams::default().check(), Ok(()));
        let usm = |f: fn(&mut UsmParams)| {
            let mut p = UsmParams::default();
            f(&mut p);
            p.check().unwrap_err().field()
        };
        assert_eq!(usm(|p| p.gamma = 1.0), "gamma");
        assert_eq!(usm(|p| p.p = -0.1), "p");
        assert_eq!(usm(|p| p.initial_value = f64::INFINITY), "initial_value");
        assert_eq!(usm(|p| p.fringe_depth = 0), "fringe_depth");
        assert_eq!(
            usm(|p| p.fringe_depth = MAX_FRINGE_DEPTH + 1),
            "fringe_depth"
        );
        assert_eq!(usm(|p| p.significance = 0.0), "significance");
        assert_eq!(usm(|p| p.significance = 1.0), "significance");
        assert_eq!(usm(|p| p.significance = f64::NAN), "significance");
        assert_eq!(usm(|p| p.min_instances = 0), "min_instances");
        assert_eq!(usm(|p| p.split_every = 0), "split_every");
        assert_eq!(usm(|p| p.max_instances = 0), "max_instances");
        assert_eq!(
            usm(|p| p.max_instances = MAX_USM_INSTANCES + 1),
            "max_instances"
        );
        assert_eq!(usm(|p| p.max_leaves = 0), "max_leaves");
        let ok = UsmParams {
            fringe_depth: MAX_FRINGE_DEPTH,
            min_instances: 1,
            split_every: 1,
            max_instances: 1,
            max_leaves: 1,
            ..UsmParams::default()
        };
        assert_eq!(ok.check(), Ok(()), "the ends of the ranges");
        assert_eq!(
            ParamError::FringeDepth(0).to_string(),
            "fringe_depth = 0: must be in 1..=8"
        );
    }
}

#[cfg(test)]
mod action_tests {
    use super::*;
    use crate::{Lion, QLearner, SarsaLambda, VarianceSubtraction};

    #[test]
    fn learners_refuse_no_overt_action_and_more_actions_than_a_u8_names() {
        let refused = |e: ParamError| {
            assert_eq!(e.field(), "n_overt", "{e}");
            assert!(matches!(e, ParamError::Actions { .. }), "{e}");
        };
        refused(Lion::new(LionParams::default(), 0, 0).unwrap_err());
        refused(QLearner::new(PlainQParams::default(), 200, 100).unwrap_err());
        refused(SarsaLambda::new(SarsaLambdaParams::default(), 0, 6).unwrap_err());
        refused(VarianceSubtraction::new(VarianceParams::default(), 251, 6).unwrap_err());
        assert!(
            Lion::new(LionParams::default(), 250, 6).is_ok(),
            "256 in all"
        );
        assert!(QLearner::new(PlainQParams::default(), 1, 0).is_ok());
    }
}
