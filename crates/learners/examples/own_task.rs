//! A user's own task through the library crates: a corridor that ends at two look-alike doors,
//! with a sign above the junction that tells which door is the way out. The example implements
//! `World` and `FiniteMdp` (deictic-mdp) and `SensoryMotor` (deictic-perception) for it, checks
//! them with the conformance checker, analyses consistency exactly (paper Section 3), and learns
//! the task with the lion (Figure 7) and with plain 1-step Q-learning (Figure 2).
//!
//! Run with `cargo run --release -p deictic-learners --example own_task`.

use deictic_learners::{
    Learner, Lion, LionParams, NonLionError, PlainQParams, QLearner, RestoreView, TrialLimits,
    TrialMode, TrialReport,
};
use deictic_mdp::{FiniteMdp, World};
use deictic_perception::consistency::analyze;
use deictic_perception::{
    check_embodied, CheckOptions, Embodied, Environment, InternalAction, InternalState,
    SensoryMotor,
};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

// The items are `pub(crate)` so that the property test of this user's system
// (`tests/own_task_consistency.rs`, which includes this file as a module) can use them.

/// Cells 0..JUNCTION are corridor; the doors are at cell JUNCTION; EXIT is the goal.
pub(crate) const JUNCTION: u8 = 3;
pub(crate) const EXIT: u8 = JUNCTION + 1;
pub(crate) const GOAL_REWARD: f64 = 5000.0;

/// A door (and the side the sign's arrow points to).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Door {
    Left,
    Right,
}

/// A world state: where the agent is, and which door is the way out (drawn at each reset).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Hall {
    pub(crate) cell: u8,
    pub(crate) exit: Door,
}

/// The physical actions. `Open` in the corridor does nothing; the wrong door leads back to cell 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Move {
    Forward,
    Open(Door),
    Wait,
}

/// The world: deterministic, so `step` ignores the generator.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Corridor;

pub(crate) fn next(s: Hall, a: Move) -> Hall {
    match a {
        Move::Forward if s.cell < JUNCTION => Hall {
            cell: s.cell + 1,
            ..s
        },
        Move::Open(d) if s.cell == JUNCTION => Hall {
            cell: if d == s.exit { EXIT } else { 0 },
            ..s
        },
        _ => s,
    }
}

impl World for Corridor {
    type State = Hall;
    type Action = Move;
    fn reset<R: Rng + ?Sized>(&self, rng: &mut R) -> Hall {
        let exit = if rng.random::<bool>() {
            Door::Left
        } else {
            Door::Right
        };
        Hall { cell: 0, exit }
    }
    fn step<R: Rng + ?Sized>(&self, s: &Hall, a: Move, _rng: &mut R) -> Hall {
        next(*s, a)
    }
    fn reward(&self, s: &Hall) -> f64 {
        if s.cell == EXIT {
            GOAL_REWARD
        } else {
            0.0
        }
    }
    fn is_goal(&self, s: &Hall) -> bool {
        s.cell == EXIT
    }
}

/// The same world, enumerated for the exact solver and the consistency analysis.
impl FiniteMdp for Corridor {
    type State = Hall;
    type Action = Move;
    fn states(&self) -> Vec<Hall> {
        let doors = [Door::Left, Door::Right];
        (0..=EXIT)
            .flat_map(|cell| doors.map(|exit| Hall { cell, exit }))
            .collect()
    }
    fn actions(&self, s: &Hall) -> Vec<Move> {
        if s.cell == EXIT {
            return vec![];
        }
        vec![
            Move::Forward,
            Move::Open(Door::Left),
            Move::Open(Door::Right),
            Move::Wait,
        ]
    }
    fn outcomes(&self, s: &Hall, a: Move) -> Vec<(Hall, f64)> {
        vec![(next(*s, a), 1.0)]
    }
    fn reward(&self, s: &Hall) -> f64 {
        World::reward(self, s)
    }
    fn is_terminal(&self, s: &Hall) -> bool {
        s.cell == EXIT
    }
}

/// Where the agent looks: the configuration `c` of its sensory-motor system.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Gaze {
    Ahead,
    Sign,
}

/// The agent's perception: it senses the bits `cell_mask` of its cell number (all of them, 7, in
/// this example; `tests/own_task_consistency.rs` blurs it); looking ahead it sees two identical
/// doors, looking at the sign it sees the arrow (if `readable`; a blank sign otherwise).
/// Internal actions: 0 forward, 1 open left, 2 open right (overt); 3 look ahead, 4 look at the
/// sign (perceptual, paper Section 2.3).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Eyes {
    pub(crate) readable: bool,
    pub(crate) cell_mask: u8,
}

impl Eyes {
    /// What an internal state of [`Eyes::perceive`] shows, in words.
    pub(crate) fn describe(&self, s: InternalState) -> String {
        let sees = match (s.0 & 8 != 0, s.0 & 16 != 0) {
            (false, _) => "two alike doors ahead",
            (true, _) if !self.readable => "a blank sign",
            (true, false) => "the sign's arrow: left",
            (true, true) => "the sign's arrow: right",
        };
        format!("cell {}, sees {sees}", s.0 & 7)
    }
}

impl SensoryMotor<Hall> for Eyes {
    type Config = Gaze;
    type External = Move;
    fn n_overt(&self) -> usize {
        3
    }
    fn n_perceptual(&self) -> usize {
        2
    }
    fn action_name(&self, a: InternalAction) -> &'static str {
        [
            "forward",
            "open-left",
            "open-right",
            "look-ahead",
            "look-at-sign",
        ][a.index()]
    }
    fn initial_config(&self, _s: &Hall) -> Gaze {
        Gaze::Ahead
    }
    /// Bits 0–2: the cell; bit 3: looking at the sign; bit 4: the arrow points right.
    fn perceive(&self, s: &Hall, c: &Gaze) -> InternalState {
        let arrow = *c == Gaze::Sign && self.readable && s.exit == Door::Right;
        let cell = u32::from(s.cell & self.cell_mask);
        InternalState(cell | u32::from(*c == Gaze::Sign) << 3 | u32::from(arrow) << 4)
    }
    fn configure(&self, _s: &Hall, a: InternalAction, c: &Gaze) -> Gaze {
        match a.0 {
            3 => Gaze::Ahead,
            4 => Gaze::Sign,
            _ => *c,
        }
    }
    fn motor(&self, a: InternalAction, _c: &Gaze) -> Move {
        match a.0 {
            0 => Move::Forward,
            1 => Move::Open(Door::Left),
            2 => Move::Open(Door::Right),
            _ => Move::Wait, // perceptual actions leave the world as it is
        }
    }
    fn configurations(&self, _s: &Hall) -> Vec<Gaze> {
        vec![Gaze::Ahead, Gaze::Sign]
    }
}

fn main() {
    let gamma = 0.95;
    for readable in [true, false] {
        let eyes = Eyes {
            readable,
            cell_mask: 7,
        };
        let env = Embodied::new(
            Corridor,
            eyes,
            World::reset(&Corridor, &mut Pcg64Mcg::seed_from_u64(0)),
        );
        let checked = check_embodied(&env, &CheckOptions::default()).expect("the contracts hold");
        println!(
            "sign readable = {}: conformance OK ({} states checked)",
            eyes.readable, checked.states_checked
        );
        // Section 3: which internal states are consistent, and does every world state have one?
        let analysis = analyze(&Corridor, &eyes, gamma).expect("solvable");
        for info in &analysis.internal {
            let verdict = if info.consistent {
                "consistent"
            } else {
                "inconsistent"
            };
            let n = info.world_states.len();
            println!(
                "  s' = {:2} ({}): {verdict}, stands for {n} world state(s)",
                info.state.0,
                eyes.describe(info.state)
            );
        }
        let lost = analysis.unrepresentable();
        println!(
            "  every world state has a consistent representation: {}",
            lost.is_empty()
        );
        for i in lost {
            println!("    none for {:?}", analysis.world_states[i]);
        }
    }

    // Learning, with the readable sign: 20 runs x 300 trials each, n_quit = 30. The shortest
    // solution is 4 overt steps (3 forward, open the door the arrow shows).
    let lion = LionParams {
        alpha: 0.1,
        gamma,
        non_lion_error: NonLionError::Own,
        restore_view: RestoreView::LionsView,
        ..LionParams::default()
    };
    let plain = PlainQParams {
        alpha: 0.1,
        gamma,
        ..PlainQParams::default()
    };
    let lion_steps = learn(|n_o, n_p| Lion::new(lion, n_o, n_p).expect("valid"));
    let plain_steps = learn(|n_o, n_p| QLearner::new(plain, n_o, n_p).expect("valid"));
    println!("mean overt steps over the last 100 of 300 trials (20 runs; optimal 4):");
    println!("  lion {lion_steps:.2}, plain Q {plain_steps:.2}");
}

/// Mean overt steps over the last 100 of 300 trials, over 20 seeded runs of fresh learners.
fn learn<L: Learner>(new: impl Fn(usize, usize) -> L) -> f64 {
    let limits = TrialLimits {
        n_quit: 30,
        max_actions: 300,
    };
    let mut rng = Pcg64Mcg::seed_from_u64(17);
    let mut report = TrialReport::default();
    let mut total = 0u64;
    for _ in 0..20 {
        let eyes = Eyes {
            readable: true,
            cell_mask: 7,
        };
        let mut env = Embodied::new(Corridor, eyes, Corridor.reset(&mut rng));
        let mut learner = new(env.n_overt(), env.n_perceptual());
        for trial in 0..300 {
            env.reset(&mut rng);
            learner.run_trial(&mut env, limits, &mut rng, &mut report, TrialMode::Learn);
            if trial >= 200 {
                total += u64::from(report.steps);
            }
        }
    }
    total as f64 / (20.0 * 100.0)
}
