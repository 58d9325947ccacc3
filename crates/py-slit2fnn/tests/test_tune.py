"""``slit2fnn.tune``: Optuna's search of a controller's settings for a robot,
resumable from its storage, refusing a storage of another study."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import slit2fnn

optuna = pytest.importorskip("optuna")
mujoco = pytest.importorskip("mujoco")
gymnasium = pytest.importorskip("gymnasium")
tune_mod = pytest.importorskip("slit2fnn.tune")
smj = pytest.importorskip("slit2fnn.mujoco")

PUSHER = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets", "pusher.xml")
PARAMS = {"kp_scale": (0.3, 4.0, "log"), "beta_scale": (0.1, 20.0, "log"), "mf_scale": (0.1, 10.0, "log")}


def pusher():
    return tune_mod.Mujoco(PUSHER, smj.Sines(PUSHER, 0.2, 2.0), duration=4.0)


def test_tune_beats_the_defaults_on_pusher_and_its_first_trial_is_the_defaults():
    r = slit2fnn.tune(pusher(), PARAMS, trials=16, seed=1)
    # The first trial is the defaults: every scale 1, the value track gives.
    assert r["default_params"] == {"kp_scale": 1.0, "beta_scale": 1.0, "mf_scale": 1.0}
    plain = smj.track(PUSHER, smj.Sines(PUSHER, 0.2, 2.0), duration=4.0)
    assert r["default"] == pytest.approx(plain["rmse_after_takeover_mean_rad"], rel=1e-12)
    print(
        f"\n[tune] pusher: defaults {1e3 * r['default']:.3f} mrad, best {1e3 * r['value']:.3f} mrad with {r['params']}"
    )
    assert r["value"] < 0.9 * r["default"]
    assert r["trials"] == 16


def test_a_stopped_study_resumes_from_its_journal(tmp_path):
    store = tmp_path / "pusher.journal"
    seen = []

    def stop_at_three(n, value, params):
        seen.append(params)
        if n == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        slit2fnn.tune(pusher(), PARAMS, trials=6, storage=store, progress=stop_at_three)
    held = optuna.load_study(
        study_name="slit2fnn",
        storage=optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(store))),
    )
    done = [t for t in held.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(done) == 3
    first = [t.params for t in done]
    r = slit2fnn.tune(pusher(), PARAMS, trials=6, storage=store)
    assert r["trials"] == 6
    complete = [t for t in r["study"].trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert [t.params for t in complete[:3]] == first
    # Already done: another call runs nothing.
    again = slit2fnn.tune(pusher(), PARAMS, trials=6, storage=store)
    assert again["trials"] == 6 and again["value"] == r["value"]


def test_a_storage_of_another_study_is_refused_not_mixed(tmp_path):
    store = tmp_path / "t.journal"
    slit2fnn.tune(pusher(), PARAMS, trials=2, storage=store)
    with pytest.raises(ValueError, match="refused, not mixed"):
        slit2fnn.tune(pusher(), {"kp_scale": (0.5, 2.0)}, trials=2, storage=store)
    with pytest.raises(ValueError, match="refused, not mixed"):
        slit2fnn.tune(pusher(), PARAMS, trials=2, storage=store, objective="rmse")
    # A study someone else made under the same name.
    other = tmp_path / "other.journal"
    storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(other)))
    s = optuna.create_study(study_name="slit2fnn", storage=storage)
    s.optimize(lambda t: t.suggest_float("x", 0, 1), n_trials=1)
    with pytest.raises(ValueError, match="not made by slit2fnn.tune"):
        slit2fnn.tune(pusher(), PARAMS, trials=2, storage=other)
    assert len(optuna.load_study(study_name="slit2fnn", storage=storage).trials) == 1


@pytest.mark.parametrize(
    "params, kwargs, message",
    [
        ({}, {}, "params is empty"),
        ({"gain": (1.0, 2.0)}, {}, "unknown tuning parameter 'gain'"),
        ({"kp_scale": (2.0, 1.0)}, {}, "empty range"),
        ({"kp_scale": (0.0, 1.0)}, {}, "needs low > 0"),
        ({"kp_scale": (1.0, float("nan"))}, {}, "empty range"),
        ({"ki_scale": (0.5, 2.0)}, {}, "needs controller 'pid'"),
        ({"kp_scale": (0.5, 2.0)}, {"objective": "speed"}, "objective 'speed'"),
        ({"kp_scale": (0.5, 2.0)}, {"trials": 0}, "trials = 0"),
    ],
)
def test_bad_tuning_input_is_one_clear_line(params, kwargs, message):
    with pytest.raises(ValueError, match=message):
        slit2fnn.tune(pusher(), params, **kwargs)


def test_tune_on_the_delta_and_a_worst_case_over_payloads():
    target = tune_mod.Delta("sim1")
    r = slit2fnn.tune(
        target,
        {"beta_scale": (0.5, 4.0, "log")},
        trials=3,
        draws=[{"payload": 0.0}, {"payload": 2.0}],
        aggregate="worst",
    )
    # The defaults' worst case is the 2 kg payload's after-takeover RMSE.
    runs = [slit2fnn.sim1(payload=p) for p in (0.0, 2.0)]
    values = []
    for run in runs:
        t, e = np.asarray(run["t"]), np.asarray(run["q_ref"]) - np.asarray(run["q"])
        start = run["takeover_time_s"]
        after = t >= start
        values.append(float(np.sqrt((e[after] ** 2).mean(axis=0)).mean()))
    assert r["default"] == pytest.approx(max(values), rel=1e-12)


def test_the_command_line_tunes_and_says_bad_input_in_one_line(tmp_path):
    store = tmp_path / "cli.journal"
    cmd = [sys.executable, "-m", "slit2fnn.tune", "--model", PUSHER, "--duration", "2", "--trials", "3"]
    ok = subprocess.run([*cmd, "--param", "kp_scale=0.5:2", "--storage", str(store)], capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert "best " in ok.stdout and "3 trials" in ok.stdout
    bad = subprocess.run([*cmd, "--param", "kp_scale=2:1"], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stdout.strip().count("\n") == 0, bad.stdout
    assert "empty range" in bad.stdout
    assert "Traceback" not in bad.stderr


def test_the_tuned_baselines_table_runs_and_no_search_ends_worse_than_its_defaults():
    root = Path(__file__).resolve().parents[3]
    out = subprocess.run(
        [sys.executable, str(root / "scripts" / "tuned-baselines")], capture_output=True, text=True, check=True
    ).stdout
    rows = [
        line.split("|")[1:-1] for line in out.splitlines() if line.startswith("| ideal") or line.startswith("| real")
    ]
    assert len(rows) == 8
    doc = (root / "docs" / "REPRODUCTION.md").read_text()
    for cells in rows:
        default, tuned = float(cells[2]), float(cells[3])
        assert tuned <= default, cells
        # The doc's table is this table (its figures, row by row).
        assert "|" + "|".join(cells) + "|" in doc, cells


def test_a_study_stopped_in_its_first_trial_runs_the_defaults_again_on_resume(tmp_path):
    store = tmp_path / "first.journal"

    class Stopped(tune_mod.Mujoco):
        def run(self, params, draw, objective):
            raise KeyboardInterrupt

    stopped = Stopped(PUSHER, smj.Sines(PUSHER, 0.2, 2.0), duration=4.0)
    with pytest.raises(KeyboardInterrupt):
        slit2fnn.tune(stopped, PARAMS, trials=3, storage=store)
    held = optuna.load_study(
        study_name="slit2fnn",
        storage=optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(store))),
    )
    assert [t.state for t in held.trials] == [optuna.trial.TrialState.FAIL]
    r = slit2fnn.tune(pusher(), PARAMS, trials=3, storage=store)
    plain = smj.track(PUSHER, smj.Sines(PUSHER, 0.2, 2.0), duration=4.0)
    assert r["default"] == pytest.approx(plain["rmse_after_takeover_mean_rad"], rel=1e-12)
    assert r["trials"] == 3


def test_trials_run_as_tasks_on_a_dask_cluster_give_the_local_values():
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c,
        distributed.Client(c) as client,
    ):
        remote = slit2fnn.tune(pusher(), PARAMS, trials=4, seed=2, client=client)
    assert remote["trials"] == 4
    # Each trial's value is what the same settings give here.
    for t in remote["study"].trials:
        local = tune_mod._trial_value(pusher(), t.params, [{}], "rmse_after_takeover", "mean")
        assert t.value == local


def test_a_study_of_another_reference_or_duration_is_refused(tmp_path):
    store = tmp_path / "ref.journal"
    slit2fnn.tune(pusher(), PARAMS, trials=1, storage=store)
    other = tune_mod.Mujoco(PUSHER, smj.Sines(PUSHER, 0.1, 2.0), duration=4.0)
    with pytest.raises(ValueError, match="refused, not mixed"):
        slit2fnn.tune(other, PARAMS, trials=2, storage=store)
    longer = tune_mod.Mujoco(PUSHER, smj.Sines(PUSHER, 0.2, 2.0), duration=5.0)
    with pytest.raises(ValueError, match="refused, not mixed"):
        slit2fnn.tune(longer, PARAMS, trials=2, storage=store)
