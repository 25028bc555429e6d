"""deictic.VectorEnv: 1024 blocks environments stepped together in Rust, here by a random agent
over the overt actions only. Environment i plays the piles of run i of the `lion` experiment
(seed 1991). Prints the share of trials solved and the steps per second."""

import time

import numpy as np

import deictic

n = 1024
env = deictic.VectorEnv(n)
obs, _ = env.reset(seed=1991)
rng = np.random.default_rng(0)
ended = solved = 0
start = time.perf_counter()
for _ in range(3000):
    obs, reward, terminated, truncated, info = env.step(rng.integers(0, deictic.N_OVERT, size=n))
    ended += int((terminated | truncated).sum())
    solved += int(terminated.sum())
elapsed = time.perf_counter() - start
print(f"random overt agent: {solved} of {ended} trials solved ({solved / ended:.1%})")
print(f"{3000 * n / elapsed:,.0f} steps/s over {n} environments")
