"""The vector environment: step for step the same as N single environments (with Gymnasium's
next-step autoreset), environment i being run i of the runner, and bad input refused."""

import gymnasium as gym
import numpy as np
import pytest

import deictic
from deictic import _deictic


def singles(n, seed, **kwargs):
    envs = [deictic.BlocksEnv(**kwargs) for _ in range(n)]
    first = [env.reset(seed=seed, options={"run": i}) for i, env in enumerate(envs)]
    return envs, first


@pytest.mark.parametrize("n", [1, 7])
def test_the_vector_env_matches_n_single_envs_step_for_step(n):
    vec = deictic.VectorEnv(n, n_quit=12, action_masks=True)
    obs, info = vec.reset(seed=42)
    envs, first = singles(n, 42, n_quit=12)
    assert obs.shape == (n, 20) and obs.dtype == np.int8
    assert (obs == np.stack([o for o, _ in first])).all()
    assert (info["action_mask"] == np.stack([i["action_mask"] for _, i in first])).all()
    assert vec.piles() == [i["pile"] for _, i in first]
    rng = np.random.default_rng(0)
    done = np.zeros(n, dtype=bool)
    ends = 0
    for _ in range(600):
        actions = rng.integers(0, 14, size=n)
        obs, reward, terminated, truncated, info = vec.step(actions)
        for i, env in enumerate(envs):
            if done[i]:
                o, inf = env.reset()
                r, te, tr, overt, mask = 0.0, False, False, False, inf["action_mask"]
            else:
                o, r, te, tr, inf = env.step(int(actions[i]))
                overt, mask = inf["overt"], inf["action_mask"]
            assert (obs[i] == o).all()
            assert (reward[i], terminated[i], truncated[i], info["overt"][i]) == (r, te, tr, overt)
            assert (info["action_mask"][i] == mask).all()
            done[i] = te or tr
            ends += te or tr
        assert vec.piles() == [env.pile() for env in envs]
    assert ends > n, "trials ended and were reset during the test"
    assert vec.observation_space.contains(obs)


def test_environment_i_is_run_i_of_the_runner():
    vec = deictic.VectorEnv(5)
    vec.reset(seed=1991, options={"run_offset": 3})
    piles = [vec.piles()]
    for _ in range(3):
        # Finish every trial now (n_quit overt steps) and step once more to autoreset.
        for _ in range(30):
            vec.step(np.full(5, 5))
        vec.step(np.zeros(5, dtype=np.int64))
        piles.append(vec.piles())
    for i in range(5):
        expected = [p for p, _, _ in _deictic.runner_piles("lion", 3 + i, 4)]
        assert [p[i] for p in piles] == expected


def test_the_chain_vector_env_and_make_vec():
    vec = gym.make_vec("deictic/Chain-v0", num_envs=3, vectorization_mode="vector_entry_point")
    obs, _ = vec.reset(seed=0)
    assert obs.tolist() == [0, 0, 0] and obs.dtype == np.int64
    seen = [vec.step(np.ones(3, dtype=np.int64))[:3] for _ in range(8)]
    assert [o[0].tolist() for o in seen] == [[1]*3, [2]*3, [3]*3, [4]*3, [2]*3, [6]*3, [7]*3, [0]*3]
    assert seen[6][1].tolist() == [5000.0] * 3 and seen[6][2].all()
    blocks = gym.make_vec("deictic/Blocks-v0", num_envs=4, vectorization_mode="vector_entry_point")
    assert blocks.reset(seed=1)[0].shape == (4, 20)


def test_bad_vector_input_raises_value_error():
    for bad in (0, -1, 2**64):
        with pytest.raises(ValueError, match="num_envs = .*: must be an integer in 1..=1048576"):
            deictic.VectorEnv(bad)
    with pytest.raises(ValueError, match="action_masks = 'no': must be True or False"):
        deictic.VectorEnv(2, action_masks="no")
    with pytest.raises(ValueError, match="task.generator.n_blocks = 0"):
        deictic.VectorEnv(2, n_blocks=0)
    with pytest.raises(ValueError, match="unknown keyword argument 'obs_mode'"):
        deictic.VectorEnv(2, obs_mode="full")
    vec = deictic.VectorEnv(2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="must be 2 integers"):
        vec.step(np.zeros(3, dtype=np.int64))
    with pytest.raises(ValueError, match="action = 14"):
        vec.step(np.array([0, 14]))
    with pytest.raises(ValueError, match="must be 2 integers"):
        vec.step(np.array([0.5, 1.0]))
    # An unsigned action above the signed range is named as given, not wrapped to a negative one.
    with pytest.raises(ValueError, match=r"action = 9223372036854775809: must be an integer in 0..14 .*\(environment 1\)"):
        vec.step(np.array([0, 2**63 + 1], dtype=np.uint64))
    # A 0-d array is one seed, as a NumPy scalar is.
    obs, _ = vec.reset(seed=np.array(3))
    assert (obs == vec.reset(seed=3)[0]).all()
    with pytest.raises(ValueError, match="a list of 3 seeds for 2"):
        vec.reset(seed=[1, 2, 3])
    for bad in (-1, 2**64, [0, -1]):
        with pytest.raises(ValueError, match=r"seed = .*: must be an integer in 0..2\*\*63"):
            vec.reset(seed=bad)
    # The last run index is 2**32 - 1: environment 1 of 2 may take it, not one beyond.
    vec.reset(seed=0, options={"run_offset": 2**32 - 2})
    with pytest.raises(ValueError, match=r"run_offset = 4294967295: must be an integer in 0..="):
        vec.reset(seed=0, options={"run_offset": 2**32 - 1})
    with pytest.raises(ValueError, match="options = 'x': must be None or a dict"):
        vec.reset(seed=0, options="x")


def test_step_before_the_first_reset_is_refused_and_a_refused_reset_changes_nothing():
    v = deictic.VectorEnv(3)
    with pytest.raises(deictic.ResetNeeded, match="before reset"):
        v.step(np.zeros(3, int))
    with pytest.raises(ValueError, match="before reset"):
        v.step(np.zeros(3, int))
    v.reset(seed=0)
    piles = v.piles()
    state = v.np_random.bit_generator.state
    with pytest.raises(ValueError, match="a list of 2 seeds for 3 environments"):
        v.reset(seed=[1, 2])
    assert v.piles() == piles and v.np_random.bit_generator.state == state
    # The seeds of the last good reset stand: run_offset 1 restarts runs 1..3 of seed 0.
    w = deictic.VectorEnv(3)
    assert v.reset(options={"run_offset": 1})[1] is not None
    w.reset(seed=0, options={"run_offset": 1})
    assert v.piles() == w.piles()
