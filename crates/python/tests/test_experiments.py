"""`deictic.run` against the `deictic` binary's trials.csv, and `deictic.consistency` against the
counts docs/model.md (section 8a) gives."""

import csv
import os
import pathlib
import subprocess

import numpy as np
import pytest

import deictic

ROOT = pathlib.Path(__file__).resolve().parents[3]


def deictic_binary():
    """The `deictic` binary: $DEICTIC_BIN, else one the workspace built."""
    if os.environ.get("DEICTIC_BIN"):
        return os.environ["DEICTIC_BIN"]
    for profile in ("release", "debug"):
        path = ROOT / "target" / profile / "deictic"
        if path.is_file():
            return str(path)
    return None


@pytest.mark.skipif(deictic_binary() is None, reason="no deictic binary built (set DEICTIC_BIN)")
def test_run_gives_the_records_of_deictic_run(tmp_path):
    subprocess.run(
        [deictic_binary(), "run", "lion", "--runs", "3", "--trials", "40", "--seed", "5",
         "--out", str(tmp_path / "lion"), "--quiet"],
        check=True,
    )
    with open(tmp_path / "lion" / "trials.csv") as f:
        rows = list(csv.DictReader(f))
    records = deictic.run("lion", runs=3, trials=40, seed=5, threads=2)
    assert len(rows) == 120 and len(records["run"]) == 120
    for name in rows[0]:
        assert records[name].tolist() == [int(r[name]) for r in rows], name


@pytest.mark.skipif(deictic_binary() is None, reason="no deictic binary built (set DEICTIC_BIN)")
def test_run_gives_the_evaluation_trials_of_deictic_run(tmp_path):
    subprocess.run(
        [deictic_binary(), "run", "lion-evaluated", "--runs", "2", "--trials", "100",
         "--out", str(tmp_path / "ev"), "--quiet"],
        check=True,
    )
    with open(tmp_path / "ev" / "evaluation.csv") as f:
        rows = list(csv.DictReader(f))
    records = deictic.run("lion-evaluated", runs=2, trials=100, threads=2)
    evaluation = records["evaluation"]
    assert len(rows) > 0 and len(evaluation["run"]) == len(rows)
    for name in rows[0]:
        assert evaluation[name].astype(int).tolist() == [int(r[name]) for r in rows], name
    assert "evaluation" not in deictic.run("lion", runs=1, trials=5)
    records["steps"][0] += 1  # the arrays are the caller's


def test_ctrl_c_stops_a_run_and_raises_keyboard_interrupt():
    import _thread
    import threading
    import time

    # A run of about a minute on one thread; the interrupt comes after 0.5 s.
    timer = threading.Timer(0.5, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        deictic.run("lion", runs=2000, threads=1)
    timer.join()
    assert time.monotonic() - start < 20


def test_run_columns_and_thread_count_independence():
    a = deictic.run("lion", runs=4, trials=30, threads=1)
    b = deictic.run("lion", runs=4, trials=30, threads=3)
    assert a["config"] == b["config"]
    for name, column in a.items():
        if name != "config":
            assert (column == b[name]).all(), name
    assert a["run"].tolist() == [r for r in range(4) for _ in range(30)]
    assert a["solved"].dtype == np.bool_ and a["steps"].dtype == np.dtype("<u4")
    assert ((a["steps"] <= 30) & (a["steps"] >= a["optimal_steps"] * a["solved"])).all()
    assert "runs = 4" in a["config"] and "trials = 30" in a["config"]
    q = deictic.run("plain-q", runs=1, trials=5, overrides={"learner.alpha": 0.25})
    assert "alpha = 0.25" in q["config"]


def test_run_of_a_chain_experiment_and_a_toml_text():
    toml = deictic.config_toml("chain-fixed").replace("trials = 2000", "trials = 50")
    r = deictic.run(toml, runs=2)
    assert r["values"].shape == (100, 7) and r["greedy"].shape == (100, 7)
    assert (r["greedy"] == 1).all(), "the policy is held at a_r"
    # V_I of s6 approaches R(g) = 5000 from below.
    assert 0 < r["values"][-1, 6] <= 5000


def test_overrides_may_change_a_tables_kind_in_any_order():
    # Another learner kind starts the learner table afresh: the lion's fields are not kept.
    text = deictic.config_toml("lion", **{"learner.kind": "random"})
    assert '[learner]\nkind = "random"\n' in text and "alpha" not in text.split("[learner]")[1]
    r = deictic.run("lion", runs=1, trials=3, overrides={"learner": {"kind": "random"}})
    assert (r["perceptual_actions"] == 0).all()
    # A kind and its fields, in either order.
    for order in (("learner.kind", "learner.lambda"), ("learner.lambda", "learner.kind")):
        values = {"learner.kind": "sarsa-lambda", "learner.lambda": 0.5}
        text = deictic.config_toml("lion", **{k: values[k] for k in order})
        assert 'kind = "sarsa-lambda"' in text and "\nlambda = 0.5\n" in text, text
    # A learner's kind and its suppression's, in either order: the outer kind goes first, so
    # the inner setting is kept (or its missing field named), never silently dropped.
    lion_partial = {"learner.kind": "lion",
                    "learner.suppression": {"kind": "partial", "fraction": 0.9}}
    for order in (list(lion_partial), list(reversed(list(lion_partial)))):
        text = deictic.config_toml("plain-q", **{k: lion_partial[k] for k in order})
        assert 'kind = "partial"' in text and "fraction = 0.9" in text, (order, text)
    nested = {"learner.suppression.kind": "partial", "learner": {"kind": "lion"}}
    for order in (list(nested), list(reversed(list(nested)))):
        with pytest.raises(ValueError, match="fraction"):
            deictic.config_toml("lion", **{k: nested[k] for k in order})
    # A table without its kind changes the named fields of the config's own kind.
    text = deictic.config_toml("lion-outliers", **{"task.generator": {"n_blocks": 5}})
    assert 'kind = "outliers"' in text and "\nn_blocks = 5\n" in text, text
    assert "\nmax_outliers = 20\n" in text
    # One that names its kind replaces the table, the other fields at their defaults.
    unbiased = {"kind": "unbiased", "n_blocks": 4}
    text = deictic.config_toml("lion-outliers", **{"task.generator": unbiased})
    assert 'kind = "unbiased"' in text and "outliers" not in text.split("[task.generator]")[1]


def test_run_refuses_bad_input_with_value_error():
    for kwargs, message in [
        (dict(runs=0), "runs = 0: must be in 1..=1000000"),
        (dict(trials=2.5), "trials = 2.5: must be an integer"),
        (dict(threads=0), "threads = 0"),
        (dict(threads=100_000), r"threads = 100000: must be in 1..=1024"),
        (dict(threads=2**64), r"threads = .*: must be in 1..=1024"),
        (dict(overrides="x"), "overrides = 'x': must be a dict of dotted TOML paths"),
        (dict(overrides=5), "overrides = 5: must be a dict"),
        (dict(overrides={1: 2}), "overrides = .*: must be a dict"),
        (dict(overrides=[("runs", 1)]), "overrides = .*: must be a dict"),
        (dict(overrides={"learner.alpha": 2}), r"learner.alpha = 2: must be in \(0, 1\]"),
        (dict(overrides={"learner.beta": 2}), "learner.beta"),
    ]:
        with pytest.raises(ValueError, match=message):
            deictic.run("lion", **kwargs)
    with pytest.raises(ValueError, match="known|named experiment"):
        deictic.run("lion-typo")
    with pytest.raises(ValueError, match="cannot read the config file"):
        deictic.run("/no/such/folder/lion.toml")
    with pytest.raises(ValueError, match="config = None"):
        deictic.config_toml(None)


def test_consistency_of_the_blocks_task_gives_the_documented_counts():
    a = deictic.consistency("blocks")
    assert (a["n_internal"], a["n_consistent"]) == (960, 542)
    assert (a["n_decisions"], a["n_consistent_decisions"]) == (7680, 4098)
    assert len(a["world_states"]) == 1582 and a["n_unrepresentable"] == 268
    assert a["internal"]["n_pairs"].sum() == 7910
    assert a["action_names"][0] == "grasp" and len(a["action_names"]) == 8
    table = deictic.consistency("blocks", perception={"start": "table"})
    assert table["n_consistent"] == 542, "both start bindings reach the same states"


def test_consistency_of_the_aliased_chain():
    a = deictic.consistency("chain")
    assert a["n_unrepresentable"] == 2
    lost = [w for w, ok in zip(a["world_states"], a["representable"]) if not ok]
    assert lost == ["s2", "s5"]
    d = a["decisions"]
    at_25 = d["state"] == 2
    assert d["q_min"][at_25].tolist() == pytest.approx([1310.72, 2048.0])
    assert d["q_max"][at_25].tolist() == pytest.approx([2560.0, 4000.0])
    assert not d["consistent"][at_25].any() and d["consistent"][~at_25].all()
    assert deictic.consistency("chain-transparent")["n_consistent"] == 7
    with pytest.raises(ValueError, match='task = "maze"'):
        deictic.consistency("maze")
    for bad, message in [
        (dict(gamma="0.5"), "gamma = '0.5': must be a number in"),
        (dict(gamma=1.0), "gamma = 1.0"),
        (dict(goal_reward=True), "goal_reward = True: must be a number"),
        (dict(goal_reward=1e300), "goal_reward = 1e[+]?300"),
        (dict(goal_reward=None), "goal_reward = None"),
    ]:
        with pytest.raises(ValueError, match=message):
            deictic.consistency("chain", **bad)
    with pytest.raises(ValueError, match="perception = \\[\\]: must be a dict"):
        deictic.consistency("blocks", n_blocks=2, perception=[])
    assert deictic.consistency("chain", gamma=np.float64(0.8))["n_consistent"] == 5
    # Exact values are compared relative to their size: no γ in (0, 1) and no goal reward
    # changes the verdicts (docs/model.md section 8a).
    for kwargs in (dict(gamma=0.1), dict(gamma=0.01), dict(goal_reward=1e-10)):
        assert deictic.consistency("chain", **kwargs)["n_consistent"] == 5, kwargs
        assert deictic.consistency("blocks", n_blocks=3, **kwargs)["n_consistent"] == (
            deictic.consistency("blocks", n_blocks=3)["n_consistent"]
        ), kwargs
    with pytest.raises(ValueError, match="n_blocks = 7"):
        deictic.consistency("blocks", n_blocks=7)
    with pytest.raises(ValueError, match="task.perception.scan_order"):
        deictic.consistency("blocks", perception={"scan_order": "zigzag"})


def test_run_and_consistency_release_the_gil():
    import threading

    for work in (
        lambda: deictic.run("lion", runs=2, trials=20000, threads=1),
        lambda: [deictic.consistency("blocks", n_blocks=5) for _ in range(2)],
    ):
        thread = threading.Thread(target=work)
        count = 0
        thread.start()
        while thread.is_alive():
            count += 1
        thread.join()
        # Holding the GIL, the call would leave this loop a handful of turns at most.
        assert count > 10_000, count
