"""Keyword arguments of the environments and of `deictic.run`, turned into the dotted TOML paths of
the experiment config (docs/model.md; README, "The CLI", on config files), so the Rust side checks
them exactly as `deictic run` checks a config file."""

from __future__ import annotations

from typing import Any

import numpy as np

#: Keyword arguments of `deictic/Blocks-v0` that set the task, with their TOML paths.
BLOCKS_TASK_KWARGS = {
    "generator": "task.generator",
    "goal": "task.goal",
    "perception": "task.perception",
    "goal_reward": "task.goal_reward",
    "noise": "task.noise",
    "n_quit": "n_quit",
    "max_actions": "max_actions",
}

#: Keyword arguments of `deictic/Chain-v0` that set the task, with their TOML paths.
CHAIN_TASK_KWARGS = {
    "length": "task.length",
    "aliased": "task.aliased",
    "goal_reward": "task.goal_reward",
    "n_quit": "n_quit",
    "max_actions": "max_actions",
}


def check_config_source(config: Any) -> str | None:
    """`config` as the Rust side takes it: None, or a string (a named experiment, a TOML file's
    path or TOML text); a `pathlib.Path` is accepted too."""
    if config is None:
        return None
    if hasattr(config, "__fspath__"):
        return str(config.__fspath__())
    if isinstance(config, str):
        return config
    raise ValueError(
        f"config = {config!r}: must be None, a named experiment (deictic.experiments()), "
        "a TOML file's path or TOML text"
    )


def plain(value: Any) -> Any:
    """`value` with NumPy scalars (`np.int64(5)`, `np.float32(0.1)`, `np.bool_(True)`) turned
    into Python ones, inside dicts and lists too, so that a config value may be either."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


def check_overrides(value: Any) -> dict[str, Any]:
    """`overrides=` of `deictic.run` and `deictic.config_toml`: None, or a dict of dotted TOML
    paths (strings) to values; else ValueError."""
    if value is None:
        return {}
    if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
        raise ValueError(
            f"overrides = {value!r}: must be a dict of dotted TOML paths to values, "
            "e.g. {'learner.alpha': 0.2}"
        )
    return {k: plain(v) for k, v in value.items()}


def overrides(kwargs: dict[str, Any], table: dict[str, str], n_blocks: Any = None) -> dict:
    """The TOML-path overrides of the task keyword arguments `kwargs` (None values are left out).
    `n_blocks` is a shorthand for `generator={"n_blocks": ...}` keeping the generator's kind.
    NumPy scalars are taken as the Python numbers they hold."""
    out: dict[str, Any] = {}
    kwargs = {name: plain(value) for name, value in kwargs.items()}
    n_blocks = plain(n_blocks)
    for name, value in kwargs.items():
        if value is None:
            continue
        path = table[name]
        if name == "generator":
            if not isinstance(value, dict):
                raise ValueError(
                    f"generator = {value!r}: must be a dict like the [task.generator] table, "
                    "e.g. {'kind': 'class-uniform', 'n_blocks': 4}; kinds: class-uniform, "
                    "unbiased, outliers"
                )
            if "kind" not in value:
                # Fields of the config's own generator kind, changed one by one.
                for key, v in value.items():
                    out[f"{path}.{key}"] = v
                continue
        if name == "noise" and not isinstance(value, dict):
            raise ValueError(
                f"noise = {value!r}: must be a dict like the [task.noise] table, "
                "e.g. {'slip': 0.05, 'tip': 0.0, 'jitter': 0.05}"
            )
        if name == "perception" and not isinstance(value, dict):
            raise ValueError(
                f"perception = {value!r}: must be a dict like the [task.perception] table, "
                "e.g. {'start': 'table'}"
            )
        out[path] = value
    if n_blocks is not None:
        if "task.generator" in out or "task.generator.n_blocks" in out:
            raise ValueError("n_blocks: give it inside generator={...}, not both")
        out["task.generator.n_blocks"] = n_blocks
    return out


def unknown(kwargs: dict[str, Any], allowed: list[str], where: str) -> None:
    """Raises ValueError naming the first unknown keyword argument and the allowed ones."""
    for name in kwargs:
        raise ValueError(
            f"{where}: unknown keyword argument {name!r}; allowed: {', '.join(sorted(allowed))}"
        )


def is_integer(value: Any) -> bool:
    """Whether `value` is an integer, a Python or a NumPy one, and not a bool (which Python counts
    as an int): what every integer argument of the package accepts."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def check_below_power(name: str, value: Any, bits: int) -> int:
    """`value` as an int if it is an integer (Python or NumPy, not a bool) in 0..2**bits; else
    ValueError naming `name` and the range."""
    if not is_integer(value) or not 0 <= int(value) < 2**bits:
        raise ValueError(f"{name} = {value!r}: must be an integer in 0..2**{bits}")
    return int(value)


def check_seed(seed: Any) -> int:
    """A master seed as the configs allow it: an integer in 0..2**63 (at most 2**63 - 1)."""
    return check_below_power("seed", seed, 63)
