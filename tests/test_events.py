"""The compiled Dormand-Prince integrator's events vs scipy.integrate.solve_ivp and closed forms.

Three guards: a bouncing ball (a reset at every bounce, many events), a pendulum crossing
zero (no reset, both directions), and the flight of a robot down to touchdown; plus two
crossings that fall inside one step, which SciPy's end-of-step sign test misses.
"""

import dataclasses

import numba as nb
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import jumpbot
from jumpbot.kernels import dopri
from jumpbot.kernels import flight as flight_system
from jumpbot.sim.flight import FLIGHT_SOLVER

SIG, GUARD_SIG, RESET_SIG = dopri.system_signatures(dopri.GENERIC)
solve = dopri.solver(dopri.GENERIC)


# -- a bouncing ball: y = (height, velocity); p = (g, e) -----------------------------------
@nb.njit(SIG)
def ball_rhs(t, y, dy, P):
    dy[0] = y[1]
    dy[1] = -P[0][0]


@nb.njit(GUARD_SIG)
def ball_guard(t, y, g, P, rhs):
    g[0] = y[0]


@nb.njit(RESET_SIG)
def ball_bounce(t, y, i, P, rhs):
    y[0] = 0.0
    y[1] = -P[0][1] * y[1]
    return 0


# -- a pendulum: y = (angle, rate); p = (g / l,) --------------------------------------------
@nb.njit(SIG)
def pend_rhs(t, y, dy, P):
    dy[0] = y[1]
    dy[1] = -P[0][0] * np.sin(y[0])


@nb.njit(GUARD_SIG)
def pend_guard(t, y, g, P, rhs):
    g[0] = y[0]            # crossing zero, either way
    g[1] = y[0] - 0.999    # near the top of the swing: two crossings close together


@nb.njit(RESET_SIG)
def go_on(t, y, i, P, rhs):
    return 0


def run(rhs, guard, reset, y0, T, direction, terminal, p, rtol=1e-10, atol=1e-12,
        max_events=1000, samples=11, guard_samples=dopri.EVENT_SAMPLES, interpolate=0):
    P = (np.asarray(p, dtype=float), np.zeros(1, dtype=np.int64))
    t_eval = np.linspace(0.0, T, samples)
    return solve(rhs, guard, reset, np.asarray(y0, dtype=float), t_eval, rtol, atol, 0.0,
                 1_000_000, np.asarray(direction, dtype=np.int64),
                 np.asarray(terminal, dtype=np.int64), max_events, guard_samples,
                 interpolate, P)


def scipy_bounces(y0, T, g, e, rtol=1e-12, atol=1e-12):
    """Bounce times by restarting solve_ivp at each terminal event (its reset idiom)."""
    def hit(t, y):
        return y[0]
    hit.terminal, hit.direction = True, -1
    t0, y, times = 0.0, np.array(y0, float), []
    while t0 < T and len(times) < 30:
        sol = solve_ivp(lambda t, y: [y[1], -g], (t0, T), y, method="DOP853", rtol=rtol,
                        atol=atol, events=hit)
        if not sol.t_events[0].size:
            break
        t0 = float(sol.t_events[0][0])
        times.append(t0)
        y = np.array([0.0, -e * sol.y_events[0][0][1]])
    return np.array(times)


@pytest.mark.parametrize("e", [0.9, 0.7])
def test_bouncing_ball_matches_solve_ivp_and_the_closed_form(e):
    g, h0 = 9.81, 1.0
    T = 0.98 * np.sqrt(2 * h0 / g) * (1 + e) / (1 - e)  # before the bounces accumulate
    out = run(ball_rhs, ball_guard, ball_bounce, [h0, 0.0], T, [-1], [0], [g, e])
    n_ev = out[9]
    t_ev, i_ev, y_before, y_after = out[5][:n_ev], out[6][:n_ev], out[7][:n_ev], out[8][:n_ev]
    assert out[2] == dopri.OK and n_ev > 8
    # closed form: first contact at sqrt(2 h0 / g), then flights of 2 v_k / g, v_k = e^k v_0
    v0 = np.sqrt(2 * g * h0)
    k = np.arange(n_ev)
    exact = np.sqrt(2 * h0 / g) + np.r_[0.0, np.cumsum(2 * v0 * e ** (k[1:]) / g)]
    np.testing.assert_allclose(t_ev, exact, rtol=0, atol=1e-9)
    ref = scipy_bounces([h0, 0.0], T, g, e)
    np.testing.assert_allclose(t_ev[:len(ref)], ref[:n_ev], rtol=0, atol=1e-9)
    assert np.all(i_ev == 0)
    # the reset: the velocity reversed and scaled by e, the height zero
    np.testing.assert_allclose(y_after[:, 1], -e * y_before[:, 1], rtol=1e-15)
    np.testing.assert_allclose(y_before[:, 0], 0.0, atol=1e-9)


def test_event_cap_ends_a_zeno_ball_with_the_run_kept():
    out = run(ball_rhs, ball_guard, ball_bounce, [1.0, 0.0], 5.0, [-1], [0], [9.81, 0.5],
              max_events=12)
    assert out[2] == dopri.EVENT_CAP and out[9] == 12
    assert out[1] >= 2 and np.all(np.isfinite(out[0][:out[1]]))


def test_pendulum_zero_crossings_match_solve_ivp():
    w2, T = 4.0, 20.0
    out = run(pend_rhs, pend_guard, go_on, [1.0, 0.0], T, [0, 0], [0, 0], [w2], samples=201)
    n_ev = out[9]
    t_ev, i_ev = out[5][:n_ev], out[6][:n_ev]

    def zero(t, y):
        return y[0]
    sol = solve_ivp(lambda t, y: [y[1], -w2 * np.sin(y[0])], (0, T), [1.0, 0.0],
                    method="DOP853", rtol=1e-12, atol=1e-12, events=zero, dense_output=True)
    ours = t_ev[i_ev == 0]
    assert len(ours) == len(sol.t_events[0]) > 10
    np.testing.assert_allclose(ours, sol.t_events[0], rtol=0, atol=1e-9)
    # the saved samples agree with the reference's dense output too
    np.testing.assert_allclose(out[0][:out[1], 0], sol.sol(np.linspace(0, T, 201))[0],
                               rtol=0, atol=1e-8)


@pytest.mark.parametrize("system", ["pendulum", "ball"])
def test_interpolated_samples_match_the_stepped_ones(system):
    """interpolate = 1: the samples come from the dense output, the steps are not shortened
    to land on them (fewer steps on a dense grid), and every sample, event and final state
    agrees with the stepped run (interpolate = 0) to the tolerance scale."""
    if system == "pendulum":
        args = (pend_rhs, pend_guard, go_on, [1.0, 0.0], 20.0, [0, 0], [0, 0], [4.0])
    else:
        args = (ball_rhs, ball_guard, ball_bounce, [1.0, 0.0], 2.0, [-1], [0], [9.81, 0.7])
    a = run(*args, samples=4001, interpolate=0)
    b = run(*args, samples=4001, interpolate=1)
    assert a[1] == b[1] == 4001 and a[2] == b[2] == dopri.OK
    assert b[11] < 0.5 * a[11]          # accepted steps
    assert a[9] == b[9]
    # two integrations with other step sequences: they differ by their global errors
    # (rtol 1e-10 over 20 s of pendulum, 8e-9 measured on the crossing times)
    np.testing.assert_allclose(b[5][:b[9]], a[5][:a[9]], rtol=0, atol=1e-7)
    np.testing.assert_allclose(b[0], a[0], rtol=0, atol=1e-7)
    np.testing.assert_allclose(b[4], a[4], rtol=0, atol=1e-7)   # the end state, a step's end
    if system == "pendulum":   # and the samples against SciPy's DOP853 at 1e-12
        sol = solve_ivp(lambda t, y: [y[1], -4.0 * np.sin(y[0])], (0, 20.0), [1.0, 0.0],
                        method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
        np.testing.assert_allclose(b[0][:, 0], sol.sol(np.linspace(0, 20.0, 4001))[0],
                                   rtol=0, atol=1e-8)


def test_two_crossings_inside_one_step_are_both_found():
    """A linear oscillator near the top of its swing: y crosses 0.999 twice, 0.09 rad apart,
    well inside one step of a tolerance that SciPy's end-of-step sign test resolves badly."""
    @nb.njit(SIG)
    def osc(t, y, dy, P):
        dy[0] = y[1]
        dy[1] = -y[0]

    @nb.njit(GUARD_SIG)
    def near_top(t, y, g, P, rhs):
        g[0] = y[0] - 0.999

    T = 30.0
    out = run(osc, near_top, go_on, [0.0, 1.0], T, [0], [0], [0.0], rtol=1e-6, atol=1e-9)
    t_ev = out[5][:out[9]]
    a = np.arcsin(0.999)
    k = np.arange(6)
    exact = np.sort(np.r_[a + 2 * np.pi * k, np.pi - a + 2 * np.pi * k])
    exact = exact[exact < T]
    assert len(t_ev) == len(exact)
    # near the top |dy/dt| is 0.045, so the rtol-1e-6 state error is ~2e-5 in time: the count
    # is the point here, the times are checked to what that tolerance gives
    np.testing.assert_allclose(t_ev, exact, rtol=0, atol=2e-4)
    # SciPy (RK45, same tolerances) does miss crossings here: the case is a real one
    sol = solve_ivp(lambda t, y: [y[1], -y[0]], (0, T), [0.0, 1.0], rtol=1e-6, atol=1e-9,
                    events=lambda t, y: y[0] - 0.999)
    assert len(sol.t_events[0]) < len(exact)
    # and so does this integrator when the guard is sampled only at the step ends: the
    # sub-step sampling is what finds them
    coarse = run(osc, near_top, go_on, [0.0, 1.0], T, [0], [0], [0.0], rtol=1e-6, atol=1e-9,
                 guard_samples=1)
    assert coarse[9] < len(exact)


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
def test_touchdown_matches_solve_ivp(name):
    robot = jumpbot.load_robot(name)
    n = robot.n
    rng = np.random.default_rng(1)
    theta = np.pi / 2 + rng.normal(0, 0.3, n)
    omega = rng.normal(0, 1.0, n)
    com = jumpbot.kinematics.com_position(robot, theta) + np.array([0.0, 0.3])
    v = np.array([0.4, 1.0])
    s = np.r_[theta[0], np.diff(theta)]
    sd = np.r_[omega[0], np.diff(omega)]
    y0 = np.r_[s, com, sd, v]
    P = flight_system.params(robot)
    t_eval = np.linspace(0.0, 2.0, 21)
    out = dopri.solver(dopri.GENERIC)(flight_system.rhs, flight_system.guard,
                                      flight_system.stop, y0, t_eval, 1e-10, 1e-12, 0.0,
                                      100_000, np.array([-1]), np.array([1]), 10,
                                      dopri.EVENT_SAMPLES, 0, P)
    assert out[2] == dopri.TERMINAL and out[9] == 1
    ref = jumpbot.simulate_flight(robot, (theta, omega, com, v), 2.0, stop_at_touchdown=True,
                                  solver=dataclasses.replace(FLIGHT_SOLVER, method="DOP853"))
    assert "solve_ivp" in ref.info["method"]
    assert abs(out[5][0] - ref.touchdown_time) < 1e-9
    # the public call on the compiled path gives the same touchdown
    fast = jumpbot.simulate_flight(robot, (theta, omega, com, v), 2.0, stop_at_touchdown=True)
    assert fast.info["method"].startswith("compiled") and fast.events[0].kind == "touchdown"
    assert abs(fast.touchdown_time - ref.touchdown_time) < 1e-9
    np.testing.assert_allclose(fast.theta[-1], ref.theta[-1], atol=1e-8)
    np.testing.assert_allclose(fast.com_pos[-1], ref.com_pos[-1], atol=1e-9)
    # the state at touchdown: the foot on the ground, the same motion as SciPy's
    yev = out[7][0]
    th = np.cumsum(yev[:n])
    foot = jumpbot.kinematics.foot_from_com(robot, th, yev[n:n + 2])
    assert abs(foot[1]) < 1e-9
    np.testing.assert_allclose(th, ref.theta[-1], atol=1e-8)


@pytest.mark.parametrize("system", ["pendulum", "ball"])
def test_guards_at_the_stages_find_the_same_events(system):
    """samples = 0: the guards checked at the Runge-Kutta stages, the dense scan only where
    they change sign. The steps are the same as with 8 dense samples (detection does not
    steer the step size), so every event, sample and count is the same, bit for bit."""
    if system == "pendulum":
        args = (pend_rhs, pend_guard, go_on, [1.0, 0.0], 20.0, [0, 0], [0, 0], [4.0])
    else:
        args = (ball_rhs, ball_guard, ball_bounce, [1.0, 0.0], 2.0, [-1], [0], [9.81, 0.7])
    a = run(*args, samples=401, interpolate=1)
    b = run(*args, samples=401, interpolate=1, guard_samples=0)
    assert a[9] == b[9] > 3 and a[2] == b[2] == dopri.OK
    for k in (0, 4, 5, 6, 7, 8):
        np.testing.assert_array_equal(b[k][:b[9]] if k >= 5 else b[k], a[k][:a[9]]
                                      if k >= 5 else a[k])
    assert (a[10], a[11], a[12]) == (b[10], b[11], b[12])


def test_guards_at_the_stages_find_two_crossings_inside_one_step():
    """The stages sit at c = 0, 1/5, 3/10, 4/5, 8/9, 1 of a step, so a pair of crossings
    closer than the stages' spacing can go unseen (the documented limit, as for any number of
    samples). The oscillator's pairs 0.09 rad apart near its top (the test above) straddle
    stages at both tolerances here (steps of about 0.19 at rtol 1e-6): all are found, at the
    times the 8-sample scan finds."""
    @nb.njit(SIG)
    def osc(t, y, dy, P):
        dy[0] = y[1]
        dy[1] = -y[0]

    @nb.njit(GUARD_SIG)
    def near_top(t, y, g, P, rhs):
        g[0] = y[0] - 0.999

    T = 30.0
    a = np.arcsin(0.999)
    k = np.arange(6)
    exact = np.sort(np.r_[a + 2 * np.pi * k, np.pi - a + 2 * np.pi * k])
    exact = exact[exact < T]
    for rtol in (1e-6, 1e-9):
        st = run(osc, near_top, go_on, [0.0, 1.0], T, [0], [0], [0.0], rtol=rtol,
                 atol=1e-3 * rtol, guard_samples=0)
        sampled = run(osc, near_top, go_on, [0.0, 1.0], T, [0], [0], [0.0], rtol=rtol,
                      atol=1e-3 * rtol)
        assert st[9] == sampled[9] == len(exact)
        np.testing.assert_array_equal(st[5][:st[9]], sampled[5][:sampled[9]])
