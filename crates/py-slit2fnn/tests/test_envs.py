"""The Gymnasium environment: it conforms (``check_env``), and a rollout is
step for step the run ``simulate`` makes with the same torques."""

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import slit2fnn  # noqa: E402
import slit2fnn.gym as sgym  # noqa: E402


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
    assert env.action_space.high.tolist() == [sgym.DEFAULT_TORQUE_LIMIT] * 3


def test_a_pd_policy_is_the_pd_run_step_for_step():
    env = sgym.DeltaTrackingEnv(preset="sim3")
    qs, _, rewards, terminated, truncated, info = rollout(env, lambda o: 80 * o[12:15] + 5 * o[15:18])
    sim = slit2fnn.simulate(preset="sim3", controller="pd")
    assert (terminated, truncated) == (False, True) and len(qs) == 8000
    assert np.array_equal(qs, sim["q"])
    assert info["report"]["rmse_joint_rad"] == sim["rmse_joint_rad"]
    # The reward is -|e|^2 - w |tau|^2 of the next step.
    e = sim["q_ref"][1] - sim["q"][1]
    assert rewards[0] == pytest.approx(-(e @ e) - sgym.DEFAULT_TORQUE_WEIGHT * (sim["tau"][0] @ sim["tau"][0]), rel=1e-12)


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
    obs, r, terminated, truncated, info = env.step(np.zeros(3))
    assert terminated
    fresh = sgym.DeltaTrackingEnv(preset="sim1")
    fresh.reset()
    with pytest.raises(ValueError, match="finite"):
        fresh.step([np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="render_mode"):
        sgym.DeltaTrackingEnv(render_mode="human")
    with pytest.raises(ValueError, match="torque_limit"):
        sgym.DeltaTrackingEnv(torque_limit=0.0)


def _stepped(action):
    env = sgym.DeltaTrackingEnv(preset="sim1", duration=0.02)
    env.reset()
    return env.step(action)


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda: sgym.DeltaTrackingEnv(torque_limit="a"), TypeError, "`torque_limit` must be a number, got 'a'"),
        (lambda: sgym.DeltaTrackingEnv(torque_weight=None), TypeError, "`torque_weight` must be a number, got None"),
        (lambda: sgym.DeltaTrackingEnv(torque_limit=10**400), ValueError,
         "`torque_limit` is not a number within ±1.7976931348623157e308"),
        (lambda: sgym.DeltaTrackingEnv(residual=3), TypeError, "`residual` must be a built-in controller's name"),
        (lambda: sgym.DeltaTrackingEnv(duration=0.02).reset(options=3), TypeError,
         "`options` must be a dict of `spec` and run_spec's keywords, got 3"),
        (lambda: _stepped([1.0, 2.0]), ValueError, "`action` must be 3 joint torques in N·m, got an array of shape (2,)"),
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
