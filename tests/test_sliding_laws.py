"""The field's sliding laws (issue "The field's sliding laws"): each law's torque against an
independent evaluation of its paper's formula, the implicit steps against the inclusions they
solve, both executors on random plants, tracking on the SCARA and on the UR5, chatter between
the ticks, and the refusals of bad gains."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numerics import circle_scenario

import scara_pin as sp
import scara_pin.study  # noqa: F401  (registers TSM-printed)
from scara_pin.batch.simulate import BatchPlants, simulate_batch
from scara_pin.control import build, catalogue, register
from scara_pin.control.acceleration import AccelerationLaw, joint_gain
from scara_pin.control.controller import ReferencePoint
from scara_pin.control.laws._jit import small
from scara_pin.control.registry import Law
from scara_pin.exceptions import GainError, InvalidInputError, NotAScaraError
from scara_pin.sim import random_plants, simulate
from scara_pin.sim.chatter import increment_sign_change_rate
from scara_pin.study.scenarios import Scenario, run_scenario

#: The catalogue the issue asks for.
FIELD = (
    "CTC", "CTC-I", "DOB-CTC", "TSM", "ITSM", "ITSM-tuned", "ATSM", "ITSM-I", "SMC-BL", "SMC", "SMC-implicit",
    "STA", "STA-implicit", "NFTSM", "NFTSM-implicit", "ISMC", "ISMC-implicit", "GAO",
)  # fmt: skip
#: The acceleration-form laws (one C step each in the kernel).
ACCELERATION = (
    "DOB-CTC", "ITSM-I", "SMC-BL", "SMC", "SMC-implicit", "STA", "STA-implicit", "NFTSM", "NFTSM-implicit",
    "ISMC", "ISMC-implicit", "GAO",
)  # fmt: skip
#: Each implicit law and its explicit twin.
TWINS = {"SMC-implicit": "SMC", "STA-implicit": "STA", "NFTSM-implicit": "NFTSM", "ISMC-implicit": "ISMC",
         "ITSM-I": "SMC", "SMC-BL": "SMC"}  # fmt: skip
DT = 1e-3


def test_the_catalogue_holds_the_fields_names() -> None:
    assert set(FIELD) <= set(catalogue())


# --- each law against an independent evaluation of its formula -----------------------------------


def _sig(x: np.ndarray, g: float) -> np.ndarray:
    return np.sign(x) * np.abs(x) ** g


def _states(rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
    """q, q̇ and a reference whose errors span 1e-8 to 1e-1 (inside and outside every band)."""
    q = rng.uniform(-1.0, 1.0, n)
    v = rng.uniform(-1.0, 1.0, n)
    qd = q - rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-8, -1, n)
    vd = v - rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-8, 0, n)
    ad = rng.uniform(-5.0, 5.0, n)
    return q, v, qd, vd, ad


class Formula:
    """The law's formula evaluated with NumPy from its docs, keeping its own state: a (n,) from e, ė."""

    def __init__(self, name: str, c: AccelerationLaw) -> None:
        self.name, self.c, self.p = name, c, c.params
        self.state: dict[str, np.ndarray] = {}

    def __call__(self, e: np.ndarray, ed: np.ndarray, v: np.ndarray, ad: np.ndarray) -> np.ndarray:
        return getattr(self, self.c.FAMILY.replace("-", "_").lower())(e, ed, v, ad)

    def smc(self, e, ed, v, ad):  # noqa: ANN001, ANN201, ARG002
        lam, k, kd, phi = self.p[:4]
        s = ed + lam * e
        switch = {"explicit": np.sign(s), "boundary-layer": np.clip(s / phi, -1, 1)}.get(self.c.discretisation)
        if switch is None:  # the implicit step: checked against its inclusion in its own test
            switch = np.clip(s / (DT * k), -1, 1)
            return ad - lam * ed - kd * (s - DT * k * switch) / (1 + DT * kd) - k * switch
        return ad - lam * ed - kd * s - k * switch

    def sta(self, e, ed, v, ad):  # noqa: ANN001, ANN201, ARG002
        lam, k1, k2 = self.p[:3]
        s = ed + lam * e
        z = self.state.get("z", np.zeros_like(e))
        if self.c.discretisation == "explicit":
            self.state["z"] = z - DT * k2 * np.sign(s)
            return ad - lam * ed - k1 * np.sqrt(np.abs(s)) * np.sign(s) + z
        w = s + DT * z
        r = np.maximum((np.sqrt((DT * k1) ** 2 + 4 * np.maximum(np.abs(w) - DT * DT * k2, 0)) - DT * k1) / 2, 0)
        zeta = np.where(np.abs(w) <= DT * DT * k2, w / (DT * DT * k2), np.sign(w))
        self.state["z"] = z - DT * k2 * zeta
        return ad - lam * ed - k1 * r * zeta + self.state["z"]

    def nftsm(self, e, ed, v, ad):  # noqa: ANN001, ANN201, ARG002
        k1, k2, g1, g2, k = self.p[:5]
        s = e + k1 * _sig(e, g1) + k2 * _sig(ed, g2)
        eq = _sig(ed, 2 - g2) * (1 + k1 * g1 * np.abs(e) ** (g1 - 1)) / (k2 * g2)
        assert self.c.discretisation == "explicit"  # the implicit one: against its inclusion below
        return ad - eq - k * np.sign(s)

    def ismc(self, e, ed, v, ad):  # noqa: ANN001, ANN201, ARG002
        kp, kv, k = self.p[:3]
        ed0 = self.state.setdefault("ed0", ed.copy())
        z = self.state.get("z", np.zeros_like(e))
        s = ed - ed0 + z
        zeta = np.sign(s) if self.c.discretisation == "explicit" else np.clip(s / (DT * k), -1, 1)
        self.state["z"] = z + DT * (kv * ed + kp * e)
        return ad - kv * ed - kp * e - k * zeta

    def gao(self, e, ed, v, ad):  # noqa: ANN001, ANN201, ARG002
        lam, q, eps = self.p[:3]
        s = ed + lam * e
        return ad - lam * ed - q * s - eps * np.sign(s)

    def dob_ctc(self, e, ed, v, ad):  # noqa: ANN001, ANN201
        kp, kv, omega = self.p[:3]
        xi = self.state.setdefault("xi", v.copy())
        a0 = ad - kv * ed - kp * e
        d_hat = omega * (v - xi)
        self.state["xi"] = xi + DT * a0
        return a0 - d_hat

    def itsm_i(self, e, ed, v, ad):  # noqa: ANN001, ANN201, ARG002
        alpha, beta, p, kl, k = self.p[:5]
        z = self.state.setdefault("z", -(ed + alpha * e) / beta)
        s = ed + alpha * e + beta * z
        zeta = np.clip(s / (DT * k), -1, 1)
        self.state["z"] = z + DT * _sig(e, p)
        return ad - alpha * ed - beta * _sig(e, p) - kl * (s - DT * k * zeta) / (1 + DT * kl) - k * zeta


def _ticks(robot: sp.Robot, name: str, seed: int, ticks: int = 6):
    """(controller, formula, and each tick's (q, v, ref, τ of the law, e, ė)) on random states."""
    rng = np.random.default_rng(seed)
    c = build(name, robot, dt=DT)
    formula = Formula(name, c)
    out = []
    for _ in range(ticks):
        q, v, qd, vd, ad = _states(rng, robot.nv)
        ref = ReferencePoint(q=qd, v=vd, a=ad)
        tau = c.compute(0.0, q, v, ref)
        out.append((q, v, ref, tau, pin.difference(robot.model, qd, q), v - vd, c.state))
    return c, formula, out


EXPLICIT_FORMULAS = ("SMC", "SMC-implicit", "SMC-BL", "STA", "STA-implicit", "NFTSM", "ISMC", "ISMC-implicit",
                     "GAO", "DOB-CTC", "ITSM-I")  # fmt: skip


@pytest.mark.parametrize("robot_name", ["scara", "ur5"])
@pytest.mark.parametrize("name", EXPLICIT_FORMULAS)
def test_the_torque_is_the_formula_through_the_model(scara, example_robots, robot_name, name) -> None:
    robot = scara if robot_name == "scara" else example_robots["ur5"]
    for seed in range(4):
        c, formula, ticks = _ticks(robot, name, seed)
        data = robot.model.createData()
        for q, v, ref, tau, e, ed, _ in ticks:
            a = formula(e, ed, v, ref.a)
            expected = pin.rnea(robot.model, data, q, v, a)
            scale = max(1.0, float(np.abs(expected).max()))
            np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-12 * scale)


def _nominal_step(robot: sp.Robot, q, v, tau) -> np.ndarray:  # noqa: ANN001
    """The nominal loop's q̈ = M̂⁻¹(τ − Ĉ q̇ − Ĝ) = a: the law's acceleration back from its torque."""
    return pin.aba(robot.model, robot.model.createData(), q, v, tau)


@pytest.mark.parametrize("name", ["SMC-implicit", "ISMC-implicit", "ITSM-I"])
def test_the_implicit_selection_solves_its_inclusion(scara, name) -> None:
    """ζ ∈ Sgn(s_{k+1}) with s_{k+1} the nominal prediction: |ζ| ≤ 1, ζ s_{k+1} ≥ 0, ζ = sign(s_{k+1}) off 0."""
    seen = {"inside": 0, "outside": 0}
    for seed in range(20):
        c, _, ticks = _ticks(scara, name, seed, ticks=3)
        k = c.params[1] if name == "SMC-implicit" else c.params[2] if name == "ISMC-implicit" else c.params[4]
        kd = c.params[2] if name == "SMC-implicit" else c.params[3] if name == "ITSM-I" else 0 * k
        for q, v, ref, tau, e, ed, state in ticks:
            s = state[0]
            a = _nominal_step(scara, q, v, tau)
            # the switching value from the torque: a = (the law's smooth part) − K_d s_{k+1} − K ζ
            smooth = {"SMC-implicit": ref.a - c.params[0] * ed,
                      "ISMC-implicit": ref.a - c.params[1] * ed - c.params[0] * e,
                      "ITSM-I": ref.a - c.params[0] * ed - c.params[1] * _sig(e, c.params[2][0])}[name]  # fmt: skip
            # s_{k+1} = (s − T K ζ)/(1 + T K_d) and smooth − a = K_d s_{k+1} + K ζ: two equations in ζ, s_{k+1}
            zeta = ((smooth - a) * (1 + DT * kd) - kd * s) / (k * (1 + DT * kd) - kd * DT * k)
            s_next = (s - DT * k * zeta) / (1 + DT * kd)
            tol = 1e-9 * np.maximum(1.0, np.abs(s))
            assert np.all(np.abs(zeta) <= 1 + 1e-9)
            assert np.all(zeta * s_next >= -tol)
            off = np.abs(s_next) > tol
            np.testing.assert_allclose(zeta[off], np.sign(s_next[off]), atol=1e-9)
            seen["inside"] += int(np.sum(~off))
            seen["outside"] += int(np.sum(off))
    assert seen["inside"] > 5 and seen["outside"] > 5  # both branches of the selection were drawn


def test_the_implicit_super_twisting_solves_its_backward_euler_step(scara) -> None:
    """s_{k+1} = s_k + T u, u = −k₁ |s_{k+1}|^½ ζ + z_{k+1}, z_{k+1} = z_k − T k₂ ζ, ζ ∈ Sgn(s_{k+1})."""
    seen = {"inside": 0, "outside": 0}
    for seed in range(20):
        c, _, ticks = _ticks(scara, "STA-implicit", seed, ticks=4)
        lam, k1, k2 = c.params[:3]
        z = np.zeros(4)
        for q, v, ref, tau, _e, ed, state in ticks:
            s, z_next = state[0], state[1]
            u = _nominal_step(scara, q, v, tau) - (ref.a - lam * ed)
            zeta = (z - z_next) / (DT * k2)
            s_next = s + DT * u
            tol = 1e-9 * np.maximum(1.0, np.abs(s))
            assert np.all(np.abs(zeta) <= 1 + 1e-9)
            assert np.all(zeta * s_next >= -tol)
            off = np.abs(s_next) > tol
            np.testing.assert_allclose(zeta[off], np.sign(s_next[off]), atol=1e-9)
            root = (z_next - u) / k1  # = |s_{k+1}|^½ ζ: squared, so that the check is as well conditioned as s
            np.testing.assert_allclose(root * root, np.abs(s_next), rtol=0, atol=1e-12 * np.abs(s).max() + 1e-15)
            assert np.all(root * zeta >= -1e-9)
            seen["inside"] += int(np.sum(~off))
            seen["outside"] += int(np.sum(off))
            z = z_next
    assert seen["inside"] > 5 and seen["outside"] > 5


def test_the_implicit_nftsm_solves_its_inclusion(scara) -> None:
    """ζ ∈ Sgn(ŝ_{k+1}(ζ)) for the backward-Euler prediction of the surface (the module's docstring)."""
    seen = {"inside": 0, "outside": 0}
    for seed in range(20):
        c, _, ticks = _ticks(scara, "NFTSM-implicit", seed, ticks=3)
        k1, k2, g1, g2, k = (row[0] for row in c.params[:5])
        for q, v, ref, tau, e, ed, _ in ticks:
            a = _nominal_step(scara, q, v, tau)
            eq = -_sig(ed, 2 - g2) * (1 + k1 * g1 * np.abs(e) ** (g1 - 1)) / (k2 * g2)
            zeta = (ref.a + eq - a) / k
            ed1 = ed + DT * (eq - k * zeta)
            e1 = e + DT * ed1
            s1 = e1 + k1 * _sig(e1, g1) + k2 * _sig(ed1, g2)
            assert np.all(np.abs(zeta) <= 1 + 1e-9)
            inside = np.abs(zeta) < 1 - 1e-9
            np.testing.assert_allclose(s1[inside], 0.0, atol=1e-12)
            assert np.all(s1[~inside] * zeta[~inside] >= -1e-12)
            seen["inside"] += int(np.sum(inside))
            seen["outside"] += int(np.sum(~inside))
    assert seen["inside"] > 5 and seen["outside"] > 5


# --- both executors -------------------------------------------------------------------------------

ENGINE_DURATION = 0.3


@pytest.fixture(scope="module")
def engine_setup(scara):
    table, q0, v0, _ = circle_scenario(scara, ENGINE_DURATION, "CTC")
    plants = [p for _, p in random_plants(scara, 20, seed=22)]
    return table, q0, v0, plants


#: The explicit sign laws: discontinuous at s = 0, so a plant whose joint sits exactly on its
#: reference (s = 0 in one executor, 1e-20 in the other) chatters in one and not the other.
SENSITIVE = ("SMC", "STA", "NFTSM", "ISMC", "GAO")


def _engine_and_runs(scara, engine_setup, name, q0_shift=0.0):  # noqa: ANN001, ANN202
    table, q0, v0, plants = engine_setup
    c = build(name, scara)
    windows = {"late": (0.15, ENGINE_DURATION)}
    fast = simulate_batch(BatchPlants.from_robots(plants), c, table, engine="numba", duration=ENGINE_DURATION,
                          nominal=scara, q0=q0, v0=v0, windows=windows)  # fmt: skip
    runs = [simulate(p, c, table, duration=ENGINE_DURATION, q0=q0 + q0_shift, v0=v0) for p in plants]
    late = np.array([sp.sim.metrics.stationary_error(run.fine, windows["late"]) for run in runs])
    return fast, runs, late


#: How far two executors' window maxima may be apart beyond 1e-8 relative [m]: a few roundings
#: of the tool position (ulp(0.5 m) = 1.1e-16), which bound a 1e-9 m error's resolution.
POSITION_ROUNDING = 1e-15


@pytest.mark.parametrize("name", (*ACCELERATION, "CTC-I"))
def test_the_engine_and_simulate_agree_on_20_random_plants(scara, engine_setup, name) -> None:
    """Final state within 1e-10 rad, the window maximum between the ticks within 1e-8 relative; where
    an explicit sign law misses either, a 1e-14 move of the start moves it as much (its own sensitivity)."""
    pytest.importorskip("numba")
    fast, runs, late = _engine_and_runs(scara, engine_setup, name)
    assert not fast.diverged.any()
    final = np.array([run.q[-1] for run in runs])
    final_gap = np.abs(fast.q_final - final).max()
    gap = np.abs(fast.continuous["late"] - late)
    if final_gap <= 1e-10 and np.all(gap <= 1e-8 * late + POSITION_ROUNDING):
        return
    assert name in SENSITIVE, (final_gap, (gap / late).max())
    _, moved, moved_late = _engine_and_runs(scara, engine_setup, name, q0_shift=1e-14)
    if final_gap > 1e-10:  # the start moved by 1e-14 moves the end at least as much as the engines differ
        shift = np.abs(np.array([run.q[-1] for run in moved]) - final).max()
        assert 1e-10 < shift and final_gap <= 10 * shift
    metric_shift = np.abs(moved_late - late)
    if np.any(gap > 1e-8 * late + POSITION_ROUNDING):  # and the window maximum, likewise
        assert np.any(metric_shift > 1e-8 * late) and gap.max() <= 10 * metric_shift.max()


# --- tracking on the SCARA and another robot ---------------------------------------------------------


@pytest.mark.parametrize("name", FIELD)
def test_every_law_tracks_for_a_second_on_the_scara_and_the_ur5(scara, example_robots, name) -> None:
    result = run_scenario(Scenario(experiment="circle", controller=name, duration=1.0), scara)
    assert np.all(np.isfinite(result.tau))
    assert np.abs(result.joint_error[result.t > 0.5]).max() < 1e-3
    ur5 = example_robots["ur5"]
    centre = np.array([0.3, -1.2, 1.5, -1.0, 1.2, 0.4])
    reference = sp.JointSine(centre=centre, amplitude=np.full(6, 0.1), angular_velocity=2.0, phase=0.4 * np.arange(6))
    run = simulate(ur5, build(name, ur5), reference, duration=1.0, q0=reference(0.0)[0] + 0.01)
    assert np.all(np.isfinite(run.tau))
    assert np.abs(run.joint_error[run.t > 0.5]).max() < 2e-3


def test_the_printed_equation_is_the_scaras_only(example_robots) -> None:
    with pytest.raises(NotAScaraError, match="robot"):
        build("TSM-printed", example_robots["ur5"])


# --- between the ticks --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def flip_rates(scara):
    """Sign-flip rate of Δτ (the worst joint) over 0.5–3 s of the nominal circle, each implicit law and twin."""
    rates = {}
    for name in {*TWINS, *TWINS.values(), "GAO"}:
        result = run_scenario(Scenario(experiment="circle", controller=name), scara)
        rates[name] = float(increment_sign_change_rate(result, window=(0.5, 3.0)).max())
    return rates


@pytest.mark.parametrize("name", sorted(TWINS))
def test_every_implicit_law_is_chatter_free_on_the_nominal_circle(flip_rates, name) -> None:
    assert flip_rates[name] <= 0.001, f"{name}: {flip_rates[name]} (explicit {TWINS[name]}: {flip_rates[TWINS[name]]})"


def test_the_explicit_twins_chatter_where_the_implicit_laws_do_not(flip_rates) -> None:
    for explicit in ("SMC", "STA", "NFTSM", "ISMC", "GAO"):
        assert flip_rates[explicit] > 0.5, (explicit, flip_rates[explicit])
    assert flip_rates["STA-implicit"] <= 0.001 < 0.5 < flip_rates["STA"]


# --- bad input ---------------------------------------------------------------------------------------------

BAD = [
    ("SMC", {"k": [1.0, 2.0]}, "k"),
    ("SMC", {"lam": -1.0}, "lam"),
    ("SMC-BL", {"phi": 0.0}, "phi"),
    ("SMC", {"kd": np.nan}, "kd"),
    ("SMC", {"discretisation": "backward"}, "discretisation"),
    ("STA", {"k2": 500.0}, "k2"),  # k2 ≤ L = 1000
    ("STA", {"k1": 50.0}, "k1"),  # k1² < 4 L (k2 + L)/(k2 − L)
    ("STA", {"perturbation_rate": -1.0}, "perturbation_rate"),
    ("NFTSM", {"gamma2": 2.5}, "gamma2"),
    ("NFTSM", {"gamma1": 1.2}, "gamma1"),  # γ1 ≤ γ2
    ("NFTSM", {"gamma2": 2.0}, "gamma2"),
    ("ISMC", {"kp": np.zeros(4)}, "kp"),
    ("GAO", {"q": 1500.0}, "q"),  # q T ≥ 1
    ("DOB-CTC", {"omega": 2000.0}, "omega"),  # ω T ≥ 1
    ("ITSM-I", {"p": 1.5}, "p"),
    ("ITSM-I", {"k": [[1.0]]}, "k"),
    ("SMC", {"dt": 0.0}, "dt"),
]


@pytest.mark.parametrize(("name", "overrides", "argument"), BAD)
def test_a_bad_gain_is_refused_by_name(scara, name, overrides, argument) -> None:
    with pytest.raises(InvalidInputError) as info:
        build(name, scara, **overrides)
    assert info.value.argument == argument


def test_levant_condition_is_stated_in_the_error(scara) -> None:
    with pytest.raises(GainError, match=r"k1² ≥ 4 L \(k2 \+ L\)/\(k2 − L\)"):
        build("STA", scara, k1=50.0)
    build("STA", scara, k1=50.0, perturbation_rate=0.0)  # no bound claimed: positive gains suffice


# --- a user's acceleration-form law in both executors --------------------------------------------------------


def _toy_step(e, v, vd, ad, params, state, dt, a):  # noqa: ANN001, ANN202, ARG001
    for j in range(e.shape[0]):
        state[0, j] = v[j] - vd[j]
        a[j] = ad[j] - params[0, j] * (v[j] - vd[j]) - params[1, j] * e[j]


class ToyPD(AccelerationLaw):
    """A PD in acceleration form, a = q̈_d − k_v ė − k_p e: the docs' "Adding a law" example."""

    FAMILY = "Toy-accel-PD"
    STEP = small(_toy_step)
    SLIDING = False

    def __init__(self, robot: sp.Robot, kp: float = 40000.0, kv: float = 400.0, dt: float = 1e-3) -> None:
        n = robot.nv
        super().__init__(robot, dt, np.array((joint_gain("kv", kv, n), joint_gain("kp", kp, n))), np.zeros((1, n)))


def test_a_users_acceleration_law_runs_in_simulate_and_in_the_compiled_engine(scara, engine_setup) -> None:
    pytest.importorskip("numba")
    register("Toy-accel-PD", lambda nominal, *, dt=1e-3, **kw: ToyPD(nominal, dt=dt, **kw),
             law=Law(family="Toy-accel-PD", controller_type=ToyPD, batch="acceleration"), replace=True)  # fmt: skip
    table, q0, v0, plants = engine_setup
    c = build("Toy-accel-PD", scara)
    fast = simulate_batch(BatchPlants.from_robots(plants[:4]), c, table, engine="numba", duration=ENGINE_DURATION,
                          nominal=scara, q0=q0, v0=v0, windows={"all": (0.0, ENGINE_DURATION)})  # fmt: skip
    for i, plant in enumerate(plants[:4]):
        run = simulate(plant, c, table, duration=ENGINE_DURATION, q0=q0, v0=v0)
        np.testing.assert_allclose(fast.q_final[i], run.q[-1], rtol=0, atol=1e-10)
    ctc = build("CTC", scara, kp=40000.0, kv=400.0)  # the same law written as CTC: the same motion
    run = simulate(plants[0], ctc, table, duration=ENGINE_DURATION, q0=q0, v0=v0)
    np.testing.assert_allclose(fast.q_final[0], run.q[-1], rtol=0, atol=1e-10)


@pytest.mark.parametrize("seed", range(3))
def test_levant_rate_is_the_largest_bound_the_gains_cover(seed) -> None:
    from scara_pin.control.laws.sta import levant_conditions, levant_rate

    rng = np.random.default_rng(seed)
    for _ in range(50):
        k1, k2 = 10.0 ** rng.uniform(-1, 4), 10.0 ** rng.uniform(-1, 7)
        rate = levant_rate(k1, k2)
        assert 0 < rate < k2
        levant_conditions(np.array([k1]), np.array([k2]), rate * (1 - 1e-9))  # covered
        with pytest.raises(GainError):
            levant_conditions(np.array([k1]), np.array([k2]), rate * (1 + 1e-6))  # not covered
