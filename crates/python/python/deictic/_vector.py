"""`deictic.VectorEnv`: N blocks (or chain) environments stepped together in Rust per call, with
NumPy arrays in and out and Gymnasium's next-step autoreset, implementing
`gymnasium.vector.VectorEnv`. Environment i is run i of the Rust runner: `reset(seed=S)` gives
environment i the piles of run `run_offset + i` of master seed S, so one call covers N runs."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from . import _deictic
from ._envs import ResetNeeded, _NotCopyable
from ._config import (
    BLOCKS_TASK_KWARGS,
    CHAIN_TASK_KWARGS,
    check_config_source,
    check_seed as _check_seed,
    is_integer,
    overrides,
    unknown,
)


class VectorEnv(_NotCopyable, gym.vector.VectorEnv):
    """N environments of one task, stepped in Rust.

    Arguments: `num_envs`; `task` "blocks" (default) or "chain"; `config` and the task keyword
    arguments as for `deictic/Blocks-v0` (`n_blocks`, `generator`, `perception`, `goal_reward`,
    `n_quit`, `max_actions`) or `deictic/Chain-v0` (`length`, `aliased`, ...); `action_masks`
    (default False) adds `info["action_mask"]`, shape (N, n_actions), to every step.

    Observations: blocks, the 20 bits, shape (N, 20), int8; chain, the internal state, shape
    (N,), int64. `info["overt"]` says which actions were overt. When an environment's trial ends,
    its next step resets it instead (`AutoresetMode.NEXT_STEP`): that step's action is ignored,
    its reward is 0 and its flags False.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        task: str = "blocks",
        config: str | None = None,
        *,
        action_masks: bool = False,
        n_blocks: int | None = None,
        **kwargs: Any,
    ):
        if task not in ("blocks", "chain"):
            raise ValueError(f"task = {task!r}: must be 'blocks' or 'chain'")
        if not is_integer(num_envs) or not 1 <= int(num_envs) <= 1048576:
            raise ValueError(f"num_envs = {num_envs!r}: must be an integer in 1..=1048576")
        if not isinstance(action_masks, (bool, np.bool_)):
            raise ValueError(f"action_masks = {action_masks!r}: must be True or False")
        table = BLOCKS_TASK_KWARGS if task == "blocks" else CHAIN_TASK_KWARGS
        allowed = ["num_envs", "task", "config", "action_masks", *table]
        if task == "blocks":
            allowed.append("n_blocks")
        elif n_blocks is not None:
            raise ValueError("n_blocks: not a keyword argument of the chain")
        unknown({k: v for k, v in kwargs.items() if k not in table}, allowed, "VectorEnv")
        self._core = _deictic.VecEnv(
            task,
            check_config_source(config),
            overrides(kwargs, table, n_blocks),
            int(num_envs),
            bool(action_masks),
        )
        self.num_envs = int(num_envs)
        self.task = task
        self._seeds: list[int] | None = None
        self._masks = bool(action_masks)
        if task == "blocks":
            self._k = 14
            self.single_observation_space = spaces.MultiBinary(20)
            self._obs_shape: tuple[int, ...] = (self.num_envs, 20)
            self._obs_dtype: Any = np.int8
        else:
            self._k = 2
            probe = _deictic.Env("chain", check_config_source(config), overrides(kwargs, table))
            length = probe.size
            self.single_observation_space = spaces.Discrete(length + 1)
            self._obs_shape = (self.num_envs,)
            self._obs_dtype = np.int64
        self.single_action_space = spaces.Discrete(self._k)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    def _unpack(self, out):
        obs, reward, terminated, truncated, overt, mask = out
        obs = np.frombuffer(obs, dtype=self._obs_dtype).reshape(self._obs_shape)
        info: dict[str, Any] = {"overt": np.frombuffer(overt, dtype=np.bool_)}
        if self._masks:
            info["action_mask"] = np.frombuffer(mask, dtype=np.int8).reshape(
                self.num_envs, self._k
            )
        return (
            obs,
            np.frombuffer(reward, dtype="<f8"),
            np.frombuffer(terminated, dtype=np.bool_),
            np.frombuffer(truncated, dtype=np.bool_),
            info,
        )

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None):
        """Resets every environment. `seed=S` gives environment i run `run_offset + i` of master
        seed S (`options={"run_offset": K}`, default 0); a list gives environment i seed
        `seed[i]` and run `run_offset + i`. Without a seed, the first reset takes one from
        `self.np_random` and later ones draw the next piles."""
        run_offset = 0
        if options is not None and not isinstance(options, dict):
            raise ValueError(
                f"options = {options!r}: must be None or a dict like {{'run_offset': 8}}"
            )
        if options:
            unknown(
                {k: v for k, v in options.items() if k != "run_offset"},
                ["run_offset"],
                "reset options",
            )
            run_offset = options.get("run_offset", 0)
            # Environment i runs run_offset + i, and the last run index is 2**32 - 1.
            if not is_integer(run_offset) or not 0 <= run_offset <= 2**32 - self.num_envs:
                raise ValueError(
                    f"run_offset = {run_offset!r}: must be an integer in 0..=2**32 - num_envs"
                )
        # Everything is checked before anything changes: a refused reset leaves the
        # environments, their seeds and `np_random` as they were.
        if isinstance(seed, np.ndarray) and seed.ndim == 0:
            seed = seed.item()
        if isinstance(seed, (list, tuple, np.ndarray)):
            seeds = [_check_seed(s) for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(
                    f"seed: a list of {len(seeds)} seeds for {self.num_envs} environments; "
                    f"give one seed or {self.num_envs}"
                )
            first = seeds[0]
        elif seed is not None:
            first = _check_seed(seed)
            seeds = [first] * self.num_envs
        elif self._seeds is not None and not options:
            seeds = None
        elif self._seeds is not None:
            seeds = self._seeds
        else:
            seeds = [int(self.np_random.integers(0, 2**63 - 1))] * self.num_envs
        obs, _, _, _, info = self._unpack(self._core.reset(seeds, int(run_offset)))
        if seed is not None:
            super().reset(seed=first)
        if seeds is not None:
            self._seeds = seeds
        del info["overt"]
        return obs, info

    def step(self, actions):
        """Steps every environment with `actions`, shape (N,), integers in 0..n_actions.
        Before the first `reset()` it raises `deictic.ResetNeeded` (after that, an environment
        whose trial ended is reset by its next step)."""
        if self._seeds is None:
            raise ResetNeeded("step() before reset(): call reset() to start the trials")
        a = np.asarray(actions)
        if a.shape != (self.num_envs,) or not np.issubdtype(a.dtype, np.integer):
            raise ValueError(
                f"actions: must be {self.num_envs} integers in 0..{self._k}, "
                f"got shape {a.shape} dtype {a.dtype}"
            )
        # An unsigned action above the signed range would wrap to a negative one below.
        if a.dtype.kind == "u" and a.dtype.itemsize == 8 and (a >= 2**63).any():
            i = int(np.argmax(a >= 2**63))
            split = " (0..8 overt, 8..14 perceptual)" if self._k == 14 else ""
            raise ValueError(
                f"action = {int(a[i])}: must be an integer in 0..{self._k}{split} "
                f"(environment {i})"
            )
        return self._unpack(self._core.step(a.astype("<i8", copy=False).tobytes()))

    def piles(self) -> list[str]:
        """Each environment's world state in pile notation."""
        return self._core.piles()

    def counts(self) -> np.ndarray:
        """(overt actions, all actions) of each environment's current trial, shape (N, 2)."""
        return np.array(self._core.counts(), dtype=np.int64).reshape(self.num_envs, 2)
