"""Tabular 1-step Q-learning over the deictic observation (the 20 bits of Figure 3) on
deictic/Blocks-v0: plain Q over all 14 internal actions, the baseline of Sections 1 and 7.
Prints, per block of 200 trials, the share solved and the mean overt steps.

Expect it to learn little: this is the paper's point (claim C9). Perceptual aliasing misleads
plain Q-learning through this sensory-motor system, so it solves about as many piles as a random
agent (10-20 % here; the `plain-q` experiment, with its tuned parameters, ends near 43 %). The
lion algorithm (`deictic.run("lion")`) is what learns the task."""

import collections

import gymnasium as gym
import numpy as np

import deictic  # noqa: F401  (registers deictic/Blocks-v0)

env = gym.make("deictic/Blocks-v0")
rng = np.random.default_rng(1991)
q = collections.defaultdict(lambda: np.zeros(14))
alpha, gamma, epsilon = 0.5, 0.9, 0.1
key = lambda obs: obs.tobytes()  # noqa: E731  (the internal state)

obs, info = env.reset(seed=1991)
solved, steps = [], []
for trial in range(2000):
    done = False
    while not done:
        s = key(obs)
        a = int(rng.integers(14)) if rng.random() < epsilon else int(np.argmax(q[s]))
        obs, reward, terminated, truncated, info = env.step(a)
        target = reward / 5000 + (0.0 if terminated else gamma * q[key(obs)].max())
        q[s][a] += alpha * (target - q[s][a])
        done = terminated or truncated
    solved.append(terminated)
    steps.append(info["overt_steps"])
    obs, info = env.reset()
for k in range(0, 2000, 200):
    print(f"trials {k + 1:4}-{k + 200:4}: solved {np.mean(solved[k:k + 200]):6.1%}, "
          f"mean overt steps {np.mean(steps[k:k + 200]):5.1f}")
print(f"internal states visited: {len(q)}")
