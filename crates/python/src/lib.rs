//! `deictic._deictic`: the native half of the `deictic` Python package. It holds the environments
//! ([`Env`], one; [`VecEnv`], N stepped per call), the experiment runner ([`run`]) and the exact
//! consistency analysis ([`consistency`]). The Python half (`python/deictic/`) wraps them in
//! Gymnasium's classes and NumPy arrays; arrays cross the boundary as `bytes`/`bytearray` buffers
//! (`numpy.frombuffer` on the Python side), which the stable ABI (abi3) allows.

mod config;
mod env;

use crate::config::{base_config, value_error, with_overrides};
use crate::env::{
    draw, marker_place, notation, write_bits, BlocksCore, ChainCore, Core, Step, BITS,
};
use deictic_experiments::config::{ExperimentConfig, LearnerConfig, TaskConfig};
use deictic_experiments::labels::DecisionLabels;
use deictic_experiments::records::{
    EvaluationRecord, TrialRecord, EVALUATION_HEADER, TRIAL_HEADER,
};
use deictic_experiments::runner::{
    optimal_steps as runner_optimal_steps, run_blocks_run_records, run_chain_run_until,
    BlocksRecords, BlocksRun,
};
use deictic_mdp::Chain;
use deictic_perception::consistency::{analyze, ConsistencyAnalysis};
use deictic_perception::marked::{AttentionView, MarkedBlocks};
use deictic_perception::{AliasedChain, Figure3, Figure3Config, InternalAction, SensoryMotor};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyBytes, PyDict};
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Duration;

/// The config of an environment: `source` (a named experiment, a TOML file or TOML text; the
/// default is `lion` for the blocks task and `chain-fixed` for the chain) with the keyword
/// overrides (dotted TOML paths) merged in, checked, and of the task `kind`.
fn env_config(
    kind: &str,
    source: Option<&str>,
    overrides: &Bound<'_, PyDict>,
) -> PyResult<ExperimentConfig> {
    let default = match kind {
        "blocks" => "lion",
        "chain" => "chain-fixed",
        _ => {
            return Err(PyValueError::new_err(format!(
                "kind = {kind:?}: must be \"blocks\" or \"chain\""
            )))
        }
    };
    let mut base = base_config(source.unwrap_or(default))?;
    let is_blocks = matches!(base.task, TaskConfig::Blocks { .. });
    // An environment has no learner: the config's own would only be checked against the task's
    // limits (a lion's cycle longer than `max_actions`), so on the blocks task the random agent
    // stands in for it. A chain experiment must keep a learner with values, so there the
    // config's own stays.
    if is_blocks {
        base.learner = LearnerConfig::Random;
    }
    if is_blocks != (kind == "blocks") {
        return Err(PyValueError::new_err(format!(
            "config = {:?}: its task is {}, this environment needs a {kind} task",
            source.unwrap_or(default),
            if is_blocks { "blocks" } else { "chain" },
        )));
    }
    // A generator given as a table with its kind replaces the config's (its fields depend on
    // its kind).
    let config = with_overrides(&base, overrides)?;
    if let TaskConfig::Chain { reveal: true, .. } = config.task {
        return Err(PyValueError::new_err(
            "task.reveal = true: the Python chain environment offers the overt actions a_l and \
             a_r only; the look (docs/model.md section 8b) is not offered through Python yet",
        ));
    }
    Ok(config)
}

fn core_of(config: ExperimentConfig) -> Core {
    match config.task {
        TaskConfig::Blocks { .. } => {
            Core::Blocks(Box::new(BlocksCore::new(config).expect("a blocks config")))
        }
        TaskConfig::Chain { .. } => Core::Chain(ChainCore::new(&config).expect("a chain config")),
    }
}

fn check_action(action: i64, n: usize) -> PyResult<u8> {
    if (0..n as i64).contains(&action) {
        Ok(action as u8)
    } else {
        Err(PyValueError::new_err(format!(
            "action = {action}: must be an integer in 0..{n} (0..{} overt{})",
            if n == 2 { 2 } else { 8 },
            if n == 2 { "" } else { ", 8..14 perceptual" }
        )))
    }
}

/// One environment: the blocks task through Figure 3, or the chain.
#[pyclass(module = "deictic._deictic")]
pub struct Env {
    core: Core,
    config: ExperimentConfig,
}

#[pymethods]
impl Env {
    /// `Env(kind, config, overrides)`: `kind` is "blocks" or "chain"; `config` a named
    /// experiment, TOML file or TOML text (None: the default); `overrides` a dict of dotted TOML
    /// paths to values. Bad values raise ValueError naming the field.
    #[new]
    #[pyo3(signature = (kind, config, overrides))]
    fn new(kind: &str, config: Option<&str>, overrides: &Bound<'_, PyDict>) -> PyResult<Self> {
        let config = env_config(kind, config, overrides)?;
        Ok(Self {
            core: core_of(config.clone()),
            config,
        })
    }

    /// The checked config as TOML.
    fn config_toml(&self) -> PyResult<String> {
        self.config.to_toml().map_err(value_error)
    }

    /// Number of internal actions.
    #[getter]
    fn n_actions(&self) -> usize {
        self.core.n_actions()
    }

    /// The largest pile's block count (blocks), or the chain's length.
    #[getter]
    fn size(&self) -> usize {
        match &self.core {
            Core::Blocks(b) => b.max_blocks,
            Core::Chain(c) => c.length as usize,
        }
    }

    /// Starts a trial; with `seed`, as run `run` of master seed `seed` (see the Python docs).
    /// Returns the internal state.
    #[pyo3(signature = (seed=None, run=0))]
    fn reset(&mut self, seed: Option<u64>, run: u32) -> PyResult<u32> {
        let seed = seed.map(check_seed).transpose()?;
        Ok(self.core.reset(seed.map(|s| (s, run))))
    }

    /// Executes an internal action: `(state, reward, terminated, truncated, overt)`.
    fn step(&mut self, action: i64) -> PyResult<(u32, f64, bool, bool, bool)> {
        let a = check_action(action, self.core.n_actions())?;
        let s = self.core.step(a);
        Ok((s.state, s.reward, s.terminated, s.truncated, s.overt))
    }

    /// The 20 input bits of an internal state as 0/1 bytes.
    #[staticmethod]
    fn bits(py: Python<'_>, state: u32) -> Bound<'_, PyByteArray> {
        let mut out = [0u8; BITS];
        write_bits(state, &mut out);
        PyByteArray::new(py, &out)
    }

    /// Bit `a` set if action `a` would change the world state or a marker binding now.
    fn effective_mask(&self) -> u16 {
        self.core.effective_mask()
    }

    /// `(overt actions, all actions)` of the current trial.
    fn counts(&self) -> (u32, u32) {
        self.core.counts()
    }

    /// The true state. Blocks: `(grid, hand, action, attention)` with `grid` the size × size
    /// color codes (0 empty, 1 red, 2 green, 3 blue) by stack (row) and height (column), `hand`
    /// the held block's color code, and each marker as `[0, 0]` table, `[1, 0]` held block,
    /// `[2 + stack, height]`. Chain: the world state's index.
    fn full<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match &self.core {
            Core::Blocks(b) => {
                let n = b.max_blocks;
                let scene = b.scene();
                let mut grid = vec![0u8; n * n];
                let code = |c: deictic_blocks::Color| 1 + c as u8;
                for (i, stack) in scene.stacks().iter().enumerate().take(n) {
                    for (h, &block) in stack.iter().enumerate().take(n) {
                        grid[i * n + h] = code(scene.color(block));
                    }
                }
                let hand = scene.held().map_or(0, |h| code(scene.color(h)));
                let c = b.bindings();
                let action = marker_place(scene, c.action);
                let attention = marker_place(scene, c.attention);
                Ok((PyBytes::new(py, &grid), hand, action, attention)
                    .into_pyobject(py)?
                    .into_any())
            }
            Core::Chain(c) => Ok(c.world_state().into_pyobject(py)?.into_any()),
        }
    }

    /// The current world state drawn with its markers, as `deictic show` draws it (blocks), or
    /// the chain with the agent's place marked.
    fn render(&self) -> String {
        match &self.core {
            Core::Blocks(b) => draw(b.scene(), b.bindings()),
            Core::Chain(c) => {
                let s = c.world_state();
                let mut out: Vec<String> = (0..=c.length)
                    .map(|k| {
                        let name = if k == c.length {
                            "g".to_string()
                        } else {
                            format!("s{k}")
                        };
                        if k == s {
                            format!("[{name}]")
                        } else {
                            name
                        }
                    })
                    .collect();
                out.push(String::new());
                out.join(" ").trim_end().to_string() + "\n"
            }
        }
    }

    /// The pile in pile notation (blocks; the chain's state as `sK` or `g`).
    fn pile(&self) -> String {
        match &self.core {
            Core::Blocks(b) => notation(b.scene()),
            Core::Chain(c) if c.world_state() == c.length => "g".to_string(),
            Core::Chain(c) => format!("s{}", c.world_state()),
        }
    }

    /// The difficulty class of the world state under the task's goal (0 easy … 3 most
    /// difficult, 3 also in a goal state, as the runner labels it); the chain's distance to the
    /// goal.
    fn difficulty_class(&self) -> u8 {
        match &self.core {
            Core::Blocks(b) => {
                let TaskConfig::Blocks { goal, .. } = b.config().task else {
                    unreachable!("a blocks core has a blocks config")
                };
                goal.class(b.scene()).map_or(3, |c| c.index() as u8)
            }
            Core::Chain(c) => c.length - c.world_state(),
        }
    }

    /// The optimal overt steps from the current world state with the markers at their start
    /// bindings (after a reset: the instance's optimum, as the runner records it; 0 if the
    /// search limit is hit). The chain: the distance to the goal.
    fn optimal_steps(&self, py: Python<'_>) -> u32 {
        match &self.core {
            Core::Blocks(b) => {
                let TaskConfig::Blocks {
                    generator,
                    goal,
                    goal_reward,
                    ..
                } = b.config().task
                else {
                    unreachable!("a blocks core has a blocks config")
                };
                let task = deictic_blocks::BlocksTask {
                    generator,
                    goal,
                    goal_reward,
                    ..Default::default()
                };
                let (sm, scene) = (*b.system(), b.scene().clone());
                py.allow_threads(move || runner_optimal_steps(&task, &sm, &scene))
            }
            Core::Chain(c) => (c.length - c.world_state()) as u32,
        }
    }
}

/// N environments of one config, stepped together; env i is run `run_offset + i`.
#[pyclass(module = "deictic._deictic")]
pub struct VecEnv {
    cores: Vec<Core>,
    needs_reset: Vec<bool>,
    masks: bool,
    n_actions: usize,
}

/// Appends a step's numbers to the output buffers.
struct Out {
    obs: Vec<u8>,
    reward: Vec<u8>,
    terminated: Vec<u8>,
    truncated: Vec<u8>,
    overt: Vec<u8>,
    mask: Vec<u8>,
}

impl Out {
    fn new(n: usize, obs_width: usize, masks: usize) -> Self {
        Self {
            obs: vec![0; n * obs_width],
            reward: vec![0; n * 8],
            terminated: vec![0; n],
            truncated: vec![0; n],
            overt: vec![0; n],
            mask: vec![0; n * masks],
        }
    }
}

impl VecEnv {
    fn obs_width(&self) -> usize {
        match self.cores.first() {
            Some(Core::Blocks(_)) => BITS,
            _ => 8,
        }
    }

    fn write_obs(core: &Core, state: u32, out: &mut [u8]) {
        match core {
            Core::Blocks(_) => write_bits(state, out),
            Core::Chain(_) => out.copy_from_slice(&(state as i64).to_le_bytes()),
        }
    }

    fn write_mask(&self, out: &mut Out) {
        if !self.masks {
            return;
        }
        let k = self.n_actions;
        for (i, core) in self.cores.iter().enumerate() {
            let m = core.effective_mask();
            for a in 0..k {
                out.mask[i * k + a] = (m >> a & 1) as u8;
            }
        }
    }

    fn pack<'py>(&self, py: Python<'py>, out: Out) -> PyResult<Bound<'py, PyAny>> {
        Ok((
            PyByteArray::new(py, &out.obs),
            PyByteArray::new(py, &out.reward),
            PyByteArray::new(py, &out.terminated),
            PyByteArray::new(py, &out.truncated),
            PyByteArray::new(py, &out.overt),
            PyByteArray::new(py, &out.mask),
        )
            .into_pyobject(py)?
            .into_any())
    }
}

#[pymethods]
impl VecEnv {
    /// `VecEnv(kind, config, overrides, n, masks)`: as `Env`, n copies; `masks` computes the
    /// effective-action masks on every step.
    #[new]
    #[pyo3(signature = (kind, config, overrides, n, masks=false))]
    fn new(
        kind: &str,
        config: Option<&str>,
        overrides: &Bound<'_, PyDict>,
        n: usize,
        masks: bool,
    ) -> PyResult<Self> {
        if n == 0 || n > 1 << 20 {
            return Err(PyValueError::new_err(format!(
                "num_envs = {n}: must be in 1..=1048576"
            )));
        }
        let config = env_config(kind, config, overrides)?;
        let cores: Vec<Core> = (0..n).map(|_| core_of(config.clone())).collect();
        let n_actions = cores[0].n_actions();
        Ok(Self {
            cores,
            needs_reset: vec![false; n],
            masks,
            n_actions,
        })
    }

    /// Resets every environment; env i restarts as run `run_offset + i` of seed `seeds[i]` when
    /// seeds are given. Returns the output buffers (rewards 0, flags 0).
    #[pyo3(signature = (seeds=None, run_offset=0))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Option<Vec<u64>>,
        run_offset: u32,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.cores.len();
        if let Some(s) = &seeds {
            for &seed in s {
                check_seed(seed)?;
            }
            if s.len() != n {
                return Err(PyValueError::new_err(format!(
                    "seed: a list of {} seeds for {n} environments; give one seed or {n}",
                    s.len()
                )));
            }
        }
        let width = self.obs_width();
        let mut out = Out::new(n, width, if self.masks { self.n_actions } else { 0 });
        for (i, core) in self.cores.iter_mut().enumerate() {
            let seed = seeds.as_ref().map(|s| (s[i], run_offset + i as u32));
            let state = core.reset(seed);
            Self::write_obs(core, state, &mut out.obs[i * width..(i + 1) * width]);
        }
        self.needs_reset.iter_mut().for_each(|r| *r = false);
        self.write_mask(&mut out);
        self.pack(py, out)
    }

    /// Steps every environment with `actions` (little-endian int64, one per environment). An
    /// environment whose trial ended on the previous step is reset instead (Gymnasium's
    /// next-step autoreset): its action is ignored, its reward is 0 and its flags are 0.
    fn step<'py>(&mut self, py: Python<'py>, actions: &[u8]) -> PyResult<Bound<'py, PyAny>> {
        let n = self.cores.len();
        if actions.len() != 8 * n {
            return Err(PyValueError::new_err(format!(
                "actions: {} values for {n} environments",
                actions.len() / 8
            )));
        }
        let k = self.n_actions;
        let acts: Vec<i64> = actions
            .chunks_exact(8)
            .map(|c| i64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        if let Some(&bad) = acts.iter().find(|&&a| !(0..k as i64).contains(&a)) {
            check_action(bad, k)?;
        }
        let width = self.obs_width();
        let mut out = Out::new(n, width, if self.masks { k } else { 0 });
        let cores = &mut self.cores;
        let needs_reset = &mut self.needs_reset;
        py.allow_threads(|| {
            for (i, (core, reset)) in cores.iter_mut().zip(needs_reset.iter_mut()).enumerate() {
                let s = if *reset {
                    *reset = false;
                    Step {
                        state: core.reset(None),
                        ..Step::default()
                    }
                } else {
                    let s = core.step(acts[i] as u8);
                    *reset = s.terminated || s.truncated;
                    s
                };
                Self::write_obs(core, s.state, &mut out.obs[i * width..(i + 1) * width]);
                out.reward[i * 8..i * 8 + 8].copy_from_slice(&s.reward.to_le_bytes());
                out.terminated[i] = s.terminated as u8;
                out.truncated[i] = s.truncated as u8;
                out.overt[i] = s.overt as u8;
            }
        });
        self.write_mask(&mut out);
        self.pack(py, out)
    }

    /// The pile notation of every environment.
    fn piles(&self) -> Vec<String> {
        self.cores
            .iter()
            .map(|c| match c {
                Core::Blocks(b) => notation(b.scene()),
                Core::Chain(c) => format!("s{}", c.world_state()),
            })
            .collect()
    }

    /// `(overt actions, all actions)` of every environment's current trial.
    fn counts(&self) -> Vec<(u32, u32)> {
        self.cores.iter().map(Core::counts).collect()
    }
}

/// The piles of trials `0..trials` of run `run` as the runner starts them
/// (`BlocksRun::new(config, run)`, then `BlocksRun::next_trial` per trial), in pile notation, with
/// their difficulty classes and optimal steps: the reference the seeded-reset test compares with.
#[pyfunction]
#[pyo3(signature = (config, run, trials, seed=None))]
fn runner_piles(
    config: &str,
    run: u32,
    trials: u32,
    seed: Option<u64>,
) -> PyResult<Vec<(String, u8, u32)>> {
    let mut config = base_config(config)?;
    if let Some(seed) = seed {
        config.seed = check_seed(seed)?;
    }
    let config = config
        .check()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let mut start = BlocksRun::new(&config, run)
        .map_err(|_| PyValueError::new_err("config: runner_piles needs a blocks task"))?;
    Ok((0..trials)
        .map(|_| {
            let (class, optimal) = start.next_trial();
            (start.env.state().to_string(), class.index() as u8, optimal)
        })
        .collect())
}

/// One column of records: `(name, NumPy dtype, shape, little-endian bytes)`.
type Column<B> = (String, String, Vec<usize>, B);

/// A field of a trial record.
type Field = fn(&TrialRecord) -> u32;

/// Little-endian bytes of a column of u32.
fn column_u32(values: impl Iterator<Item = u32>) -> Vec<u8> {
    values.flat_map(u32::to_le_bytes).collect()
}

/// The column `name` of `records` (a field of a trial or evaluation record, read by `get`), in
/// the NumPy dtype the CSV's column has: `class` as u1, `solved` as bool, the rest as `<u4`.
fn record_column<R>(records: &[R], name: &str, get: impl Fn(&R) -> u32) -> Column<Vec<u8>> {
    let (dtype, bytes) = match name {
        "class" => ("u1", records.iter().map(|r| get(r) as u8).collect()),
        "solved" => ("?", records.iter().map(|r| get(r) as u8).collect()),
        _ => ("<u4", column_u32(records.iter().map(get))),
    };
    (
        name.to_string(),
        dtype.to_string(),
        vec![records.len()],
        bytes,
    )
}

/// `per_run(r, stop)` for every run `r` in `0..runs` on `threads` worker threads, in run order
/// (each run has its own generators, so the thread count changes nothing). Meanwhile this thread
/// checks Python's signals every 50 ms with the GIL released between checks: Ctrl-C sets `stop`,
/// which the runner reads before each trial, waits for the workers and raises
/// `KeyboardInterrupt`. `per_run` gives `None` once it has seen `stop`.
fn runs_interruptible<T: Send>(
    py: Python<'_>,
    runs: u32,
    threads: usize,
    per_run: impl Fn(u32, &AtomicBool) -> Option<T> + Sync,
) -> PyResult<Vec<T>> {
    let stop = AtomicBool::new(false);
    let next = AtomicU32::new(0);
    let results: Vec<Mutex<Option<T>>> = (0..runs).map(|_| Mutex::new(None)).collect();
    let workers = threads.clamp(1, runs.max(1) as usize);
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                scope.spawn(|| loop {
                    let r = next.fetch_add(1, Ordering::Relaxed);
                    if r >= runs || stop.load(Ordering::Relaxed) {
                        break;
                    }
                    match per_run(r, &stop) {
                        Some(t) => {
                            *results[r as usize].lock().expect("no worker panicked") = Some(t)
                        }
                        None => break,
                    }
                })
            })
            .collect();
        while !handles.iter().all(|h| h.is_finished()) {
            py.allow_threads(|| std::thread::sleep(Duration::from_millis(50)));
            if let Err(interrupt) = py.check_signals() {
                stop.store(true, Ordering::Relaxed);
                for h in handles {
                    let _ = h.join();
                }
                return Err(interrupt);
            }
        }
        for h in handles {
            if let Err(panic) = h.join() {
                std::panic::resume_unwind(panic);
            }
        }
        Ok(())
    })?;
    Ok(results
        .into_iter()
        .map(|m| {
            m.into_inner()
                .expect("no worker panicked")
                .expect("every run finished")
        })
        .collect())
}

/// The columns of `evaluation.csv`, in [`EVALUATION_HEADER`]'s order.
fn evaluation_columns(records: &[EvaluationRecord]) -> Vec<Column<Vec<u8>>> {
    let fields: [fn(&EvaluationRecord) -> u32; 8] = [
        |r| r.run,
        |r| r.after,
        |r| r.trial,
        |r| r.class.index() as u32,
        |r| r.steps,
        |r| r.solved as u32,
        |r| r.optimal_steps,
        |r| r.perceptual_actions,
    ];
    EVALUATION_HEADER
        .iter()
        .zip(fields)
        .map(|(&name, get)| record_column(records, name, get))
        .collect()
}

/// Columns as Python objects: the bytes in a `bytearray`, so that the NumPy arrays over them are
/// writable.
fn to_python<'py>(
    py: Python<'py>,
    cols: Vec<Column<Vec<u8>>>,
) -> Vec<Column<Bound<'py, PyByteArray>>> {
    cols.into_iter()
        .map(|(name, dtype, shape, bytes)| (name, dtype, shape, PyByteArray::new(py, &bytes)))
        .collect()
}

/// The checked config as TOML, the records as columns (a list of `(name, dtype, shape,
/// bytearray)`) and, for a blocks config with `[evaluation]`, the evaluation trials' columns
/// (else an empty list).
type RunColumns<'py> = (
    String,
    Vec<Column<Bound<'py, PyByteArray>>>,
    Vec<Column<Bound<'py, PyByteArray>>>,
);

/// Runs an experiment and returns its records as columns ([`RunColumns`]). See `deictic.run`.
#[pyfunction]
#[pyo3(signature = (config, overrides, threads=None))]
fn run_experiment<'py>(
    py: Python<'py>,
    config: &str,
    overrides: &Bound<'py, PyDict>,
    threads: Option<usize>,
) -> PyResult<RunColumns<'py>> {
    let config = with_overrides(&base_config(config)?, overrides)?
        .check()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let threads = match threads {
        Some(0) => {
            return Err(PyValueError::new_err(
                "threads = 0: must be at least 1 (None: every core)",
            ))
        }
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let progress = AtomicU64::new(0);
    let mut cols: Vec<Column<Vec<u8>>> = Vec::new();
    let mut evaluation_cols = Vec::new();
    match config.task {
        TaskConfig::Blocks { .. } => {
            // The exact analysis behind the labels runs without the GIL, as the runs do.
            let labels = py.allow_threads(|| DecisionLabels::for_task(&config.task));
            let per_run: Vec<BlocksRecords> =
                runs_interruptible(py, config.runs, threads, |run, stop| {
                    run_blocks_run_records(&config, run, labels.as_ref(), &progress, stop)
                        .expect("a blocks task")
                })?;
            if config.evaluation.is_some() {
                let evaluation: Vec<EvaluationRecord> = per_run
                    .iter()
                    .flat_map(|r| r.evaluation.iter().cloned())
                    .collect();
                evaluation_cols = evaluation_columns(&evaluation);
            }
            let records: Vec<TrialRecord> = per_run.into_iter().flat_map(|r| r.trials).collect();
            let n = records.len();
            let heads: [(&str, Field); 7] = [
                ("run", |r| r.run),
                ("trial", |r| r.trial),
                ("class", |r| r.class.index() as u32),
                ("steps", |r| r.steps),
                ("solved", |r| r.solved as u32),
                ("optimal_steps", |r| r.optimal_steps),
                ("perceptual_actions", |r| r.perceptual_actions),
            ];
            for (name, get) in heads {
                cols.push(record_column(&records, name, get));
            }
            // The counts by class, in TRIAL_HEADER's order (columns 7..27).
            let arrays: [fn(&TrialRecord) -> [u32; 4]; 5] = [
                |r| r.updates,
                |r| r.overestimates,
                |r| r.suppressions,
                |r| r.labelled,
                |r| r.inconsistent,
            ];
            for (k, get) in arrays.iter().enumerate() {
                for c in 0..4 {
                    let name = TRIAL_HEADER[7 + 4 * k + c];
                    cols.push((
                        name.into(),
                        "<u4".into(),
                        vec![n],
                        column_u32(records.iter().map(|r| get(r)[c])),
                    ));
                }
            }
        }
        TaskConfig::Chain { length, .. } => {
            let records: Vec<_> = runs_interruptible(py, config.runs, threads, |run, stop| {
                run_chain_run_until(&config, run, &progress, stop).expect("a chain task")
            })?
            .into_iter()
            .flatten()
            .collect();
            let n = records.len();
            let l = length as usize;
            cols.push((
                "run".into(),
                "<u4".into(),
                vec![n],
                column_u32(records.iter().map(|r| r.run)),
            ));
            cols.push((
                "trial".into(),
                "<u4".into(),
                vec![n],
                column_u32(records.iter().map(|r| r.trial)),
            ));
            cols.push((
                "steps".into(),
                "<u4".into(),
                vec![n],
                column_u32(records.iter().map(|r| r.steps)),
            ));
            cols.push((
                "values".into(),
                "<f8".into(),
                vec![n, l],
                records
                    .iter()
                    .flat_map(|r| r.values.iter().flat_map(|v| v.to_le_bytes()))
                    .collect(),
            ));
            cols.push((
                "greedy".into(),
                "u1".into(),
                vec![n, l],
                records.iter().flat_map(|r| r.greedy.clone()).collect(),
            ));
        }
    }
    Ok((
        config.to_toml(),
        to_python(py, cols),
        to_python(py, evaluation_cols),
    ))
}

/// One decision of the analysis: `(internal state, action, q_min, q_max, consistent,
/// always_optimal, ideal)`.
type Decision = (u32, u8, f64, f64, bool, bool, f64);
/// One internal state: `(state, world states, pairs, consistent)`.
type Internal = (u32, usize, usize, bool);

/// The analysis as plain rows: world states (as text), whether each has a consistent view,
/// internal states, decisions.
fn flatten<S: std::fmt::Debug>(
    a: &ConsistencyAnalysis<S>,
    show: impl Fn(&S) -> String,
) -> (Vec<String>, Vec<bool>, Vec<Internal>, Vec<Decision>) {
    let unrepresentable = a.unrepresentable();
    let world: Vec<String> = a.world_states.iter().map(show).collect();
    let representable = (0..world.len())
        .map(|i| !unrepresentable.contains(&i))
        .collect();
    let internal = a
        .internal
        .iter()
        .map(|i| (i.state.0, i.world_states.len(), i.n_pairs, i.consistent))
        .collect();
    let decisions = a
        .internal
        .iter()
        .flat_map(|i| {
            i.decisions.iter().map(move |d| {
                (
                    i.state.0,
                    d.action.0,
                    d.q_min,
                    d.q_max,
                    d.consistent,
                    d.always_optimal,
                    d.ideal,
                )
            })
        })
        .collect();
    (world, representable, internal, decisions)
}

/// The exact consistency analysis of Section 3 (`deictic_perception::consistency::analyze`):
/// `task` is "chain" (Figure 5, aliased), "chain-transparent" or "blocks" (the blocks task of
/// `n_blocks` blocks as `MarkedBlocks`, Figure 3 choices from `perception`, a TOML table's text).
/// Returns `(world states, representable, internal states, decisions, action names)`.
#[pyfunction]
#[pyo3(signature = (task, n_blocks, perception, gamma, goal_reward))]
#[allow(clippy::type_complexity)]
fn consistency_analysis(
    py: Python<'_>,
    task: &str,
    n_blocks: u16,
    perception: &str,
    gamma: f64,
    goal_reward: f64,
) -> PyResult<(
    Vec<String>,
    Vec<bool>,
    Vec<Internal>,
    Vec<Decision>,
    Vec<&'static str>,
)> {
    if !(0.0..1.0).contains(&gamma) {
        return Err(PyValueError::new_err(format!(
            "gamma = {gamma}: must be in [0, 1)"
        )));
    }
    if !(goal_reward.is_finite() && goal_reward > 0.0) {
        return Err(PyValueError::new_err(format!(
            "goal_reward = {goal_reward}: must be a finite number > 0"
        )));
    }
    let failed = |e: deictic_perception::consistency::ConsistencyError| {
        PyValueError::new_err(format!("task = {task:?}: {e}"))
    };
    match task {
        "chain" | "chain-transparent" => {
            let perception = if task == "chain" {
                AliasedChain::paper()
            } else {
                AliasedChain::identity(7)
            };
            let names = (0..2)
                .map(|a| perception.action_name(InternalAction(a)))
                .collect();
            let chain = Chain::new(7, goal_reward);
            let a = py
                .allow_threads(|| analyze(&chain, &perception, gamma))
                .map_err(failed)?;
            let (w, r, i, d) = flatten(&a, |s| {
                if s.0 == 7 {
                    "g".into()
                } else {
                    format!("s{}", s.0)
                }
            });
            Ok((w, r, i, d, names))
        }
        "blocks" => {
            if !(1..=6).contains(&n_blocks) {
                return Err(PyValueError::new_err(format!(
                    "n_blocks = {n_blocks}: must be in 1..=6"
                )));
            }
            let config: Figure3Config = toml::from_str(perception)
                .map_err(|e| PyValueError::new_err(format!("perception: {}", e.message())))?;
            let system = Figure3::new(config);
            let names = (0..8)
                .map(|a| system.action_name(InternalAction(a)))
                .collect();
            let a = py
                .allow_threads(|| {
                    let mdp = MarkedBlocks::new(n_blocks, config, goal_reward);
                    analyze(&mdp, &AttentionView { system }, gamma)
                })
                .map_err(failed)?;
            let (w, r, i, d) = flatten(&a, |s| {
                let marker = match s.action {
                    deictic_blocks::Object::Table => "table".to_string(),
                    deictic_blocks::Object::Block(b) => match s.scene.position(b) {
                        Some((stack, height)) => format!("{stack}:{height}"),
                        None => "hand".to_string(),
                    },
                };
                format!("{} +{marker}", s.scene)
            });
            Ok((w, r, i, d, names))
        }
        _ => Err(PyValueError::new_err(format!(
            "task = {task:?}: must be \"chain\", \"chain-transparent\" or \"blocks\""
        ))),
    }
}

/// The named experiments: `(name, description)`.
#[pyfunction]
fn experiments() -> Vec<(String, String)> {
    deictic_experiments::config::named_experiments()
        .into_iter()
        .map(|c| (c.name, c.description))
        .collect()
}

/// The config of a named experiment, a TOML file or TOML text, with overrides, as TOML.
#[pyfunction]
fn config_toml(config: &str, overrides: &Bound<'_, PyDict>) -> PyResult<String> {
    with_overrides(&base_config(config)?, overrides)?
        .to_toml()
        .map_err(value_error)
}

/// The names of the 14 Figure 3 internal actions, by index (docs/model.md section 4.1).
#[pyfunction]
fn action_names() -> Vec<&'static str> {
    let sm = Figure3::default();
    (0..14).map(|a| sm.action_name(InternalAction(a))).collect()
}

/// The native module.
#[pymodule]
fn _deictic(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Env>()?;
    m.add_class::<VecEnv>()?;
    m.add_function(wrap_pyfunction!(runner_piles, m)?)?;
    m.add_function(wrap_pyfunction!(run_experiment, m)?)?;
    m.add_function(wrap_pyfunction!(consistency_analysis, m)?)?;
    m.add_function(wrap_pyfunction!(experiments, m)?)?;
    m.add_function(wrap_pyfunction!(config_toml, m)?)?;
    m.add_function(wrap_pyfunction!(action_names, m)?)?;
    Ok(())
}

/// A master seed as the configs allow it (at most `MAX_SEED` = 2^63 − 1, so that it is written to
/// TOML as an integer), or a `ValueError` naming the field.
fn check_seed(seed: u64) -> PyResult<u64> {
    if seed > deictic_experiments::config::MAX_SEED {
        return Err(PyValueError::new_err(format!(
            "seed = {seed}: must be at most {} (2^63 - 1)",
            deictic_experiments::config::MAX_SEED
        )));
    }
    Ok(seed)
}
