"""The Gymnasium environments: Gymnasium's checker for every environment and observation mode,
seeded resets against the Rust runner's piles, the trial rules (terminated at the goal, truncated
after n_quit overt actions, perceptual actions not counted), the observation modes, rendering and
bad keyword arguments."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import deictic
from deictic import _deictic

MODES = [("deictic/Blocks-v0", m) for m in ("bits", "aspects", "full")] + [
    ("deictic/Chain-v0", m) for m in ("internal", "full")
]


@pytest.mark.parametrize("env_id,obs_mode", MODES)
def test_gymnasium_env_checker_passes_without_warnings(env_id, obs_mode):
    env = gym.make(env_id, obs_mode=obs_mode, render_mode="ansi")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    obs, _ = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    for _ in range(50):
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        if terminated or truncated:
            obs, _ = env.reset()


def test_outlier_piles_fit_the_full_observation():
    env = deictic.BlocksEnv("lion-outliers", obs_mode="full")
    assert env.observation_space["pile"].shape == (24, 24)
    for seed in range(20):
        obs, info = env.reset(seed=seed)
        assert env.observation_space.contains(obs)
        stacks = info["pile"].split(" ")
        assert (obs["pile"] > 0).sum() == sum(len(s) for s in stacks)


def test_seeded_resets_give_the_runners_piles_in_order():
    env = gym.make("deictic/Blocks-v0")
    for run in range(4):
        expected = _deictic.runner_piles("lion", run, 25)
        got = []
        for trial in range(25):
            if trial == 0:
                _, info = env.reset(seed=1991, options={"run": run})
            else:
                _, info = env.reset()
            got.append((info["pile"], info["class"], env.unwrapped.optimal_steps()))
        assert got == expected
        assert len({p for p, _, _ in got}) > 10, "the piles differ from trial to trial"
    # Another seed gives other piles; the same seed and run the same again.
    _, a = env.reset(seed=1992, options={"run": 0})
    _, b = env.reset(seed=1992, options={"run": 0})
    assert a["pile"] == b["pile"]
    assert [a["pile"]] + [env.reset()[1]["pile"] for _ in range(9)] != [
        p for p, _, _ in _deictic.runner_piles("lion", 0, 10)
    ]


def test_the_first_trial_is_the_runners_first_trial_for_every_run():
    # The runner's records (lion learner included): trial 0 of each run has the class and
    # optimal steps of the env's first pile for that run.
    records = deictic.run("lion", runs=6, trials=1, seed=77)
    env = deictic.BlocksEnv()
    for run in range(6):
        _, info = env.reset(seed=77, options={"run": run})
        assert info["class"] == records["class"][run]
        assert env.optimal_steps() == records["optimal_steps"][run]


def test_the_run_kwarg_and_the_run_option_agree():
    a = deictic.BlocksEnv(run=5)
    b = deictic.BlocksEnv()
    assert a.reset(seed=9)[1]["pile"] == b.reset(seed=9, options={"run": 5})[1]["pile"]
    assert [a.reset()[1]["pile"] for _ in range(5)] == [b.reset()[1]["pile"] for _ in range(5)]


def test_a_seeded_reset_does_not_depend_on_earlier_resets():
    env = deictic.BlocksEnv(run=2)
    first = env.reset(seed=1)[1]["pile"]
    env.reset(seed=1, options={"run": 3})
    env.reset()
    assert env.reset(seed=1)[1]["pile"] == first, "a seeded reset restarts the env's own run"
    # The run option restarts that run each time, with or without a seed.
    run_3 = _deictic.runner_piles("lion", 3, 1, seed=1)[0][0]
    assert [env.reset(options={"run": 3})[1]["pile"] for _ in range(2)] == [run_3] * 2


def test_a_refused_reset_changes_nothing():
    env = deictic.BlocksEnv()
    env.reset(seed=3)
    state = env.np_random.bit_generator.state
    expected = deictic.BlocksEnv()
    expected.reset(seed=3)
    for options in ({"foo": 1}, {"run": -1}, {"run": 2**32}):
        with pytest.raises(ValueError):
            env.reset(seed=5, options=options)
    assert env.np_random.bit_generator.state == state
    assert env.reset()[1]["pile"] == expected.reset()[1]["pile"], "the run went on untouched"


def easy_env(**kwargs):
    """An env reset on a pile whose green block is clear (class easy)."""
    env = deictic.BlocksEnv(**kwargs)
    for seed in range(200):
        _, info = env.reset(seed=seed)
        if info["class"] == 0:
            return env, info
    raise AssertionError("no easy pile in 200 seeds")


def test_terminated_when_the_green_block_is_grasped_even_on_the_last_allowed_step():
    env, info = easy_env(n_quit=2)
    obs, reward, terminated, truncated, info = env.step(3)  # action-to-green
    assert (reward, terminated, truncated, info["overt"], info["overt_steps"]) == (
        0.0, False, False, True, 1,
    )
    assert decode(obs)["action_color"] == 2
    obs, reward, terminated, truncated, info = env.step(0)  # grasp
    assert (reward, terminated, truncated, info["overt_steps"]) == (5000.0, True, False, 2)
    assert decode(obs)["object_in_hand"] == 1
    assert env.pile().endswith("hand:g")


def decode(obs):
    return deictic.decode_aspects(int(sum(int(b) << i for i, b in enumerate(obs))))


def test_truncated_after_n_quit_overt_actions_and_perceptual_actions_do_not_count():
    env, _ = easy_env(n_quit=3, max_actions=100)
    for k in range(20):
        _, reward, terminated, truncated, info = env.step(8 + k % 6)
        assert (reward, terminated, truncated, info["overt"]) == (0.0, False, False, False)
        assert info["overt_steps"] == 0 and info["actions"] == k + 1
    for k in range(3):
        _, reward, terminated, truncated, info = env.step(5)  # action-to-table: never the goal
        assert (reward, terminated, info["overt"], info["overt_steps"]) == (0.0, False, True, k + 1)
        assert truncated == (k == 2)


def test_truncated_at_max_actions_counting_perceptual_ones():
    env, _ = easy_env(n_quit=3, max_actions=5)
    flags = [env.step(10)[2:4] for _ in range(5)]
    assert flags == [(False, False)] * 4 + [(False, True)]


def test_the_chain_terminates_at_g_and_truncates_at_n_quit():
    env = gym.make("deictic/Chain-v0", obs_mode="full")
    obs, _ = env.reset(seed=0)
    assert obs == 0
    seen = []
    for k in range(7):
        obs, reward, terminated, truncated, _ = env.step(1)
        seen.append((obs, reward, terminated, truncated))
    assert seen == [(k, 0.0, False, False) for k in range(1, 7)] + [(7, 5000.0, True, False)]
    internal = deictic.ChainEnv()
    internal.reset()
    assert [internal.step(1)[0] for _ in range(7)] == [1, 2, 3, 4, 2, 6, 7]  # s5 seen as s'2,5
    short = deictic.ChainEnv(n_quit=3, max_actions=3)
    short.reset()
    assert [short.step(0)[2:4] for _ in range(3)] == [(False, False)] * 2 + [(False, True)]
    assert deictic.ChainEnv(aliased=False).reset()[0] == 0


def test_observation_modes_describe_the_same_state():
    bits = deictic.BlocksEnv(obs_mode="bits")
    aspects = deictic.BlocksEnv(obs_mode="aspects")
    full = deictic.BlocksEnv(obs_mode="full")
    rng = np.random.default_rng(0)
    for env in (bits, aspects, full):
        env.reset(seed=11)
    on_block = 0
    for _ in range(300):
        a = int(rng.integers(14))
        ob, ra, ta, tra, ia = bits.step(a)
        oa, rb, tb, trb, ib = aspects.step(a)
        of, rc, tc, trc, ic = full.step(a)
        assert decode(ob) == oa
        assert ra == rb == rc and ta == tb == tc and tra == trb == trc
        assert (ia["action_mask"] == ib["action_mask"]).all()
        # The full state: the pile grid matches the pile notation; the hand its color.
        pile = full.pile()
        stacks = [s for s in pile.split(" ") if not s.startswith("hand:")]
        for i, s in enumerate(stacks):
            assert "".join(".rgb"[c] for c in of["pile"][i][: len(s)]) == s
        assert of["hand"] == ("rgb".index(pile[-1]) + 1 if "hand:" in pile else 0)
        # The action marker on a block in a stack: its color there is the aspect's color.
        kind, h = of["action_marker"]
        if kind >= 2:
            assert oa["action_color"] == of["pile"][kind - 2][h]
            on_block += 1
        elif kind == 0:
            assert oa["action_is_block"] == 0
        if ta or tra:
            for env in (bits, aspects, full):
                env.reset()
    assert on_block > 0, "the action marker was on a block in a stack at some step"


def test_the_action_mask_marks_the_actions_that_change_something():
    env = deictic.BlocksEnv()
    rng = np.random.default_rng(1)
    obs, info = env.reset(seed=5)
    masked = grasped_or_placed = 0
    for _ in range(400):
        mask = info["action_mask"]
        a = int(rng.integers(14))
        before = (env.pile(), info["internal_state"], env.unwrapped._core.full()[2:])
        obs, _, terminated, truncated, info = env.step(a)
        after = (env.pile(), info["internal_state"], env.unwrapped._core.full()[2:])
        if not mask[a]:
            assert before == after, (a, before)
            masked += 1
        if mask[a] and a in (0, 1):
            assert before[0] != after[0]
            grasped_or_placed += 1
        if terminated or truncated:
            obs, info = env.reset()
    assert masked > 0 and grasped_or_placed > 0, (masked, grasped_or_placed)
    assert deictic.OVERT_MASK.tolist() == [1] * 8 + [0] * 6
    assert deictic.ACTION_NAMES[0] == "grasp" and len(deictic.ACTION_NAMES) == 14


def test_ansi_render_draws_the_pile_with_its_markers():
    with pytest.raises(deictic.ResetNeeded, match="render"):
        deictic.BlocksEnv(render_mode="ansi").render()
    env = gym.make("deictic/Blocks-v0", render_mode="ansi")
    _, info = env.reset(seed=1991)
    text = env.render()
    assert info["pile"] == "grrr"
    assert text.startswith("hand: (empty)\nr+*\nr\nr\ng\n==== table\n")
    env.unwrapped.step(5)  # action-to-table
    assert "==== table+" in env.render()
    chain = gym.make("deictic/Chain-v0", render_mode="ansi")
    chain.reset()
    chain.step(1)
    assert chain.render().startswith("s0 [s1] s2 s3 s4 s5 s6 g\n")
    assert gym.make("deictic/Blocks-v0").unwrapped.render_mode is None


def test_task_keyword_arguments_reach_the_task():
    env = deictic.BlocksEnv(n_blocks=6, goal_reward=10.0)
    _, info = env.reset(seed=1)
    assert sum(len(s) for s in info["pile"].split(" ")) == 6
    assert 'goal_reward = 10.0' in env.config_toml
    table = deictic.BlocksEnv(perception={"start": "table"}, obs_mode="aspects")
    obs, _ = table.reset(seed=1)
    assert obs["action_is_block"] == 0 and obs["attention_is_block"] == 0
    unbiased = deictic.BlocksEnv(generator={"kind": "unbiased", "n_blocks": 3})
    assert 'kind = "unbiased"' in unbiased.config_toml
    assert "\nn_quit = 40\n" in deictic.BlocksEnv("lion-nquit40").config_toml


def test_the_goal_keyword_sets_the_task_and_its_piles():
    env = deictic.BlocksEnv(goal="green-on-blue")
    assert 'goal = "green-on-blue"' in env.config_toml
    for seed in range(20):
        _, info = env.reset(seed=seed)
        # Every start pile has a blue block and green not yet on one.
        assert "b" in info["pile"] and "bg" not in info["pile"], info["pile"]
    check_env(gym.make("deictic/Blocks-v0", goal="clear-green-and-red").unwrapped)
    # Grasping a clear green block ends the paper's trial, not this one (the hand must be empty).
    env = deictic.BlocksEnv(goal="clear-green-and-red")
    for seed in range(200):
        _, info = env.reset(seed=seed)
        if any(stack.endswith("g") for stack in info["pile"].split(" ")):
            break
    env.step(3)  # action-to-green
    _, reward, terminated, _, _ = env.step(0)  # grasp: works, green is clear
    assert "hand:g" in env.pile()
    assert (reward, terminated) == (0.0, False)


def test_the_papers_goal_can_be_asked_for_and_set_back():
    # `hold-green` is the default: given, it is accepted, and it sets another goal's config back.
    assert deictic.BlocksEnv(goal="hold-green").config_toml == deictic.BlocksEnv().config_toml
    back = deictic.BlocksEnv(config="lion-green-on-blue", goal="hold-green")
    assert "goal =" not in back.config_toml
    # A pile whose green block is clear: grasping it is the paper's goal.
    seed = next(s for s in range(200) if back.reset(seed=s)[1]["class"] == 0)
    back.reset(seed=seed)
    back.step(3)  # action-to-green
    _, reward, terminated, _, _ = back.step(0)  # grasp
    assert terminated and reward == 5000.0


def test_environments_refuse_to_be_copied_or_pickled():
    import copy
    import pickle

    for env in (deictic.BlocksEnv(), deictic.ChainEnv(), deictic.VectorEnv(2)):
        env.reset(seed=0)
        name = type(env).__name__
        for how in (copy.copy, copy.deepcopy, pickle.dumps):
            with pytest.raises(TypeError, match=f"{name} cannot be"):
                how(env)


def test_an_unaliased_chain_may_be_short():
    env = deictic.ChainEnv(aliased=False, length=3)
    assert "\nlength = 3\n" in env.config_toml and "aliased = false" in env.config_toml
    env.reset(seed=0)
    with pytest.raises(ValueError, match="task.length = 3: must be in 6..=255 with task.aliased = true"):
        deictic.ChainEnv(aliased=True, length=3)


def test_decode_aspects_refuses_what_is_not_an_internal_state():
    env = deictic.BlocksEnv(obs_mode="aspects")
    _, info = env.reset(seed=0)
    assert deictic.decode_aspects(np.uint32(info["internal_state"])) == deictic.decode_aspects(
        info["internal_state"]
    )
    for bad in (-1, 2**20, 2**40, True, 1.0, "3", None):
        with pytest.raises(ValueError, match=r"state = .*: must be an integer in 0..2\*\*20"):
            deictic.decode_aspects(bad)


def test_noise_keyword_arguments_slip_and_jitter_as_the_config_says():
    env, info = easy_env(noise={"slip": 1.0})
    assert "[task.noise]\nslip = 1.0\n" in env.config_toml
    env.step(3)  # action-to-green
    for _ in range(5):
        _, reward, terminated, _, _ = env.step(0)  # grasp: always slips
        assert (reward, terminated) == (0.0, False)
        assert env.pile() == info["pile"]
    rewards = set()
    jittered = deictic.BlocksEnv(noise={"jitter": 0.05})
    for seed in range(200):
        _, info = jittered.reset(seed=seed)
        if info["class"] != 0:
            continue
        jittered.step(3)
        _, reward, terminated, _, _ = jittered.step(0)
        assert terminated and 4750.0 <= reward < 5250.0, reward
        rewards.add(reward)
    assert len(rewards) > 10
    # Off, nothing is drawn: the same rewards and piles as without the keyword.
    plain, quiet = deictic.BlocksEnv(), deictic.BlocksEnv(noise={"slip": 0.0, "jitter": 0.0})
    for seed in range(5):
        assert plain.reset(seed=seed)[1]["pile"] == quiet.reset(seed=seed)[1]["pile"]
        for a in (3, 0, 5, 1):
            one, two = plain.step(a)[1:4], quiet.step(a)[1:4]
            assert one == two
            if one[1] or one[2]:
                break


BAD = [
    (dict(n_blocks=0), ["task.generator.n_blocks", "1..=10000"]),
    (dict(n_quit=0), ["n_quit = 0", "1..=1000000"]),
    (dict(max_actions=2), ["max_actions = 2", "n_quit"]),
    (dict(goal_reward=-1.0), ["task.goal_reward"]),
    (dict(goal_reward="x"), ["task.goal_reward", "expected f64"]),
    (dict(perception={"scan_order": "zigzag"}), ["task.perception.scan_order", "left-to-right-top-down"]),
    (dict(perception={"bogus": 1}), ["task.perception.bogus", "held_in_scene"]),
    (dict(perception="table"), ["perception", "dict"]),
    (dict(generator={"kind": "foo"}), ["task.generator.kind", "class-uniform"]),
    (dict(generator=4), ["generator", "dict"]),
    (dict(noise={"slip": 2.0}), ["task.noise.slip", "[0, 1]"]),
    (dict(noise={"slp": 0.1}), ["task.noise.slp"]),
    (dict(noise=0.05), ["noise", "dict"]),
    (dict(goal="stack-all"), ["task.goal", "green-on-blue"]),
    (dict(goal="green-on-blue", n_blocks=1), ["task.goal", "2 to 5 blocks"]),
    (dict(obs_mode="pixels"), ["obs_mode", "'bits'", "'aspects'", "'full'"]),
    (dict(render_mode="human"), ["render_mode", "'ansi'"]),
    (dict(run=-1), ["run = -1"]),
    (dict(config="nope"), ["config", "lion-outliers"]),
    (dict(config="chain-fixed"), ["config", "blocks task"]),
    (dict(colour="red"), ["colour", "allowed", "n_quit"]),
    (dict(n_blocks=2**70), ["task.generator.n_blocks"]),
]


@pytest.mark.filterwarnings("ignore:.*render_mode='human'")
@pytest.mark.parametrize("kwargs,words", BAD)
def test_bad_keyword_arguments_raise_value_error_naming_them(kwargs, words):
    with pytest.raises(ValueError) as e:
        gym.make("deictic/Blocks-v0", **kwargs)
    for w in words:
        assert w in str(e.value), (w, str(e.value))
    assert "TOML parse error" not in str(e.value)
    # Nor the line of the generated config text the caller never wrote.
    assert "at line" not in str(e.value)


def test_bad_chain_arguments_and_actions_raise_value_error():
    with pytest.raises(ValueError, match="task.length = 3: must be in 6..=255"):
        deictic.ChainEnv(length=3)
    with pytest.raises(ValueError, match="obs_mode = 'bits'"):
        deictic.ChainEnv(obs_mode="bits")
    env = deictic.BlocksEnv()
    env.reset(seed=0)
    for bad in (14, -1, 2.5, "grasp", True, np.array([1, 2]), 2**63, -(2**63) - 1, 2**64,
                np.uint64(2**64 - 1)):
        with pytest.raises(ValueError, match="action"):
            env.step(bad)
    for bad in ("run", 5, [("run", 1)]):
        with pytest.raises(ValueError, match="options = .*: must be None or a dict"):
            env.reset(seed=1, options=bad)
    with pytest.raises(ValueError, match="reset options: unknown keyword argument 'runs'"):
        env.reset(options={"runs": 1})
    for bad in (-1, 2**63, 2**64, 1.5, True, "7"):
        with pytest.raises(ValueError, match=r"seed = .*: must be an integer in 0..2\*\*63"):
            env.reset(seed=bad)
    with pytest.raises(ValueError, match=r"action = 2: must be an integer in 0..2"):
        deictic.ChainEnv().step(2)


def test_step_needs_a_reset_first_and_after_each_trial():
    """The bare classes refuse a step before the first reset and after a trial ended (the goal
    would otherwise be paid again), with Gymnasium's ResetNeeded, which is also a ValueError."""
    import gymnasium as gym

    for env in (deictic.BlocksEnv(), deictic.ChainEnv()):
        with pytest.raises(ValueError, match=r"step\(\) before reset\(\)"):
            env.step(0)
        with pytest.raises(gym.error.ResetNeeded):
            env.step(0)
    chain = deictic.ChainEnv()
    chain.reset(seed=0)
    rewards = [chain.step(1)[1] for _ in range(7)]
    assert rewards[-1] == 5000.0, "g reached on the 7th a_r"
    with pytest.raises(ValueError, match="after the trial ended"):
        chain.step(1)
    chain.reset()
    assert chain.step(1)[1] == 0.0, "a reset starts the next trial"
    short = deictic.BlocksEnv(n_quit=2)
    short.reset(seed=3)
    results = [short.step(5)[2:4] for _ in range(2)]
    assert results[-1] == (False, True), results
    with pytest.raises(ValueError, match="after the trial ended"):
        short.step(5)


def test_numpy_scalars_are_taken_as_the_numbers_they_hold():
    plain = deictic.BlocksEnv(n_blocks=5, n_quit=40, goal_reward=100.0)
    numpy = deictic.BlocksEnv(
        n_blocks=np.int64(5), n_quit=np.int32(40), goal_reward=np.float32(100.0)
    )
    assert numpy.config_toml == plain.config_toml
    toml = deictic.config_toml("lion", **{"learner.alpha": np.float64(0.25), "runs": np.int64(3)})
    assert "alpha = 0.25" in toml and "runs = 3" in toml
    with pytest.raises(ValueError, match="n_blocks: give it inside generator"):
        deictic.BlocksEnv(n_blocks=5, generator={"n_blocks": 3})


def test_a_blocks_environment_checks_the_task_not_a_learner():
    """A trial shorter than the lion's perceptual cycle is a valid environment: its config's
    learner is the random agent's, which has no cycle to fit into max_actions."""
    env = deictic.BlocksEnv(n_quit=1, max_actions=3)
    env.reset(seed=0)
    assert 'kind = "random"' in env.config_toml
    steps = [env.step(8)[3] for _ in range(3)]
    assert steps == [False, False, True], "truncated at max_actions = 3"


def test_an_environment_may_be_used_from_another_thread():
    """The native classes are Send + Sync: made in one thread and stepped in another, an
    environment gives what it gives in one thread (they were pyo3 `unsendable`, and panicked)."""
    import threading

    def trial(env):
        env.reset(seed=5)
        out = []
        for i in range(200):
            out.append(env.step(i % 14)[1:4])
            if out[-1][1] or out[-1][2]:
                break
        return out

    here = trial(deictic.BlocksEnv())
    made, there = [], []
    maker = threading.Thread(target=lambda: made.append(deictic.BlocksEnv()))
    maker.start()
    maker.join()
    stepper = threading.Thread(target=lambda: there.extend(trial(made[0])))
    stepper.start()
    stepper.join()
    assert there == here and len(here) > 1
    vec = deictic.VectorEnv(2)
    vec.reset(seed=0)
    steps = []
    t = threading.Thread(target=lambda: steps.append(vec.step(np.zeros(2, dtype=np.int64))))
    t.start()
    t.join()
    assert steps[0][1].shape == (2,)
