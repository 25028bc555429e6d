"""Environment steps per second from Python, measured side by side in one process: the deictic
blocks env through gymnasium.make against Gymnasium's FrozenLake-v1 (also through gymnasium.make),
then deictic.VectorEnv at N = 1, 64 and 1024 (docs/performance.md, "From Python").

Run: python examples/python/benchmark.py [--seconds S]"""

import argparse
import time

import gymnasium as gym
import numpy as np

import deictic


def single(env_id, seconds, **kwargs):
    env = gym.make(env_id, **kwargs)
    n_actions = env.action_space.n
    actions = np.random.default_rng(0).integers(0, n_actions, size=1 << 16).tolist()
    env.reset(seed=0)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for a in actions[:4096]:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
        steps += 4096
    return steps / (time.perf_counter() - start)


def vector(n, seconds):
    env = deictic.VectorEnv(n)
    env.reset(seed=0)
    batches = np.random.default_rng(0).integers(0, 14, size=(64, n))
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for a in batches:
            env.step(a)
        steps += 64 * n
    return steps / (time.perf_counter() - start)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=2.0)
    s = parser.parse_args().seconds
    frozen = single("FrozenLake-v1", s)
    blocks = single("deictic/Blocks-v0", s)
    print(f"single  FrozenLake-v1 (gymnasium.make)      {frozen:12,.0f} steps/s")
    print(f"single  deictic/Blocks-v0 (gymnasium.make)  {blocks:12,.0f} steps/s ({blocks / frozen:.2f}x)")
    for n in (1, 64, 1024):
        print(f"vector  deictic.VectorEnv N={n:<5}            {vector(n, s):12,.0f} steps/s")


if __name__ == "__main__":
    main()
