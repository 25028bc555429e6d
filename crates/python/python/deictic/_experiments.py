"""`deictic.run` (the experiment runner of `deictic run`, records as NumPy columns) and
`deictic.consistency` (the exact consistency analysis of Section 3), both running in Rust with the
GIL released."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _deictic
from ._config import check_config_source, check_overrides, is_integer, plain

#: Most worker threads `deictic.run` takes (as `deictic run --threads`).
MAX_THREADS = 1024


def experiments() -> dict[str, str]:
    """The named experiments (`deictic list`): name -> one-line description."""
    return dict(_deictic.experiments())


def _int_override(name: str, value: Any) -> Any:
    if value is None:
        return None
    if not is_integer(value):
        raise ValueError(f"{name} = {value!r}: must be an integer")
    return int(value)


def config_toml(config: Any, **overrides: Any) -> str:
    """The checked config (a named experiment, a TOML file's path or TOML text) with `overrides`
    (dotted TOML paths, e.g. `{"learner.alpha": 0.2}` passed as `**{...}`), as TOML: what
    `deictic run NAME --dump-config` prints."""
    source = check_config_source(config)
    if source is None:
        raise ValueError("config = None: must be a named experiment, a TOML file's path or TOML text")
    return _deictic.config_toml(source, check_overrides(overrides))


def run(
    config: Any,
    *,
    runs: int | None = None,
    trials: int | None = None,
    seed: int | None = None,
    threads: int | None = None,
    overrides: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Runs an experiment as `deictic run` does and returns its per-trial records as a dict of
    NumPy columns, one element per (run, trial) in run order.

    `config` is a named experiment (`deictic.experiments()`), a TOML file's path or TOML text;
    `runs`, `trials` and `seed` override it as `--runs`, `--trials` and `--seed` do; `overrides`
    sets any other field by its dotted TOML path (e.g. `{"learner.alpha": 0.2}`): a table value
    that names its `kind` replaces the table (`{"learner": {"kind": "random"}}`), one without
    changes the fields it names, and a `kind` of its own (`{"learner.kind": "sarsa-lambda"}`)
    that differs from the table's starts the table afresh, so the old kind's fields are not kept; `threads` (default: every
    core) does not change the records.

    Blocks experiments give the columns of `trials.csv` (`run`, `trial`, `class`, `steps`,
    `solved`, `optimal_steps`, `perceptual_actions`, `updates_easy`, ...); chain experiments give
    `run`, `trial`, `steps`, `values` (shape (n, length): V_I along the optimal trajectory) and
    `greedy` (the greedy action there). The checked config is under the key `"config"` as TOML.
    A blocks config with an `[evaluation]` table (e.g. `lion-evaluated`) adds the key
    `"evaluation"`: a dict of the columns of `evaluation.csv` (`run`, `after`, `trial`, `class`,
    `steps`, `solved`, `optimal_steps`, `perceptual_actions`), one element per greedy trial. The
    arrays are writable.

    Ctrl-C stops the run within a trial of each worker and raises `KeyboardInterrupt`.
    """
    table: dict[str, Any] = check_overrides(overrides)
    for name, value in (("runs", runs), ("trials", trials), ("seed", seed)):
        value = _int_override(name, value)
        if value is not None:
            table[name] = value
    threads = _int_override("threads", threads)
    if threads is not None and not 1 <= threads <= MAX_THREADS:
        raise ValueError(
            f"threads = {threads}: must be in 1..={MAX_THREADS} (None: every core)"
        )
    source = check_config_source(config)
    if source is None:
        raise ValueError("config = None: must be a named experiment, a TOML file's path or TOML text")
    toml, columns, evaluation = _deictic.run_experiment(source, table, threads)

    def arrays(columns) -> dict[str, np.ndarray]:
        return {
            name: np.frombuffer(data, dtype=dtype).reshape(shape)
            for name, dtype, shape, data in columns
        }

    out: dict[str, Any] = arrays(columns)
    if evaluation:
        out["evaluation"] = arrays(evaluation)
    out["config"] = toml
    return out


def consistency(
    task: str = "blocks",
    *,
    n_blocks: int = 4,
    perception: dict[str, Any] | None = None,
    gamma: float | None = None,
    goal_reward: float = 5000.0,
) -> dict[str, Any]:
    """The exact consistency analysis of Section 3 (`deictic consistency TASK`).

    `task`: "chain" (Figure 5, s2 and s5 aliased), "chain-transparent" or "blocks" (the
    `n_blocks`-block task, 1 to 6, with the Figure 3 choices `perception`, a dict like the
    [task.perception] table). `gamma` defaults to 0.8 for the chain (Figure 6) and 0.9 for the
    blocks task. Which decisions are consistent depends neither on `gamma` nor on
    `goal_reward` (the values are exact and compared relative to their size), as long as values
    a factor `gamma` apart stay two numbers: `gamma` at most about 1 - 1e-11 and not so small
    that `goal_reward * gamma**d` underflows (docs/model.md section 8a). `gamma=0` counts only
    the last step: every decision farther from the goal has the value 0.

    Returns a dict: `world_states` (text; blocks: pile notation and the action marker),
    `representable` (each world state has a consistent view), `internal` (columns `state`,
    `n_world_states`, `n_pairs`, `consistent`), `decisions` (columns `state`, `action`, `q_min`,
    `q_max`, `consistent`, `always_optimal`, `ideal`), `action_names`, and the counts
    `n_internal`, `n_consistent`, `n_decisions`, `n_consistent_decisions`, `n_unrepresentable`.
    """
    if not isinstance(task, str):
        raise ValueError(f"task = {task!r}: must be 'chain', 'chain-transparent' or 'blocks'")
    if not is_integer(n_blocks) or not 1 <= n_blocks <= 6:
        raise ValueError(f"n_blocks = {n_blocks!r}: must be an integer in 1..=6")
    if perception is not None and task != "blocks":
        raise ValueError("perception: only for task='blocks'")
    if gamma is None:
        gamma = 0.9 if task == "blocks" else 0.8
    gamma, goal_reward = plain(gamma), plain(goal_reward)
    for name, value, ok, allowed in (
        ("gamma", gamma, lambda v: 0 <= v < 1, "[0, 1)"),
        ("goal_reward", goal_reward, lambda v: 0 < v <= 1e12, "(0, 1e12]"),
    ):
        if not isinstance(value, (int, float)) or isinstance(value, bool) or not ok(value):
            raise ValueError(f"{name} = {value!r}: must be a number in {allowed}")
    perception_toml = ""
    if perception is not None:
        if not isinstance(perception, dict):
            raise ValueError(f"perception = {perception!r}: must be a dict like [task.perception]")
        perception_toml = _deictic.config_toml(
            "lion", {"task.perception": perception}
        ).split("[task.perception]\n", 1)[1].split("\n[", 1)[0]
    world, representable, internal, decisions, names = _deictic.consistency_analysis(
        task, int(n_blocks), perception_toml, float(gamma), float(goal_reward)
    )
    internal_cols = dict(
        zip(
            ("state", "n_world_states", "n_pairs", "consistent"),
            (np.array(c) for c in zip(*internal)),
        )
    )
    internal_cols["state"] = internal_cols["state"].astype(np.uint32)
    decision_cols = dict(
        zip(
            ("state", "action", "q_min", "q_max", "consistent", "always_optimal", "ideal"),
            (np.array(c) for c in zip(*decisions)),
        )
    )
    decision_cols["state"] = decision_cols["state"].astype(np.uint32)
    decision_cols["action"] = decision_cols["action"].astype(np.uint8)
    return {
        "world_states": world,
        "representable": np.array(representable, dtype=bool),
        "internal": internal_cols,
        "decisions": decision_cols,
        "action_names": names,
        "n_internal": len(internal),
        "n_consistent": int(internal_cols["consistent"].sum()),
        "n_decisions": len(decisions),
        "n_consistent_decisions": int(decision_cols["consistent"].sum()),
        "n_unrepresentable": int((~np.array(representable, dtype=bool)).sum()),
    }
