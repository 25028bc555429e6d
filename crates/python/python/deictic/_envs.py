"""The Gymnasium environments `deictic/Blocks-v0` (the blocks task of Section 5 seen through the
two-marker system of Figure 3, Section 2.3) and `deictic/Chain-v0` (the chain of Figure 5,
Section 3), over the Rust environment `deictic._deictic.Env`."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _deictic
from ._config import (
    BLOCKS_TASK_KWARGS,
    CHAIN_TASK_KWARGS,
    check_below_power,
    check_config_source,
    check_seed as _check_seed,
    is_integer,
    overrides,
    unknown,
)

#: Names of the 14 internal actions of Figure 3, by index: 0-7 overt, 8-13 perceptual
#: (docs/model.md section 4.1).
ACTION_NAMES: tuple[str, ...] = tuple(_deictic.action_names())
#: Number of overt Figure 3 actions (indices 0..8); the rest are perceptual.
N_OVERT = 8
#: 1 for the overt actions, 0 for the perceptual ones.
OVERT_MASK = np.array([1] * N_OVERT + [0] * 6, dtype=np.int8)

# The 0/1 masks of every 14-bit action mask, so a step builds its mask with one copy.
_MASKS = ((np.arange(1 << 14)[:, None] >> np.arange(14)) & 1).astype(np.int8)

#: The fields of `obs_mode="aspects"`, in bit order, with their number of values.
ASPECTS: tuple[tuple[str, int], ...] = (
    ("red_in_scene", 2),
    ("green_in_scene", 2),
    ("blue_in_scene", 2),
    ("object_in_hand", 2),
    ("action_color", 4),
    ("action_is_block", 2),
    ("action_blocks_above", 4),
    ("action_on_table", 2),
    ("action_held", 2),
    ("attention_color", 4),
    ("attention_is_block", 2),
    ("attention_blocks_above", 4),
    ("attention_on_table", 2),
    ("attention_held", 2),
    ("vertically_aligned", 2),
    ("horizontally_aligned", 2),
)
_ASPECT_SHIFTS = []
_shift = 0
for _name, _n in ASPECTS:
    _ASPECT_SHIFTS.append((_name, _shift, _n - 1))
    _shift += 2 if _n == 4 else 1
assert _shift == 20


def decode_aspects(state: int) -> dict[str, int]:
    """The aspects of a Figure 3 internal state (docs/model.md section 3.1): colors are 0 none
    (the table), 1 red, 2 green, 3 blue; blocks above saturate at 3. `state` must be an integer
    in 0..2**20, as `info["internal_state"]` is; anything else raises ValueError."""
    state = check_below_power("state", state, 20)
    return {name: (state >> shift) & mask for name, shift, mask in _ASPECT_SHIFTS}


class ResetNeeded(gym.error.ResetNeeded, ValueError):
    """`step()` before the first `reset()` or after the trial ended: Gymnasium's `ResetNeeded`,
    and a `ValueError` like every other refused call of the package."""


def _check_choice(name: str, value: Any, allowed: tuple) -> None:
    if value not in allowed:
        shown = ", ".join(repr(a) for a in allowed)
        raise ValueError(f"{name} = {value!r}: must be one of {shown}")


def _check_run(run: Any) -> int:
    """A run index as the Rust runner takes it: an integer in 0..2**32."""
    return check_below_power("run", run, 32)


class _NotCopyable:
    """Refuses `copy.copy`, `copy.deepcopy` and `pickle` for the environments (single and
    vector), whose state is in Rust."""

    def __copy__(self):
        """Refused: the environment's state is in Rust, and a shallow copy would share it while
        keeping its own trial flags, so either could step on after the other's trial ended.
        Make a new environment instead (the same config and seed give the same trials)."""
        raise TypeError(f"{type(self).__name__} cannot be copied: make a new one")

    def __deepcopy__(self, memo):
        """Refused, as `__copy__` (the state in Rust cannot be duplicated)."""
        raise TypeError(f"{type(self).__name__} cannot be copied: make a new one")

    def __reduce__(self):
        """Refused: an environment cannot be pickled (its state is in Rust)."""
        raise TypeError(f"{type(self).__name__} cannot be pickled: make a new one where needed")


class _DeicticEnv(_NotCopyable, gym.Env):
    """What both environments share: seeding, the trial rules and the info dict."""

    metadata = {"render_modes": ["ansi"], "render_fps": 4}
    _KIND = ""
    _TASK_KWARGS: dict[str, str] = {}
    _OBS_MODES: tuple[str, ...] = ()

    def __init__(self, config, obs_mode, render_mode, run, task, n_blocks=None):
        _check_choice("obs_mode", obs_mode, self._OBS_MODES)
        _check_choice("render_mode", render_mode, (None, "ansi"))
        self._run = _check_run(run)
        self.obs_mode = obs_mode
        self.render_mode = render_mode
        self._core = _deictic.Env(
            self._KIND,
            check_config_source(config),
            overrides(task, self._TASK_KWARGS, n_blocks),
        )
        self._seed: int | None = None
        self._state = 0
        # Until the first reset, and after a trial ends, step() refuses to go on.
        self._needs_reset = True
        self._n = self._core.size
        self._masks = _MASKS if self._KIND == "blocks" else _MASKS[:4, :2]

    @property
    def config_toml(self) -> str:
        """The checked experiment config this environment runs, as TOML. An environment has no
        learner: on the blocks task the config's `[learner]` is the random agent's, so that only
        the task's own limits are checked (a lion's perceptual cycle may be longer than a short
        `max_actions`)."""
        return self._core.config_toml()

    def action_mask(self) -> np.ndarray:
        """1 for each action that would change the world state or a marker binding now, 0 for
        one that would fail or change nothing (it is still legal, and an overt one still counts
        as a step; docs/model.md section 1.4)."""
        return self._masks[self._core.effective_mask()].copy()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Starts a trial. `reset(seed=S, options={"run": R})` restarts the pile generator as run
        R of master seed S of the Rust runner (`runner::run_rng(S, R)`, the run's first pile drawn
        as `BlocksRun::new` does), so the piles of the following resets are that run's piles in
        order; `reset()` draws the next pile. Without `"run"`, R is the constructor's `run`, so
        a seeded reset gives the same trial whatever came before; `options={"run": R}` without
        a seed restarts run R of the current seed. Without any seed, the first reset takes one
        from `self.np_random`. A refused reset changes nothing."""
        if seed is not None:
            seed = _check_seed(seed)
        if options is not None and not isinstance(options, dict):
            raise ValueError(f"options = {options!r}: must be None or a dict like {{'run': 3}}")
        run = None
        if options:
            unknown({k: v for k, v in options.items() if k != "run"}, ["run"], "reset options")
            if "run" in options:
                run = _check_run(options["run"])
        # Checked: from here nothing can be refused.
        super().reset(seed=seed)
        if seed is not None or run is not None or self._seed is None:
            if seed is not None:
                self._seed = int(seed)
            elif self._seed is None:
                self._seed = int(self.np_random.integers(0, 2**63 - 1))
            # A reset that names no run restarts the environment's own (the constructor's).
            self._state = self._core.reset(self._seed, self._run if run is None else run)
        else:
            self._state = self._core.reset(None)
        self._needs_reset = False
        info = {
            "overt_steps": 0,
            "actions": 0,
            "internal_state": self._state,
            "action_mask": self.action_mask(),
            "pile": self._core.pile(),
            "class": self._core.difficulty_class(),
        }
        return self._obs(self._state), info

    def step(self, action):
        """One internal action. `terminated`: the goal was entered; `truncated`: the trial used
        its `n_quit` overt actions (or `max_actions` actions in all) without it. A perceptual
        action (8-13) gives reward 0 and does not count toward `n_quit`."""
        if isinstance(action, np.ndarray):
            if action.shape != ():
                raise ValueError(f"action = {action!r}: must be one integer")
            action = action.item()
        if not is_integer(action) or not 0 <= int(action) < self.action_space.n:
            raise ValueError(
                f"action = {action!r}: must be an integer in 0..{self.action_space.n}"
            )
        if self._needs_reset:
            raise ResetNeeded(
                "step() before reset(): call reset() to start a trial"
                if self._seed is None
                else "step() after the trial ended (terminated or truncated): call reset() "
                "to start the next"
            )
        state, reward, terminated, truncated, overt = self._core.step(int(action))
        self._needs_reset = terminated or truncated
        self._state = state
        overt_steps, actions = self._core.counts()
        info = {
            "overt": overt,
            "overt_steps": overt_steps,
            "actions": actions,
            "internal_state": state,
            "action_mask": self._masks[self._core.effective_mask()].copy(),
        }
        return self._obs(state), reward, terminated, truncated, info

    def render(self):
        """The world drawn as text (`render_mode="ansi"`), or None without a render mode."""
        if self.render_mode is None:
            gym.logger.warn("render() without render_mode; make the env with render_mode='ansi'")
            return None
        if self._seed is None:
            raise ResetNeeded("render() before reset(): there is no trial to draw yet")
        overt, _ = self._core.counts()
        return self._core.render() + f"internal state {self._state}, overt steps {overt}\n"

    def pile(self) -> str:
        """The world state in pile notation (`deictic show` reads it)."""
        return self._core.pile()

    def optimal_steps(self) -> int:
        """The fewest overt actions from the current world state with the markers at their start
        bindings (after a reset: the instance's optimum, as the runner records it). 0 means "not
        computed": the search hit its memory bound on a large pile, as in trials.csv (in a probe,
        about half of 20 piles of 50 blocks and all of 500 blocks or more; docs/model.md
        section 7)."""
        return self._core.optimal_steps()


class BlocksEnv(_DeicticEnv):
    """`deictic/Blocks-v0`: pick up the green block (Section 5; or another goal), seen and acted on through the
    two markers of Figure 3 (Section 2.3).

    Keyword arguments (each as in the TOML config; None keeps the config's value):
      config: a named experiment (`deictic.experiments()`), a TOML file's path or TOML text whose
        task, n_quit and max_actions are used (default "lion": 4 blocks, class-uniform, n_quit 30).
      n_blocks: blocks per pile (shorthand for generator={"n_blocks": ...}).
      generator: the [task.generator] table, e.g. {"kind": "outliers", "n_blocks": 4,
        "min_outliers": 0, "max_outliers": 20}; without "kind", its fields change the config's.
      perception: the [task.perception] table (the Figure 3 choices), e.g. {"start": "table"}.
      noise: the [task.noise] table (Section 6.1; docs/model.md section 10a), e.g.
        {"slip": 0.05, "tip": 0.05, "jitter": 0.05}: grasps and places fail with probability slip,
        a stack placed on tips over with probability tip, the goal pays goal_reward x (1 + u), u
        uniform in [-jitter, jitter). The teacher of [task.teacher] is the runner's, not the
        environment's.
      goal: what is rewarded (docs/model.md section 10b): "hold-green" (the paper's, the default),
        "green-on-blue" or "clear-green-and-red" (2 to 5 blocks, no outliers).
      goal_reward, n_quit, max_actions: as in the config.
      obs_mode: "bits" (MultiBinary(20), the default), "aspects" (a Dict of the decoded fields)
        or "full" (the true world state and bindings, for oracle baselines; its pile is an
        n x n grid for n blocks, built on every step: about 0.2 s and 72 MB a step at 3000
        blocks, so keep "full" to small piles).
      render_mode: None or "ansi".
      run: the run index whose piles a seeded reset without options gives (default 0;
        options={"run": R} restarts run R instead).
    """

    _KIND = "blocks"
    _TASK_KWARGS = BLOCKS_TASK_KWARGS
    _OBS_MODES = ("bits", "aspects", "full")

    def __init__(
        self,
        config: str | None = None,
        *,
        obs_mode: str = "bits",
        render_mode: str | None = None,
        run: int = 0,
        n_blocks: int | None = None,
        **task: Any,
    ):
        unknown(
            {k: v for k, v in task.items() if k not in self._TASK_KWARGS},
            ["config", "obs_mode", "render_mode", "run", "n_blocks", *self._TASK_KWARGS],
            "deictic/Blocks-v0",
        )
        super().__init__(config, obs_mode, render_mode, run, task, n_blocks)
        self.action_space = spaces.Discrete(14)
        n = self._n
        if obs_mode == "bits":
            self.observation_space = spaces.MultiBinary(20)
        elif obs_mode == "aspects":
            self.observation_space = spaces.Dict(
                {name: spaces.Discrete(k) for name, k in ASPECTS}
            )
        else:
            marker = spaces.MultiDiscrete([n + 2, n])
            self.observation_space = spaces.Dict(
                {
                    "pile": spaces.MultiDiscrete(np.full((n, n), 4)),
                    "hand": spaces.Discrete(4),
                    "action_marker": marker,
                    "attention_marker": marker,
                }
            )

    def _obs(self, state: int):
        if self.obs_mode == "bits":
            return np.frombuffer(_deictic.Env.bits(state), dtype=np.int8)
        if self.obs_mode == "aspects":
            return decode_aspects(state)
        grid, hand, action, attention = self._core.full()
        n = self._n
        return {
            "pile": np.frombuffer(grid, dtype=np.uint8).reshape(n, n).astype(np.int64),
            "hand": hand,
            "action_marker": np.array(action, dtype=np.int64),
            "attention_marker": np.array(attention, dtype=np.int64),
        }


class ChainEnv(_DeicticEnv):
    """`deictic/Chain-v0`: the chain of Figure 5 (Section 3): states s0..s6 and the goal g,
    actions a_l (0) and a_r (1), 5000 on entering g; with `aliased=True` (the default) s2 and s5
    are seen as one internal state.

    Keyword arguments: config (default "chain-fixed"), length, aliased, goal_reward, n_quit,
    max_actions as in the config; obs_mode "internal" (Discrete: the internal state, the
    default) or "full" (Discrete: the world state, g = length); render_mode None or "ansi"."""

    _KIND = "chain"
    _TASK_KWARGS = CHAIN_TASK_KWARGS
    _OBS_MODES = ("internal", "full")

    def __init__(
        self,
        config: str | None = None,
        *,
        obs_mode: str = "internal",
        render_mode: str | None = None,
        run: int = 0,
        **task: Any,
    ):
        unknown(
            {k: v for k, v in task.items() if k not in self._TASK_KWARGS},
            ["config", "obs_mode", "render_mode", "run", *self._TASK_KWARGS],
            "deictic/Chain-v0",
        )
        super().__init__(config, obs_mode, render_mode, run, task)
        self.action_space = spaces.Discrete(2)
        self.observation_space = spaces.Discrete(self._n + 1)

    def _obs(self, state: int):
        return self._core.full() if self.obs_mode == "full" else state
