"""A Robot shared between threads gives the sequential results bit for bit (issue 13, item 5).

Before, ``robot.data`` was one ``pin.Data`` for every thread: two threads calling
``slotine_li_regressor`` on one robot got 229 wrong results in 40,000, and two ``simulate()``
runs sharing robots differed from the sequential result in 2 trials of 6. The switch interval
is made tiny here so that threads interleave between Pinocchio calls as often as possible.
"""

from __future__ import annotations

import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from functools import partial

import numpy as np
import pytest

import scara_pin as sp
from scara_pin.control.computed_torque import ComputedTorqueController
from scara_pin.control.references import hold
from scara_pin.control.terminal_sliding import TerminalSlidingController
from scara_pin.model.regressor import slotine_li_regressor
from scara_pin.sim.simulator import simulate

THREADS = 4
CALLS = 150


@pytest.fixture
def fast_switching():
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    yield
    sys.setswitchinterval(old)


def _states(robot, n, seed):
    gen = np.random.default_rng(seed)
    return [tuple(gen.uniform(-1.0, 1.0, robot.nv) for _ in range(4)) for _ in range(n)]


def _work(robot, states):
    """The three kinds of call that share data: regressor, M, FK, each over its own states."""
    out = []
    for q, v, v_ref, a_ref in states:
        out.append(slotine_li_regressor(robot, q, v, v_ref, a_ref))
        out.append(sp.mass_matrix(robot, q))
        out.append(sp.forward_kinematics(robot, q))
    return out


def test_each_thread_has_its_own_data_and_keeps_it():
    robot = sp.load_scara()
    main = robot.data
    assert robot.data is main
    seen = []

    def grab():
        seen.append((robot.data, robot.data))

    threads = [threading.Thread(target=grab) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(a is b for a, b in seen)
    assert len({id(main), *(id(a) for a, _ in seen)}) == 4


def test_copies_do_not_share_data():
    robot = sp.load_scara()
    assert robot.copy().data is not robot.data


def test_shared_robot_calls_match_the_sequential_results(fast_switching):
    robot = sp.load_scara()
    inputs = [_states(robot, CALLS, seed) for seed in range(THREADS)]
    expected = [_work(robot, s) for s in inputs]
    with ThreadPoolExecutor(THREADS) as pool:
        got = list(pool.map(lambda s: _work(robot, s), inputs))
    mismatches = sum(not np.array_equal(a, b) for e, g in zip(expected, got) for a, b in zip(e, g))
    assert mismatches == 0


@pytest.mark.parametrize("controller", ["ctc", "tsm"])
def test_shared_robots_in_simultaneous_simulations_match_the_sequential_runs(fast_switching, controller):
    """Eight runs on one plant and one nominal robot, four at a time.

    With one shared data the runs race only where the simulator reads ``data`` between two
    Pinocchio calls (the tool positions), so this catches the old bug in some trials only;
    the test above catches it every time.
    """
    nominal = sp.load_scara()
    plant = nominal.copy(name="plant")
    q_hold = np.array([0.2, 1.5, 1.5, 0.0])

    def run(offset):
        make = ComputedTorqueController if controller == "ctc" else partial(TerminalSlidingController, rho=0.0)
        q0 = q_hold + offset * np.array([0.02, -0.02, 0.01, 0.005])
        res = simulate(plant, make(nominal), hold(q_hold), duration=0.05, q0=q0)
        return np.hstack([res.q, res.v, res.tau, res.x, res.x_ref])

    offsets = [1.0, -1.0, 0.5, -0.5, 0.25, -0.25, 0.75, -0.75]
    expected = [run(o) for o in offsets]
    with ThreadPoolExecutor(THREADS) as pool:
        got = list(pool.map(run, offsets))
    assert all(np.array_equal(e, g) for e, g in zip(expected, got))
