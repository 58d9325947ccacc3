"""The Gymnasium environment: it conforms (``check_env``), and a rollout is
step for step the run ``simulate`` makes with the same torques."""

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import slit2fnn  # noqa: E402
import slit2fnn.envs as sgym  # noqa: E402


def rollout(env, policy, **reset):
    obs, info = env.reset(**reset)
    qs, actions, rewards = [obs[:3].copy()], [], []
    while True:
        a = policy(obs)
        obs, r, terminated, truncated, info = env.step(a)
        actions.append(np.asarray(a, dtype=float))
        rewards.append(r)
        qs.append(obs[:3].copy())
        if terminated or truncated:
            return np.array(qs[:-1]), np.array(actions), rewards, terminated, truncated, info


def test_the_environment_conforms():
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make(sgym.ENV_ID, preset="sim1", duration=0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # advice on unbounded / unnormalized boxes
        check_env(env.unwrapped)
    assert env.observation_space.shape == (19,) and env.observation_space.dtype == np.float64
    assert len(sgym.OBSERVATION_NAMES) == 19
    assert env.action_space.high.tolist() == [sgym.DEFAULT_ACTION_LIMIT] * 3


def test_a_pd_policy_is_the_pd_run_step_for_step():
    env = sgym.DeltaTrackingEnv(preset="sim3")
    qs, _, rewards, terminated, truncated, info = rollout(env, lambda o: 80 * o[12:15] + 5 * o[15:18])
    sim = slit2fnn.simulate(preset="sim3", controller="pd")
    assert (terminated, truncated) == (False, True) and len(qs) == 8000
    assert np.array_equal(qs, sim["q"])
    assert info["report"]["rmse_joint_rad"] == sim["rmse_joint_rad"]
    # The reward is -|e|^2 - w |tau|^2 of the next step.
    e = sim["q_ref"][1] - sim["q"][1]
    assert rewards[0] == pytest.approx(
        -(e @ e) - sgym.DEFAULT_TORQUE_WEIGHT * (sim["tau"][0] @ sim["tau"][0]), rel=1e-12
    )


def test_a_random_policy_is_the_run_of_the_same_torques():
    rng = np.random.default_rng(5)
    env = sgym.DeltaTrackingEnv(preset="sim1", duration=1.0, residual="pd")
    qs, actions, *_ = rollout(env, lambda o: rng.uniform(-2, 2, 3))

    class Replay:
        """The built-in PD plus the recorded actions, as a Python controller."""

        def __init__(self):
            self.k = 0

        def step(self, t, q, qd, q_ref, qd_ref, qdd_ref):
            a = actions[self.k]
            self.k += 1
            return 80.0 * (q_ref - q) + 5.0 * (qd_ref - qd) + a

    sim = slit2fnn.simulate(preset="sim1", duration=1.0, controller=Replay())
    assert np.array_equal(qs, sim["q"])


def test_residual_slit2fnn_with_no_action_is_slit2fnn():
    env = sgym.DeltaTrackingEnv(preset="sim3", residual="slit2fnn")
    qs, *_, info = rollout(env, lambda o: np.zeros(3))
    sim = slit2fnn.simulate(preset="sim3")
    assert np.array_equal(qs, sim["q"])
    assert info["report"]["rmse_joint_rad"] == sim["rmse_joint_rad"]
    assert info["report"]["guard_counts"] == sim["guard_counts"]


def test_reset_takes_a_description_and_a_seed():
    env = sgym.DeltaTrackingEnv(residual="pd")
    obs, _ = env.reset(options={"spec": slit2fnn.run_spec(preset="sim3"), "duration": 5.0})
    assert obs[18] == 0.0
    for _ in range(4500):
        obs, *_ = env.step(np.zeros(3))
    assert obs[18] == 2.0, "sim 3's payload at 4 s"
    noisy = sgym.DeltaTrackingEnv(preset="sim1", noise=1e-4, residual="pd")
    a, _ = noisy.reset(seed=7)
    b, _ = noisy.reset(seed=7)
    c, _ = noisy.reset(seed=8)
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_leaving_the_workspace_terminates():
    env = sgym.DeltaTrackingEnv(preset="sim1")  # no torque: the arms fall
    _, _, _, terminated, truncated, info = rollout(env, lambda o: np.zeros(3))
    assert terminated and not truncated and "reason" in info
    # A step after the end is refused, whichever way the episode ended.
    with pytest.raises(RuntimeError, match="terminated at t = .*call reset"):
        env.step(np.zeros(3))
    short = sgym.DeltaTrackingEnv(preset="sim1", duration=0.01, residual="pd")
    rollout(short, lambda o: np.zeros(3))
    with pytest.raises(RuntimeError, match="truncated at the run's end.*call reset"):
        short.step(np.zeros(3))
    fresh = sgym.DeltaTrackingEnv(preset="sim1")
    fresh.reset()
    with pytest.raises(ValueError, match="finite"):
        fresh.step([np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="render_mode"):
        sgym.DeltaTrackingEnv(render_mode="human")
    with pytest.raises(ValueError, match="action_limit"):
        sgym.DeltaTrackingEnv(action_limit=0.0)


def _stepped(action):
    env = sgym.DeltaTrackingEnv(preset="sim1", duration=0.02)
    env.reset()
    return env.step(action)


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda: sgym.DeltaTrackingEnv(action_limit="a"), TypeError, "`action_limit` must be a number, got 'a'"),
        (lambda: sgym.DeltaTrackingEnv(torque_weight=None), TypeError, "`torque_weight` must be a number, got None"),
        (
            lambda: sgym.DeltaTrackingEnv(action_limit=10**400),
            ValueError,
            "`action_limit` is not a number within ±1.7976931348623157e308",
        ),
        (lambda: sgym.DeltaTrackingEnv(residual=3), TypeError, "`residual` must be a built-in controller's name"),
        (
            lambda: sgym.DeltaTrackingEnv(duration=0.02).reset(options=3),
            TypeError,
            "`options` must be a dict of `spec` and run_spec's keywords, got 3",
        ),
        (
            lambda: _stepped([1.0, 2.0]),
            ValueError,
            "`action` must be 3 joint torques in N·m, got an array of shape (2,)",
        ),
        (lambda: _stepped(["a", 0, 0]), TypeError, "`action` must be 3 joint torques in N·m, got ['a', 0, 0]"),
    ],
)
def test_a_bad_argument_is_named_as_given(call, error, message):
    with pytest.raises(error) as e:
        call()
    assert str(e.value) == message or str(e.value).startswith(message), str(e.value)


def test_an_action_of_three_torques_in_any_shape_is_taken():
    a, b = _stepped(np.full((1, 3), 0.5)), _stepped([0.5, 0.5, 0.5])
    assert np.array_equal(a[0], b[0]) and a[1] == b[1]


def test_the_old_action_keyword_names_the_new_one():
    with pytest.raises(TypeError, match="`torque_limit` is the actuator's saturation.*`action_limit`"):
        sgym.DeltaTrackingEnv(torque_limit=5.0)


def test_a_normalized_action_space_conforms_without_advice():
    from gymnasium.utils.env_checker import check_env

    env = sgym.DeltaTrackingEnv(preset="sim1", duration=0.2, normalize_action=True, action_limit=10.0)
    assert env.action_space.low.tolist() == [-1.0] * 3 and env.action_space.high.tolist() == [1.0] * 3
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        check_env(env)
    assert not [w for w in seen if "action" in str(w.message).lower()], [str(w.message) for w in seen]
    # An action of 0.5 is half the limit: 5 N·m, as the same torque unnormalized.
    raw = sgym.DeltaTrackingEnv(preset="sim1", duration=0.2, action_limit=10.0)
    env.reset(seed=3)
    raw.reset(seed=3)
    a, b = env.step([0.5, -0.25, 1.0]), raw.step([5.0, -2.5, 10.0])
    assert np.array_equal(a[0], b[0]) and a[1] == b[1]
    # Beyond the bounds both clip: to ±1 normalized, to ±action_limit raw.
    a, b = env.step(np.array([[3.0, -7.0, 0.1]])), raw.step((40.0, -1e9, 1.0))
    assert np.array_equal(a[0], b[0]) and a[1] == b[1]
    assert env._torques[-1] == [10.0, -10.0, 1.0] == raw._torques[-1]
    with pytest.raises(ValueError, match="finite"):
        env.step([0.0, np.nan, 0.0])
    assert env.metadata["render_fps"] == 1000 and env.render() is None


def test_resets_without_a_seed_draw_new_noise_reproducibly():
    env = sgym.DeltaTrackingEnv(preset="sim1", noise=1e-4, residual="pd")
    first, _ = env.reset(seed=11)
    draws = [env.reset()[0] for _ in range(3)]
    assert not any(np.array_equal(draws[0], d) for d in draws[1:]), "each reset draws its own noise"
    again = sgym.DeltaTrackingEnv(preset="sim1", noise=1e-4, residual="pd")
    assert np.array_equal(again.reset(seed=11)[0], first)
    assert all(np.array_equal(again.reset()[0], d) for d in draws), "the draws follow the first seed"


def test_reset_takes_a_preset_as_its_base():
    env = sgym.DeltaTrackingEnv(preset="sim1", residual="pd")
    env.reset(options={"preset": "sim3", "duration": 5.0})
    for _ in range(4500):
        obs, *_ = env.step(np.zeros(3))
    assert obs[18] == 2.0, "sim 3's payload at 4 s"


def _episode_return(env):
    env.reset(seed=1)
    total = 0.0
    while True:
        _, r, terminated, truncated, _ = env.step(np.zeros(3))
        total += r
        if terminated or truncated:
            return total


def test_the_reward_can_leave_the_residual_controllers_torque_free():
    # With the PD residual and no action, the action penalty is zero: the
    # return is the tracking error alone, and the torque penalty is the
    # PD's torque, holding torque and all (the same run as simulate's).
    by_torque = _episode_return(sgym.DeltaTrackingEnv(preset="sim3", residual="pd"))
    by_action = _episode_return(sgym.DeltaTrackingEnv(preset="sim3", residual="pd", penalize="action"))
    sim = slit2fnn.simulate(preset="sim3", controller="pd")
    # Each step's reward takes the error after it; the last step's, the
    # last observed one again (the run has no step after it).
    e = sim["q_ref"] - sim["q"]
    tracking = -float(np.sum(e[1:] * e[1:]) + e[-1] @ e[-1])
    torque = -sgym.DEFAULT_TORQUE_WEIGHT * float(np.sum(sim["tau"] * sim["tau"]))
    assert by_action == pytest.approx(tracking, rel=1e-6, abs=2e-3)
    assert by_torque == pytest.approx(tracking + torque, rel=1e-6, abs=2e-3)
    # The figures the environment's documentation gives.
    assert -110 < by_torque < -100 and -70 < by_action < -60 and -45 < torque < -38


def test_the_reward_can_use_the_true_error_and_hide_the_payload():
    noisy = dict(preset="sim3", residual="pd", noise=1e-3)
    measured = _episode_return(sgym.DeltaTrackingEnv(**noisy, penalize="action"))
    true = _episode_return(sgym.DeltaTrackingEnv(**noisy, penalize="action", reward_error="true"))
    clean = _episode_return(sgym.DeltaTrackingEnv(preset="sim3", residual="pd", penalize="action"))
    assert true != measured and abs(true - clean) < abs(measured - clean)
    hidden = sgym.DeltaTrackingEnv(preset="sim3", observe_payload=False)
    obs, _ = hidden.reset(seed=1)
    assert obs.shape == (18,) and hidden.observation_space.shape == (18,)


def test_leaving_the_workspace_can_cost_a_penalty():
    free = sgym.DeltaTrackingEnv(preset="sim1")
    paid = sgym.DeltaTrackingEnv(preset="sim1", termination_penalty=50.0)
    assert _episode_return(paid) == pytest.approx(_episode_return(free) - 50.0)


@pytest.mark.parametrize("copy_with", ["pickle", "deepcopy"])
def test_an_episode_in_progress_survives_pickling(copy_with):
    import copy
    import pickle

    env = sgym.DeltaTrackingEnv(preset="sim1", residual="slit2fnn", noise=1e-4)
    env.reset(seed=4)
    rng = np.random.default_rng(2)
    for _ in range(300):
        env.step(rng.uniform(-1, 1, 3))
    twin = pickle.loads(pickle.dumps(env)) if copy_with == "pickle" else copy.deepcopy(env)
    for _ in range(200):
        a = rng.uniform(-1, 1, 3)
        x, y = env.step(a), twin.step(a)
        assert np.array_equal(x[0], y[0]) and x[1] == y[1]
    # The generator travels too: the next unseeded resets agree.
    assert np.array_equal(env.reset()[0], twin.reset()[0])


def test_a_step_from_another_thread_is_refused_clearly():
    import threading

    env = sgym.DeltaTrackingEnv(preset="sim1", duration=0.1)
    env.reset(seed=1)
    raised = []

    def other():
        try:
            env.step(np.zeros(3))
        except RuntimeError as e:
            raised.append(str(e))

    t = threading.Thread(target=other)
    t.start()
    t.join()
    assert raised and "another thread" in raised[0]
