"""deictic: Whitehead & Ballard (1991), "Learning to Perceive and Act by Trial and Error", from
Python. The blocks world seen through the two-marker system of Figure 3 and the chain of Figure 5
as Gymnasium environments (`deictic/Blocks-v0`, `deictic/Chain-v0`), a vector environment stepped
in Rust (`VectorEnv`), the experiment runner (`run`) and the exact consistency analysis
(`consistency`). Importing the package registers the environments with Gymnasium."""

from __future__ import annotations

import gymnasium as gym

from ._envs import (
    ACTION_NAMES,
    ASPECTS,
    N_OVERT,
    OVERT_MASK,
    BlocksEnv,
    ChainEnv,
    ResetNeeded,
    decode_aspects,
)
from ._experiments import config_toml, consistency, experiments, run
from ._vector import VectorEnv

__all__ = [
    "ACTION_NAMES",
    "ASPECTS",
    "N_OVERT",
    "OVERT_MASK",
    "ResetNeeded",
    "BlocksEnv",
    "ChainEnv",
    "VectorEnv",
    "config_toml",
    "consistency",
    "decode_aspects",
    "experiments",
    "register_envs",
    "run",
]


def _make_vector(num_envs: int = 1, **kwargs):
    return VectorEnv(num_envs, task="blocks", **kwargs)


def _make_chain_vector(num_envs: int = 1, **kwargs):
    return VectorEnv(num_envs, task="chain", **kwargs)


def register_envs() -> None:
    """Registers `deictic/Blocks-v0` and `deictic/Chain-v0` with Gymnasium (done on import).
    `gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")` gives a
    `VectorEnv`."""
    for env_id, entry, vector in (
        ("deictic/Blocks-v0", "deictic._envs:BlocksEnv", _make_vector),
        ("deictic/Chain-v0", "deictic._envs:ChainEnv", _make_chain_vector),
    ):
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry, vector_entry_point=vector)


register_envs()
