"""The Gymnasium environments: the checker, seeding, the vector env against single envs."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import shipland
import shipland.gym


def test_the_environment_passes_gymnasiums_checker_without_warnings(recwarn):
    env = gym.make(shipland.gym.ENV_ID)
    check_env(env.unwrapped)
    assert [str(w.message) for w in recwarn if "gymnasium" in str(w.filename)] == []


def test_the_first_observation_is_on_the_reference_and_seeded_resets_repeat():
    env = shipland.gym.ShipLandingEnv()
    o1, info = env.reset(seed=7)
    o2, _ = env.reset(seed=7)
    np.testing.assert_array_equal(o1, o2)
    assert info["episode_seed"] == 7
    # a landing starts on its reference: the tracking error entries are exactly zero
    np.testing.assert_array_equal(o1[6:12], np.zeros(6, dtype=np.float32))


def run_episode(env, seed, steps, rng_seed):
    rng = np.random.default_rng(rng_seed)
    out = [env.reset(seed=seed)[0]]
    for _ in range(steps):
        o, r, term, trunc, _ = env.step(rng.uniform(-1, 1, 3).astype(np.float32))
        out.append(np.append(o, [r, term, trunc]))
        if term or trunc:
            out.append(env.reset()[0])
    return out


def test_a_seeded_sequence_of_episodes_repeats_and_another_seed_differs():
    env = shipland.gym.ShipLandingEnv(randomize=True)
    a = run_episode(env, 3, 600, 0)
    b = run_episode(env, 3, 600, 0)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    c = run_episode(env, 4, 600, 0)
    # another seed draws another scenario from the dispersion: the first observations already differ
    assert not np.array_equal(a[0], c[0])


def vz_change(action, n, a_max):
    # without drag, so that the command alone moves the vehicle
    s = shipland.Scenario.preset("paper").set("uav.drag_area_m2", [0.0, 0.0, 0.0])
    env = shipland.gym.ShipLandingEnv(s, max_accel_mps2=a_max)
    o0, _ = env.reset(seed=1)
    for _ in range(n):
        o, *_ = env.step(np.array(action, dtype=np.float32))
    # err_vz: the UAV's vertical velocity less the reference's, which is steady on the glide slope
    return float(o[11] - o0[11])


def test_a_full_action_commands_max_accel_on_top_of_gravity():
    n, a_max, tau_s = 25, 4.0, 0.04  # 0.5 s; the paper preset's actuator_time_constant_s
    up, hover = vz_change([0, 0, 1], n, a_max), vz_change([0, 0, 0], n, a_max)
    t = n * 0.02
    # a first-order lag's step response, integrated: Δv = a_max (T − τ (1 − e^(−T/τ))) = 1.84 m/s; the control
    # tick's delay (up to 2 ms, 0.4 %) stays inside 1 %, where a wrong scale or lag is off by far more
    expected = a_max * (t - tau_s * (1 - np.exp(-t / tau_s)))
    assert abs(up / expected - 1) < 0.01
    # action 0 holds the weight exactly: the vertical velocity does not change, where a missing gravity term would
    # change it by g T = 4.9 m/s
    assert abs(hover) < 1e-6


def test_the_episode_ends_with_a_summary_and_a_terminal_reward():
    env = shipland.gym.ShipLandingEnv()
    env.reset(seed=0)
    for _ in range(5000):
        # no action: gravity compensated, wind drag not; the UAV drifts off its reference until the run diverges
        _, r, term, trunc, info = env.step(np.zeros(3, dtype=np.float32))
        if term or trunc:
            break
    assert term and not trunc
    assert info["summary"]["outcome"] == "diverged"
    assert r <= -100.0
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3, dtype=np.float32))


def test_the_vector_env_equals_single_envs():
    n, steps = 3, 900
    vec = shipland.gym.ShipLandingVecEnv(n)
    singles = [shipland.gym.ShipLandingEnv() for _ in range(n)]
    rng = np.random.default_rng(11)
    obs, _ = vec.reset(seed=20)
    so = [e.reset(seed=20 + i)[0] for i, e in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.stack(so))
    done = [False] * n
    resets = 0
    for _ in range(steps):
        a = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
        obs, rew, term, trunc, infos = vec.step(a)
        for i, e in enumerate(singles):
            if done[i]:  # next-step autoreset: the vector env resets this env now and ignores its action
                o, r, te, tr = e.reset()[0], 0.0, False, False
                resets += 1
            else:
                o, r, te, tr, _ = e.step(a[i])
            np.testing.assert_array_equal(obs[i], o)
            assert (rew[i], term[i], trunc[i]) == (r, te, tr)
            done[i] = te or tr
    # random actions leave the reference within a few hundred steps: the comparison went through autoresets
    assert resets >= n
