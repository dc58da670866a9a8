"""Speed of the Python package (BENCHMARKS.md): `python python/benches/bench.py` in a venv with `pip install "./python[gym]"`.

- a single env stepped from Python through `gymnasium.make` (its wrappers included) with random actions, 50 Hz;
- the vector env with 64 envs, stepped in Rust on all cores;
- a Python controller's cost per call, against the built-in law flying the same landing.
Each figure is the best of `--repeat` runs of `--seconds` each.
"""

import argparse
import time

import numpy as np


def single_env(seconds):
    import gymnasium as gym
    import shipland.gym  # noqa: F401  (registers the env)

    env = gym.make("shipland/ShipLanding-v0")
    env.action_space.seed(0)
    acts = [env.action_space.sample() for _ in range(2000)]
    env.reset(seed=1)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for a in acts:
            _, _, term, trunc, _ = env.step(a)
            n += 1
            if term or trunc:
                env.reset()
    return n / (time.perf_counter() - t0)


def vec_env(seconds, num_envs=64):
    """Steps per second of wall time, and per second of this process's CPU time (all threads)."""
    import shipland.gym

    env = shipland.gym.ShipLandingVecEnv(num_envs)
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    acts = [rng.uniform(-1, 1, (num_envs, 3)).astype(np.float32) for _ in range(64)]
    n, t0, c0 = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - t0 < seconds:
        for a in acts:
            env.step(a)
            n += num_envs
    return n / (time.perf_counter() - t0), n / (time.process_time() - c0)


class Null:
    """The cheapest controller: a constant hover force (the binding's own cost per call)."""

    def __init__(self):
        self.f = np.array([0.0, 0.0, 40.0 * 9.80665])
        self.calls = 0

    def update(self, inp):
        self.calls += 1
        return self.f


class Smc:
    """The paper's law without compensation, in numpy (what a researcher's own law costs)."""

    def __init__(self):
        self.calls = 0

    def update(self, inp):
        self.calls += 1
        e_p = inp.position_m - inp.ref_position_m
        e_v = inp.velocity_mps - inp.ref_velocity_mps
        s = e_v + 1.2 * e_p
        return 40.0 * (np.array([0.0, 0.0, 9.80665]) + inp.ref_acceleration_mps2 - 1.2 * e_v - 4.0 * s)


def controller_cost(steps=10_000):
    """A Python controller's cost per call: 20 s of the paper's flight (10,000 physics steps and as many calls at
    500 Hz) stepped with it, less the same stepped with the built-in `smc` (whose own cost is tens of ns a call).
    The divergence limit is lifted so that `Null`'s drifting flight lasts the 20 s too."""
    import shipland

    s = shipland.Scenario.preset("paper").set("simulation.divergence_error_m", 1e4)

    def timed(c):
        sim = shipland.Sim(s, controller=c)
        t0 = time.process_time()  # CPU time of this process: a loaded machine's other work does not count
        sim.step(steps)
        t = time.process_time() - t0
        assert not sim.done and abs(sim.t_s - steps / 500.0) < 1e-9
        return t

    base = min(timed("smc") for _ in range(5))
    out = {}
    for cls in (Null, Smc):
        cs = [cls() for _ in range(5)]
        best = min(timed(c) for c in cs)
        out[cls.__name__] = (best - base) / cs[0].calls * 1e6
    return base, out


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args()
    print(f"single env, 50 Hz, gymnasium.make: {max(single_env(a.seconds) for _ in range(a.repeat)):,.0f} steps/s")
    wall, cpu = max(vec_env(a.seconds) for _ in range(a.repeat))
    print(f"vector env, 64 envs: {wall:,.0f} steps/s ({cpu:,.0f} per CPU-second)")
    base, cost = controller_cost()
    print(f"built-in smc: 20 s of flight in {base * 1e3:.1f} ms of CPU; a Python controller adds per call: "
          + ", ".join(f"{k} {v:.2f} µs" for k, v in cost.items()))
