//! The `deictic` command-line program: glue over the library crates (SPEC §9). Exit codes:
//! 0 success, 2 bad input (with a message naming the argument and what is allowed), 1 otherwise.

use anyhow::Result;
use clap::{Parser, Subcommand};
use deictic_blocks::{parse_green_task_pile, BlockId, BlocksTask, Object, Scene};
use deictic_experiments::view;
use deictic_perception::{optimal_plan, Bindings, Embodied, Environment, Figure3, SensoryMotor};
use std::process::ExitCode;

/// Learning to perceive and act: the deictic blocks world of Whitehead & Ballard (1991).
#[derive(Parser)]
#[command(name = "deictic", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Draw a pile with its markers and decode the 20 input bits of Figure 3.
    Show {
        /// The pile: stacks separated by spaces, each bottom to top in r, g, b (e.g. "gr b").
        pile: String,
        /// Bind the action marker (+): `table`, or STACK:HEIGHT (0-based, left to right, bottom up).
        #[arg(long, default_value = "table")]
        action: String,
        /// Bind the attention marker (*): `table`, or STACK:HEIGHT.
        #[arg(long, default_value = "table")]
        attention: String,
    },
    /// Print a shortest overt-action plan that gets the green block in hand; the last line is
    /// optimal_steps=N.
    Solve {
        /// The pile: stacks separated by spaces, each bottom to top in r, g, b (e.g. "gr b").
        pile: String,
    },
}

/// A user error: printed with its message, exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct BadInput(String);

fn parse_pile_arg(text: &str) -> Result<Scene> {
    parse_green_task_pile(text).map_err(|e| BadInput(format!("invalid PILE {text:?}: {e}")).into())
}

fn parse_object(scene: &Scene, flag: &str, text: &str) -> Result<Object> {
    if text == "table" {
        return Ok(Object::Table);
    }
    let bad = || {
        BadInput(format!(
            "invalid --{flag} {text:?}: allowed are `table` or STACK:HEIGHT naming a block of the pile \
             (0-based; this pile has {} stacks)",
            scene.stacks().len()
        ))
    };
    let (s, h) = text.split_once(':').ok_or_else(bad)?;
    let (s, h): (usize, usize) = (s.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    let block: BlockId = *scene
        .stacks()
        .get(s)
        .and_then(|stack| stack.get(h))
        .ok_or_else(bad)?;
    Ok(Object::Block(block))
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Show {
            pile,
            action,
            attention,
        } => {
            let scene = parse_pile_arg(&pile)?;
            let bindings = Bindings {
                action: parse_object(&scene, "action", &action)?,
                attention: parse_object(&scene, "attention", &attention)?,
            };
            print!("{}", view::show(&scene, &bindings));
        }
        Command::Solve { pile } => {
            let scene = parse_pile_arg(&pile)?;
            let task = BlocksTask::default();
            let sm = Figure3::default();
            let plan = optimal_plan(&task, &sm, &scene, 5_000_000)?;
            let mut env = Embodied::new(task, sm, scene);
            let mut rng = <rand_pcg::Pcg64Mcg as rand::SeedableRng>::seed_from_u64(0);
            println!("start: {}", env.state());
            print!("{}", view::draw_scene(env.state(), env.config()));
            for (i, &a) in plan.actions.iter().enumerate() {
                env.act(a, &mut rng);
                println!(
                    "step {}: {:<18} -> {}",
                    i + 1,
                    env.sensory_motor().action_name(a),
                    env.state()
                );
            }
            println!("optimal_steps={}", plan.steps());
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            if e.downcast_ref::<BadInput>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
