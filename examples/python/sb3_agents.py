"""Stable-Baselines3 on deictic/Blocks-v0: DQN over the 20 input bits, and sb3-contrib's
RecurrentPPO (an LSTM policy, which can carry what it saw across perceptual actions). Not run in
CI (it needs PyTorch): pip install stable-baselines3 sb3-contrib, then

    python examples/python/sb3_agents.py [dqn|recurrent-ppo] [--steps N]

Prints the share of the last 200 training trials solved and their mean internal actions (overt and
perceptual: Gymnasium counts every step)."""

import argparse

import gymnasium as gym
import numpy as np

import deictic  # noqa: F401  (registers deictic/Blocks-v0)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("agent", choices=["dqn", "recurrent-ppo"], nargs="?", default="dqn")
    parser.add_argument("--steps", type=int, default=200_000)
    args = parser.parse_args()
    # The observation is MultiBinary(20); rewards are 5000 at the goal, so scale them.
    env = gym.wrappers.TransformReward(gym.make("deictic/Blocks-v0"), lambda r: r / 5000)
    env = gym.wrappers.RecordEpisodeStatistics(env, buffer_length=200)
    if args.agent == "dqn":
        from stable_baselines3 import DQN

        model = DQN("MlpPolicy", env, gamma=0.95, exploration_fraction=0.3, seed=1991, verbose=0)
    else:
        from sb3_contrib import RecurrentPPO

        model = RecurrentPPO("MlpLstmPolicy", env, gamma=0.95, seed=1991, verbose=0)
    model.learn(total_timesteps=args.steps)
    solved = np.mean([r > 0 for r in env.return_queue])
    print(f"{args.agent}: last {len(env.return_queue)} trials solved {solved:.1%}, "
          f"mean internal actions {np.mean(env.length_queue):.1f}")


if __name__ == "__main__":
    main()
