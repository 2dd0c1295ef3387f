"""A whole jump as one hybrid system of the event-locating integrator (:mod:`.dopri`).

Phases (``FLIGHT``, ``STANCE``, ``FLAT``, ``SLIDE``, ``FLAT_SLIDE``, ``HEEL``,
``HEEL_SLIDE``, ``GRAZE``) share one state vector and one right-hand side;
the phase lives in the parameters and the resets switch it. Everything inside the loop is
compiled: the contact dynamics of each phase (:func:`.chain.chain_terms`), the built-in
control laws (:func:`.closed_loop.control_law`, the one definition) on the controller's
own model of the phase, the reference program (:mod:`.references`) with its time, joint
and event switches, the servo limits, joint friction, the joint stops, the touchdown impact
(:mod:`.impact`) and the heel strike.

State y (length 2n + m R + 4 + m + 4):

``s`` (n)      theta_1, q_1..q_{n-1}  (the base-first order of :mod:`jumpbot.state`)
``sd`` (n)     their rates
``W`` (m R)    the hybrid controller's adaptive weights
``X, Xd`` (4)  the phase's base point: the COM in flight, the slides and on the heel, the
               foot tip (fixed) in stance and flat
``E`` (m + 4)  the energy bookkeeping: each servo's work (integral of tau qd), the joint
               friction loss, the impact losses (added by the resets), the stops' damper
               loss, the ground's sliding-friction loss at the sliding point (the slides)

Equations (the paper's eq. 5 in flight, eq. 10 in stance, in s coordinates as in
:mod:`.closed_loop`): flight uses the inertia coefficients about the COM with no gravity
term (the COM falls freely, X'' = (0, -g)); stance those about the foot tip with gravity,
theta_1 free; flat the same with theta_1 held; heel (the foot pivoting on its heel, the tip
in the air) the flight equations with the heel held (:func:`_heel_accelerations`). In contact the ground force is
F = m (c'' + g e_y) with c'' = sum_j rho_j (alpha_j u'(psi_j) - omega_j^2 u(psi_j)), and
the ground's torque on the flat foot about the tip is the residual of the theta_1 row,
tau_ground = (M_s s'')_0 + b_s0; the centre of pressure lies tau_ground / F_y from the tip.

Off-line centres of mass (``com_offset``). The whole COM lies at
sum_j (b_j u(theta_j) + b'_j u'(theta_j)) = sum_j rho_j u(psi_j) from the foot tip, with
rho_j = hypot(b_j, b'_j), psi_j = theta_j + phi_j, phi_j = atan2(b'_j, b_j): every COM
quantity here (the COM <-> tip conversions, c'', the slide's tip constraint and friction
power, the tip's accelerations) takes rho and psi; without offsets rho = b and phi = 0, the
same arithmetic operation for operation. The joints and link ends (the guards of the
heights, the heel strike's lever l_1 cos theta_1) stay on the link lines. The chain terms
(:func:`.chain.chain_terms_into` via :func:`.closed_loop.terms_into`) get the extended
layout [K | N] and [m g b | m g b'] of :meth:`jumpbot.Robot.chain_arrays` with the
unshifted angles theta, and the touchdown map the impact pack with its offsets.

Guards (all non-terminal; a reset that ends the run returns 1):

=====  ==================================  =========  =========================================
index  value                               phases     event
=====  ==================================  =========  =========================================
0      foot tip height                     flight,    flight: touchdown (impact, then bounce
                                           heel       or stance); heel: tip strike (two-point)
1..n   height of the end of link j         all        j = 1 in stance, slide or flight: heel
                                                      strike (two-point); otherwise ``fell``
                                                      (terminal)
n+1    normal force F_y                    contact    lift-off (-> flight; from the heel, see
                                                      Heel)
n+1    a_g: the heel's vertical accel-     graze      ``graze_end``: the heel pressed on again
       eration under the ground law                   (-> heel, or heel slide if it moves)
n+2    -a_f: ... under the flight law      graze      lift-off (-> flight)
n+2    mu F_y - |F_x| (while F_y >=     stance,    ``slide``: the point on the ground slides
       the slip floor)                     flat, heel on (-> slide, flat slide, heel slide),
                                                      with mu given
n+2    -sigma v_x of the sliding point     the        ``stick``: the point stops (-> stance,
                                           slides     flat, heel)
n+3    tau_ground cos(theta_1) (= xi F_y)  flat       the centre of pressure at the tip: the
                                                      foot rolls onto its tip (-> stance)
n+3    D: the sliding point's normal       slide,     Painleve's paradox: lift-off, or
       coefficient (aux)                   heel slide ``painleve`` (terminal)
n+4    l_1 F_y - tau_ground cos(theta_1)   flat       ... at the heel: the foot rolls onto its
                                                      heel (-> heel, a sliding flat foot ->
                                                      heel slide; else ``tipped``, terminal)
n+5    D of the foot held flat (aux)       flat slide Painleve's paradox, as n+3
n+5    COM vertical velocity               flight     apex
n+6..  the reference program's triggers    all        the next segment starts
=====  ==================================  =========  =========================================

Touchdown. ``contact`` STICKING: the sticking map (the foot's velocity stopped; with a
restitution e > 0 the impulse is (1 + e) times the plastic one, Poisson's hypothesis, so the
foot's velocity is -e times what it was and kinetic energy is never gained); if it needs
more friction than mu the frictionless map with e is used instead and the log says so.
FRICTIONLESS: the frictionless map with e. A foot that leaves with a normal speed above
``zeno_speed`` bounces (flight); below it, if the free flight would bring it back (its
normal acceleration is negative), the bounce sequence is taken to its end: the
accumulation time t + 2 v / (|a_n| (1 - e)) of the geometric sequence is logged, the
plastic sticking map is applied and stance starts at once. A foot that comes to rest stays
only by sticking: a plastic sticking map beyond mu ends the run with ``slip``. With mu
unlimited (None) a sticking map that would need the ground to pull leaves the foot
unpressed after the frictionless map and the flight goes on; if the free flight then drives
the foot straight back into the ground, the run ends with ``slip`` (its numbers: the tip's
tangential velocity, its normal acceleration, mu = -1): the tip would have to slide, with no
friction coefficient to slide with, and touchdowns at that instant would repeat without end.

Slip. Just before a contact opens both forces go to zero and their ratio is free, so the
friction cone is left in almost every lift-off; this slip lasts an instant and moves the foot
by nothing measurable. The slip guard is armed only while F_y or |F_x| is at least the
*slip floor* (``sc[_SLIPFLOOR]``, a small fraction of the weight); below it the contact is
taken as opening. A sideways force above the floor on a normal force below it is not an
opening contact but one far outside its cone (64 N on 0.7 N measured on a humanoid heel
after a tip strike): it slides. :mod:`jumpbot.sim.validity` still reports every sample
outside the cone. The centre-of-pressure guards are armed above the floor too (tau_ground
and F_y vanish together at a flat lift-off, and their ratio is then free).

Slide (from stance when the friction cone is left, or a touchdown that cannot stick): the
tip slides along the ground with Coulomb friction F_x = sigma mu F_y, sigma the sign of the
tangential force sticking would need (against the sliding): the flight equations about the
COM with the ground force at the tip and the tip's height held at 0
(:func:`_slide_accelerations`); the base point is the COM. It ends by lift-off, or by the
tip stopping (``stick``, back to stance if the cone then holds). A flat foot that leaves the
cone slides flat (FLAT_SLIDE: theta_1 held too), and a heel that leaves it slides on the heel
(HEEL_SLIDE: :func:`_heel_accelerations` with F_x = sigma mu F_y and the heel's height held),
each until it stops or lifts off.

Two-point impacts (:func:`_two_point`): the heel (link 1's far end) striking in stance or
first in flight, and the tip striking while the foot pivots on its heel. Solved as the
complementarity problem over the foot's two points, on the chain as a free body (the
velocities v = (c', omega), mass matrix blockdiag(m, m, M), D lam = target - J v with
D = J M^-1 J^T): the struck point's normal velocity becomes -e times its own (Newton's
restitution; e = 0 below ``zeno_speed``), a point on the ground sticks, and no normal
impulse is negative. First both points held (the other point stopped); if that would need
the ground to pull the other point, the struck point alone takes the impulse and the other
leaves (with D positive definite the problem has one solution, so the other point's normal
velocity then comes out >= 0); where the struck point sticking alone would need the ground
to pull, or more friction than mu, it slides through the impact (Coulomb's impulse, against
its tangential velocity before, with Newton's restitution on the normal: kept where it
loses energy, else the frictionless impulse) and slides on after (SLIDE, HEEL_SLIDE). The phase after says which points stay: flat (both, at
rest, theta_1 set to the nearest of 0 and pi), stance or heel (the struck point pivots, the
other bounced or rising), flight (the struck point bounced, the other left). Logged with
every impulse; :mod:`jumpbot.sim.validity` checks their cone.

Heel (the foot on its heel, the tip in the air): the flight equations about the COM with
the heel held on the ground by a force F (:func:`_heel_accelerations`), the base point the
COM; it ends by lift-off (F_y = 0), by the tip striking (a two-point impact), or by the
heel leaving the friction cone (HEEL_SLIDE, the heel sliding, until it stops: ``stick``).
The controller uses its stance model there. A lift-off (F_y falling through 0) after which
the controller's flight torques would drive the heel straight back into the ground has no
consistent contact set with each set's own law (:func:`_leave_heel`): a heel at rest then
slides where that holds with the ground law's torques (F_y >= 0, its friction against the
sliding it causes); otherwise the heel grazes (GRAZE, below); only where neither holds does
the run end with ``chatter``. A struck
point that stays on the ground (the heel, a sliding tip, a sliding flat foot) is put on it:
its guard fired GROUND_SKIN below (:func:`_put_on_ground`).

Graze (the heel at the ground with no force: the ground law lifts it, the flight law drives
it down): the rigid limit of a foot whose controller switches its law at the contact, the
convex combination of the two vector fields on the switching surface (Filippov). The
torques are the blend lam tau_ground + (1 - lam) tau_flight that holds the heel's vertical
acceleration at 0, lam = a_f / (a_f - a_g) with a_g > 0 > a_f the heel's vertical
accelerations in flight under each law's delivered torques (:func:`_graze`); the flight
equations (the COM falls freely: no ground force, so no friction either), the heel free to
move along the ground. It ends when either law agrees with a contact set: a_f reaching 0
(lift-off, flight) or a_g reaching 0 (``graze_end``: the heel pressed on again, at rest or
sliding), or by the tip striking (a two-point impact, the heel at rest or sliding). Its
samples are labelled ``heel``.

Painleve. A point sliding alone (the tip in SLIDE, the heel in HEEL_SLIDE) has the vertical
acceleration D F_y + a_free, D = A_nn + sigma mu A_nt of the inverse mass matrix seen at the
point (the normal force's own effect, friction included). D <= 0 (Painleve's paradox: high
friction and a chain leaning onto the sliding point) makes the slide's normal force feed
itself; it is checked when a slide starts (:func:`_entry_check`) and guarded while it lasts
(guard n+3). There the point lifts off if it would (a_free > 0, and for the tip the flight
torques do not drive it straight back); otherwise no rigid contact force exists and the run
ends with ``painleve`` (:func:`_painleve`). Without the check the slide went on in the
force's unstable branch until the integrator's step collapsed. The flat foot's slide has
the same scalar with the couple that holds the foot flat (D F_y + a_free, the foot's
vertical acceleration; its two-point contact matrix's determinant has D's sign), guarded
by n+5; it lifts off only when the flight torques would lift both the tip and the heel.

Rolls. A flat foot whose centre of pressure reaches the tip rolls onto the tip (stance),
one whose centre of pressure reaches the heel onto the heel (heel) when the heel alone then
holds it (the tip not pressed back into the ground by the controller's torques of the heel
phase; a sliding flat foot onto its sliding heel); otherwise it tips (``tipped``, terminal). A flat foot at rest that the ground
would have to pull (F_y < 0) takes the contact set that holds, tried in turn
(:func:`_rest_contact`): the heel alone, the tip alone, flight. The controller's law uses
the model of the phase it is in (flight or ground), so its torques change with the contact
set; when every set's torques contradict that set (in flight a point of the foot pressed
into the ground, on the ground a pulling ground) the run ends with ``chatter``: a real foot
would vibrate at the ground, which a rigid contact cannot describe.

Centre-of-pressure limit (a stage's ``cop_margin`` >= 0, ``sc[_COPMARGIN]``): on the flat
foot the controller's command is limited so that the CoP stays the margin inside both ends
of the foot, the ankle's acceleration giving way (:func:`_limit_cop`), before the servo
limits.

Joint stops (optional, ``stops`` = 1): beyond a limit a spring and damper,
tau = -k delta - c qd, act on the joint (k, c per joint from :func:`pack`); the spring's
energy is part of the mechanical energy, the damper's work a loss.
"""

from __future__ import annotations

from collections import namedtuple

import numba as nb
import numpy as np
from numba import types

from . import dopri
from . import references as refs
from .chain import chain_terms_into, cholesky_factor, cholesky_solve, cholesky_substitute
from .closed_loop import (
    I_LAW,
    I_LO,
    I_N,
    M_KP,
    M_KV,
    carve,
    control_law,
    joint_torques,
    plant_accelerations,
    take,
    terms_into,
    workspace_size,
)
from .impact import (
    COM_VEL_PLUS,
    FEASIBLE,
    FOOT_VEL_MINUS,
    FOOT_VEL_PLUS,
    IMPULSE,
    KINETIC_ENERGY_AFTER,
    KINETIC_ENERGY_BEFORE,
    REQUIRED_FRICTION,
    impact_one,
    peak_joint_impulse,
    result_size,
    scratch_rows,
)

_JIT = dict(cache=True, fastmath=False, error_model="numpy")

FLIGHT, STANCE, FLAT, SLIDE, FLAT_SLIDE, HEEL, HEEL_SLIDE, GRAZE = 0, 1, 2, 3, 4, 5, 6, 7
PHASES = ("flight", "stance", "flat", "slide", "slide", "heel", "heel", "heel")
COM_BASED = (FLIGHT, SLIDE, FLAT_SLIDE, HEEL, HEEL_SLIDE, GRAZE)
"""The phases whose base point X is the COM (the others': the foot tip, fixed)."""
FRICTIONLESS, STICKING = 0, 1

# event kinds of the log
(EV_TOUCHDOWN, EV_BOUNCE, EV_ZENO, EV_LIFTOFF, EV_HEEL, EV_ROLL, EV_APEX, EV_FELL, EV_TIPPED,
 EV_SLIP, EV_PROGRAM, EV_FALLBACK, EV_FAILED, EV_STICK, EV_SLIDE, EV_TIPSTRIKE,
 EV_CHATTER, EV_GRAZE, EV_GRAZE_END, EV_PAINLEVE) = range(20)
EVENT_KINDS = ("touchdown", "bounce", "zeno", "liftoff", "heel_strike", "roll", "apex", "fell",
               "tipped", "slip", "program", "friction_fallback", "impact_failed", "stick",
               "slide", "tip_strike", "chatter", "graze", "graze_end", "painleve")
# the rows of the foot's point velocities (_foot_rows)
TIP_X, TIP_Y, HEEL_X, HEEL_Y = 0, 1, 2, 3
# the program's events (kernels/references.py EVENTS), as plain ints for the compiled code
PE_LIFTOFF, PE_TOUCHDOWN, PE_LANDING, PE_APEX, PE_FLAT = (
    refs.EVENTS[k] for k in ("liftoff", "touchdown", "landing", "apex", "flat"))
GROUND_SKIN = 1e-10
"""m: a point touches the ground when it is this far below it. A point leaves the ground
with zero speed (at lift-off, at a roll onto the tip), so a guard of exactly its height
would start at 0 with no sign: the skin gives it one, far below any tolerance of
:mod:`jumpbot.sim.validity` (1e-9 m)."""
LOG_WIDTH = 11  # t, kind, phase before, phase after, six numbers, the peak joint impulse
CTX_WIDTH = 6   # after each integrator event: phase, segment, its start, flat angle, bounces,
#                the slide's sign sigma

f8, i8 = dopri.f8, dopri.i8
f8a, f8m, i8a = dopri.f8a, dopri.f8m, dopri.i8a

JumpParams = namedtuple("JumpParams", [
    "ctrl_mats_flight",   # the controller's model in flight: closed_loop.control_law's mats
    "ctrl_mats_stance",   # ... on the ground
    "ctrl_vecs_flight",   # closed_loop.control_law's vecs (its scalars in slot 8)
    "ctrl_vecs_stance",
    "ctrl_ints",          # closed_loop.control_law's ints: n, theta_1 held, law, servo, adapt, R
    "plant_mats",         # (K flight, K stance, every stage's K_p, every stage's K_v)
    "plant_vecs",         # the plant's arrays, slots _I .. _PHI below; scalars in _SC
    "plant_ints",         # the plant's integers and the run's counters, slots _N .. _OFF
    "workspace",          # scratch of evaluate()
    "aux",                # evaluate()'s by-products at the last (t, y): read_aux()
    "ref_floats",         # the reference program (kernels/references.py pack)
    "ref_ints",
    "switches",           # the program's current segment and its start
    "log",                # the event log (LOG_WIDTH columns): read_log()
    "contexts",           # after each integrator event (CTX_WIDTH columns)
    "scratch",            # scratch of the resets; evaluate()'s memo at its end
])
"""The whole-jump kernel's parameters, built by :func:`pack` and read only in this module."""
_CM = types.UniTuple(f8m, 6)
_CV = types.UniTuple(f8a, 12)
PARAMS = types.NamedTuple((_CM, _CM, _CV, _CV, i8a, types.UniTuple(f8m, 4),
                           types.UniTuple(f8a, 17), i8a, f8a, f8a, f8a, i8a, f8a, f8m, f8m, f8a),
                          JumpParams)
_SIG, _GUARD_SIG, _RESET_SIG = dopri.system_signatures(PARAMS)
_RHS = types.FunctionType(_SIG)
"""The type of :func:`rhs` handed to the guards, the resets and :func:`aux_series`: an
indirect call, so that the right-hand side's code is compiled once (kernels/dopri.py)."""

# plant_vecs and their scalars sc (plant_vecs[_SC]). The whole COM lies at
# sum_j rho_j u(theta_j + phi_j) from the foot tip (rho_j = |(b_j, b'_j)|, phi_j =
# atan2(b'_j, b_j): b_j u(theta_j) + b'_j u'(theta_j) in polar form; rho = b and phi = 0
# without com_offset): _RHO and _PHI. The joints and link ends stay on the link lines (_L).
(_I, _GB, _RHO, _L, _VISC, _COUL, _STALL, _W0, _SC, _LOWER, _UPPER, _KSTOP, _CSTOP, _IMP, _SEG,
 _ZEROS, _PHI) = range(17)
_G, _MASS, _EPS, _E, _MU, _ZENO, _FLATANGLE, _SLIPFLOOR, _SIGMA, _COPMARGIN = range(10)
# plant_mats: the plant's K in flight and stance, every stage's K_p and K_v (S, m*m)
_KFLIGHT, _KSTANCE, _KP_TABLE, _KV_TABLE = range(4)
# plant_ints
_N, _PHASE, _SERVO, _CONTACT, _STOPS, _NLOG, _BOUNCES, _R, _NEV, _NG, _OFF = range(11)
N_PHYS_GUARDS_EXTRA = 6  # guards n+1 .. n+6 above the n+1 height guards


def n_state(n, R):
    return 2 * n + (n - 1) * R + 4 + (n - 1) + 4


def aux_size(n):
    """tau_cmd, tau, rho_hat, a_c, q_d, qd_d, qdd_d, tau_stop (m each), sdd (n), F (2),
    tau_ground, stop energy, while the heel grazes (GRAZE) the heel's vertical
    acceleration under the ground law's and under the flight law's torques, and while the
    tip or the heel slides alone (SLIDE, HEEL_SLIDE) the sliding point's normal
    coefficient D (its vertical acceleration is D F_y + a_free; 1/kg) and a_free (m/s^2,
    with no ground force); 0 in the other phases."""
    return 8 * (n - 1) + n + 8


@nb.njit(inline="always", **_JIT)
def _held(ph):
    """theta_1 held: the flat foot, resting or sliding."""
    return ph == FLAT or ph == FLAT_SLIDE


@nb.njit(inline="always", **_JIT)
def _sliding(ph):
    return ph == SLIDE or ph == FLAT_SLIDE


@nb.njit(inline="always", **_JIT)
def _on_heel(ph):
    """The foot on its heel alone, held or sliding."""
    return ph == HEEL or ph == HEEL_SLIDE


@nb.njit(inline="always", **_JIT)
def _com_based(ph):
    """The base point X is the COM (flight, the slides, the heel), else the pinned foot tip."""
    return ph == FLIGHT or ph == SLIDE or ph == FLAT_SLIDE or _on_heel(ph) or ph == GRAZE


@nb.njit(inline="always", **_JIT)
def _offsets(n, R):
    m = n - 1
    oW = 2 * n
    oX = oW + m * R
    oE = oX + 4
    return oW, oX, oE


@nb.njit(inline="always", **_JIT)
def _memo_offset(P, ny):
    """Where the last evaluation's (t, valid, y) sit: the end of the scratch array."""
    return P.scratch.shape[0] - ny - 2


@nb.njit(inline="always", **_JIT)
def _memo_store(t, y, P):
    scr = P.scratch
    ny = y.shape[0]
    o = _memo_offset(P, ny)
    scr[o] = t
    scr[o + 1] = 1.0
    for i in range(ny):
        scr[o + 2 + i] = y[i]


@nb.njit(inline="always", **_JIT)
def _memo_hit(t, y, P):
    """True when P's aux is already :func:`evaluate`'s for exactly (t, y) in the current
    phase: the guards at the integrator's stages (dopri ``samples`` = 0) then reuse the
    stage's own evaluation. A reset invalidates it (the phase or segment may change)."""
    scr = P.scratch
    ny = y.shape[0]
    o = _memo_offset(P, ny)
    if scr[o + 1] != 1.0 or scr[o] != t:
        return False
    for i in range(ny):
        if scr[o + 2 + i] != y[i]:
            return False
    return True


def evaluate(t, y, dy, P):  # compiled below, once the functions it calls are defined
    """dy = f(t, y) in the current phase, and P's aux (see :func:`aux_size`)."""
    cmf, cms, cvf, cvs, cints, pm, pv, pints, ws, aux, R, Ri, sw = (
        P.ctrl_mats_flight, P.ctrl_mats_stance, P.ctrl_vecs_flight, P.ctrl_vecs_stance,
        P.ctrl_ints, P.plant_mats, P.plant_vecs, P.plant_ints, P.workspace, P.aux, P.ref_floats,
        P.ref_ints, P.switches)
    n = pints[_N]
    ph = pints[_PHASE]
    m = n - 1
    Rr = pints[_R]
    sc = pv[_SC]
    oW, oX, oE = _offsets(n, Rr)
    s, sd, qr, vr, ar, ff, rho_hat, a_c, tau_cmd, tau, tnet, tstop, sdd, rest = carve(ws, n)
    for i in range(n):
        s[i] = y[i]
        sd[i] = y[n + i]
    if _held(ph):
        s[0] = sc[_FLATANGLE]
        sd[0] = 0.0
    refs.evaluate(R, Ri, sw, t, qr, vr, ar)
    hff = refs.feedforward(R, Ri, sw, t, ff)
    nz = m * Rr
    W = y[oW:oW + nz].reshape((m, Rr))
    dW = dy[oW:oW + nz].reshape((m, Rr))
    for i in range(nz):   # a stage of another law leaves the weights as they are
        dy[oW + i] = 0.0
    cints[I_LO] = 1 if _held(ph) else 0
    if ph == FLIGHT:
        control_law(s, sd, W, qr, vr, ar, ff, hff, cmf, cvf, cints, rest, tau_cmd, dW, rho_hat,
                    a_c)
    else:
        control_law(s, sd, W, qr, vr, ar, ff, hff, cms, cvs, cints, rest, tau_cmd, dW, rho_hat,
                    a_c)
    # ---- the plant of the phase (eq. 5 in flight, eq. 10 in contact): its terms ----
    o = 0
    bq, o = take(rest, o, m)
    bs, o = take(rest, o, n)
    Mq, o = take(rest, o, m * m)
    Mq = Mq.reshape((m, m))
    Ms, o = take(rest, o, n * n)
    Ms = Ms.reshape((n, n))
    lo = cints[I_LO]
    if ph == FLIGHT:
        terms_into(s, sd, pm[_KFLIGHT], pv[_I], pv[_ZEROS], 0, Mq, bq, Ms, bs, rest[o:])
    elif not _sliding(ph) and not _on_heel(ph) and ph != GRAZE:
        terms_into(s, sd, pm[_KSTANCE], pv[_I], pv[_GB], lo, Mq, bq, Ms, bs, rest[o:])
    if sc[_COPMARGIN] >= 0.0 and ph == FLAT:
        _limit_cop(s, sd, tau_cmd, bq, bs, Mq, Ms, pv, rest[o:])
    # ---- servo, friction and the joint stops (the tracking plant's definition) ----
    p_fric, p_stop, e_stop = joint_torques(
        s, sd, tau_cmd, pints[_SERVO], pv[_STALL], pv[_W0], pv[_VISC], pv[_COUL], sc[_EPS],
        pints[_STOPS], pv[_LOWER], pv[_UPPER], pv[_KSTOP], pv[_CSTOP], tau, tstop, tnet)
    for i in range(m):
        dy[oE + i] = tau[i] * sd[1 + i]          # the servo's power
    # ---- ... and its accelerations ----
    Fslide = 0.0
    p_slide = 0.0
    tg = 0.0
    Fheel_x = 0.0
    a_ground = 0.0
    a_flight = 0.0
    d_normal = 0.0
    a_free = 0.0
    if ph == GRAZE:
        a_ground, a_flight = _graze(t, s, sd, W, qr, vr, ar, ff, hff, P, tau_cmd, tau, tnet,
                                    dW, rho_hat, a_c, sdd, rest)
        for i in range(m):
            dy[oE + i] = tau[i] * sd[1 + i]      # the servo's power, of the blended torque
    elif _sliding(ph):
        Fslide, tg, d_normal, a_free = _slide_accelerations(s, sd, tnet, P, sdd, rest[o:],
                                                            ph == FLAT_SLIDE)
    elif _on_heel(ph):
        Fheel_x, Fslide, d_normal, a_free = _heel_accelerations(s, sd, tnet, P, sdd, rest[o:],
                                                                ph == HEEL_SLIDE)
        if ph == HEEL:
            d_normal = 0.0
            a_free = 0.0
    else:
        # with the foot held (lo = 1) tg is the ground's torque on it: the theta_1 row's residual
        tg = plant_accelerations(lo, tnet, bq, bs, Mq, Ms, sdd)
    for i in range(n):
        dy[i] = sd[i]
        dy[n + i] = sdd[i]
    if _held(ph):
        dy[0] = 0.0
        dy[n] = 0.0
    # ---- the base point and the ground force ----
    Fx = 0.0
    Fy = 0.0
    if ph == FLIGHT or ph == GRAZE:
        dy[oX] = y[oX + 2]
        dy[oX + 1] = y[oX + 3]
        dy[oX + 2] = 0.0
        dy[oX + 3] = -sc[_G]
    elif _sliding(ph) or _on_heel(ph):
        Fy = Fslide
        Fx = Fheel_x if _on_heel(ph) else sc[_SIGMA] * sc[_MU] * Fy
        dy[oX] = y[oX + 2]
        dy[oX + 1] = y[oX + 3]
        dy[oX + 2] = Fx / sc[_MASS]
        dy[oX + 3] = Fy / sc[_MASS] - sc[_G]
        if ph != HEEL:
            # the friction's power at the sliding point, the tip (v_tip = v_cm + sum_j
            # rho_j omega_j (sin, -cos)(theta_j + phi_j)) or the heel (v_tip + l_1 omega_1
            # (-sin, cos) theta_1)
            rho, phi = pv[_RHO], pv[_PHI]
            th = 0.0
            om = 0.0
            vt = y[oX + 2]
            for j in range(n):
                th += s[j]
                om += sd[j]
                vt += rho[j] * np.sin(th + phi[j]) * om
            if ph == HEEL_SLIDE:
                vt -= pv[_L][0] * np.sin(s[0]) * sd[0]
            p_slide = -Fx * vt
    else:
        for k in range(4):
            dy[oX + k] = 0.0
        Fx, Fy = _contact_force(s, sd, sdd, pv)
    dy[oE + m] = p_fric
    dy[oE + m + 1] = 0.0
    dy[oE + m + 2] = p_stop
    dy[oE + m + 3] = p_slide
    for i in range(m):
        aux[i] = tau_cmd[i]
        aux[m + i] = tau[i]
        aux[2 * m + i] = rho_hat[i]
        aux[3 * m + i] = a_c[i]
        aux[4 * m + i] = qr[i]
        aux[5 * m + i] = vr[i]
        aux[6 * m + i] = ar[i]
        aux[7 * m + i] = tstop[i]
    for i in range(n):
        aux[8 * m + i] = sdd[i]
    aux[8 * m + n] = Fx
    aux[8 * m + n + 1] = Fy
    aux[8 * m + n + 2] = tg
    aux[8 * m + n + 3] = e_stop
    aux[8 * m + n + 4] = a_ground
    aux[8 * m + n + 5] = a_flight
    aux[8 * m + n + 6] = d_normal
    aux[8 * m + n + 7] = a_free
    _memo_store(t, y, P)


@nb.njit(inline="always", **_JIT)
def _contact_force(s, sd, sdd, pv):
    """(F_x, F_y): the ground force on the chain with its tip fixed, F = m (c'' + g e_y),
    c'' = sum_j rho_j (alpha_j u'(psi_j) - omega_j^2 u(psi_j)) (see the module's text)."""
    sc = pv[_SC]
    rho, phi = pv[_RHO], pv[_PHI]
    th = 0.0
    om = 0.0
    al = 0.0
    ax = 0.0
    ay = 0.0
    for j in range(s.shape[0]):
        th += s[j]
        om += sd[j]
        al += sdd[j]
        c = np.cos(th + phi[j])
        sn = np.sin(th + phi[j])
        ax += rho[j] * (-sn * al - c * om * om)
        ay += rho[j] * (c * al - sn * om * om)
    return sc[_MASS] * ax, sc[_MASS] * (ay + sc[_G])


@nb.njit(**_JIT)
def _held_ground(s, sd, tnet, bq, bs, Mq, Ms, pv, w):
    """(tau_ground cos theta_1, F_y): what the ground gives the flat foot (link 1 held, eq. 10
    with theta_1 fixed; bq, bs, Mq, Ms the plant's terms of :func:`evaluate`, Mq left as it
    is) while the joints take the net torques tnet; the centre of pressure lies
    (tau_ground cos theta_1) / F_y from the tip (guard n+3). The robot's own model, as a
    foot's force sensor would measure it."""
    n = s.shape[0]
    m = n - 1
    Mc = w[0:m * m].reshape((m, m))
    sdd = w[m * m:m * m + n]
    for i in range(m):
        for j in range(m):
            Mc[i, j] = Mq[i, j]
    tg = plant_accelerations(1, tnet, bq, bs, Mc, Ms, sdd)
    return tg * np.cos(s[0]), _contact_force(s, sd, sdd, pv)[1]


@nb.njit(**_JIT)
def _limit_cop(s, sd, tau_cmd, bq, bs, Mq, Ms, pv, w):
    """The controller's command limited so that the centre of pressure of the foot, held
    flat, stays ``margin`` (sc[_COPMARGIN], m) inside both of its ends: the ground can hold
    the foot only there (beyond, the foot rolls or tips). Where the limit binds, the
    ankle's acceleration gives way and every other joint keeps the acceleration the
    command asked for: the torques change along the mass matrix's ankle column,
    tau + Mq[:, 0] a (eq. 10 with link 1 held: Mq qdd + bq = tau, so only qdd_0 moves, by
    a). The ground's torque and normal force are affine in a, so the a that puts the CoP on
    the violated bound b solves tau_g cos theta_1 - b F_y = 0 exactly. (Limiting the
    ankle's torque alone, as 0.2 did, moved the knee's acceleration too, through the
    coupling: the knee sagged while the ankle was held back, and paper's landings tipped
    over the heel: docs/jump_design.md has the landing rates of both laws.) Nothing changes
    where the CoP is inside. Where the normal force is not positive (a
    ground that would have to pull: the run started so, or an instant before lift-off) the
    ground can hold no torque at all, and the law asks for tau_g = 0: the limit the window
    [b F_y, (l1 - b) F_y] closes on as F_y -> 0+, so the command stays continuous (switching
    the limit off there made the integrator's steps collapse). Flat foot
    only: applied on the tip too (to keep the ankle from lifting the heel), the same law is
    a stiff feedback on the tiny foot's angle, and the integrator's steps collapsed (2
    million steps within 50 ms of paper's height-plan landing).
    """
    sc = pv[_SC]
    b = sc[_COPMARGIN]
    l1 = pv[_L][0]
    g0, F0 = _held_ground(s, sd, tau_cmd, bq, bs, Mq, Ms, pv, w)
    Fp = max(F0, 0.0)   # a ground that would pull holds no torque either: tau_g = 0
    if g0 < b * Fp:
        bound = b
    elif g0 > (l1 - b) * Fp:
        bound = l1 - b
    else:
        return
    m = tau_cmd.shape[0]
    for i in range(m):   # a unit of ankle acceleration: the mass matrix's ankle column
        tau_cmd[i] += Mq[i, 0]
    g1, F1 = _held_ground(s, sd, tau_cmd, bq, bs, Mq, Ms, pv, w)
    for i in range(m):
        tau_cmd[i] -= Mq[i, 0]
    if F0 <= 0.0:   # continuous with F_y -> 0+, where the window closes on tau_g = 0
        bound = 0.0
    f0 = g0 - bound * F0
    df = (g1 - bound * F1) - f0
    if df != 0.0:
        a = f0 / df
        for i in range(m):
            tau_cmd[i] -= Mq[i, 0] * a


@nb.njit(**_JIT)
def _slide_accelerations(s, sd, tnet, P, sdd, w, held):
    """The foot tip sliding on the ground with Coulomb friction F_x = sigma mu F_y: the
    flight equations about the COM (eq. 5) with the ground force at the tip, and the tip's
    height held at 0. With psi_j = theta_j + phi_j (the COM's arms rho_j u(psi_j), see
    _RHO): M alpha = r + F_y q, q_j = rho_j (sigma mu sin psi_j - cos psi_j) (the tip's
    generalized force); m c_y'' = F_y - m g; the tip's height c_y - sum_j rho_j sin psi_j
    has zero second derivative. With ``held`` (the flat foot sliding) the ground's couple
    tau_g on link 1 holds alpha_1 = 0 too. Fills sdd, returns (F_y, tau_g, D, a_free): the
    tip's vertical acceleration is D F_y + a_free (D = A_nn + sigma mu A_nt of the inverse
    mass matrix at the tip; a_free with no ground force), which the slide holds at 0.
    With ``held``, D and a_free are those of the foot held flat by tau_g (its value for
    each F_y: tau_g = -(a0_1 + F_y aq_1) / ae_1): D = den + bce aq_1 / ae_1 and a_free =
    bce a0_1 / ae_1 - rhs0, so F_y = -a_free / D again; the two-point contact matrix of the
    tip and the heel has the determinant l_1^2 cos theta_1 (cos theta_1 - sigma mu
    sin theta_1) ae_1 D. D <= 0 is Painleve's paradox (see :func:`_painleve`)."""
    pm, pv = P.plant_mats, P.plant_vecs
    sc = pv[_SC]
    n = s.shape[0]
    th = w[0:n]
    om = w[n:2 * n]
    r = w[2 * n:3 * n]
    q = w[3 * n:4 * n]
    c = w[4 * n:5 * n]
    sn = w[5 * n:6 * n]
    tz = w[6 * n:7 * n]
    M = w[7 * n:7 * n + n * n]
    Mv = M.reshape((n, n))
    th[0] = s[0]
    om[0] = sd[0]
    for i in range(1, n):
        th[i] = th[i - 1] + s[i]
        om[i] = om[i - 1] + sd[i]
    for i in range(n - 1):
        tz[i] = tnet[i]
    chain_terms_into(th, om, tz, 0.0, pm[_KFLIGHT], pv[_I], pv[_ZEROS], Mv, r, c, sn)
    rho, phi = pv[_RHO], pv[_PHI]
    if P.plant_ints[_OFF] != 0:   # the COM's arms turned by phi_j (c, sn: those of theta_j)
        c = w[8 * n + n * n:9 * n + n * n]
        sn = w[9 * n + n * n:10 * n + n * n]
        for j in range(n):
            c[j] = np.cos(th[j] + phi[j])
            sn[j] = np.sin(th[j] + phi[j])
    smu = sc[_SIGMA] * sc[_MU]
    rhs0 = sc[_G]
    for j in range(n):
        q[j] = rho[j] * (smu * sn[j] - c[j])
        rhs0 -= rho[j] * sn[j] * om[j] * om[j]
    ae = w[7 * n + n * n:8 * n + n * n]
    for j in range(n):
        ae[j] = 0.0
    ae[0] = 1.0
    cholesky_factor(M, 0, n, 0)
    cholesky_substitute(M, 0, n, r, 0, 1, 0)    # a0 = M^-1 r
    cholesky_substitute(M, 0, n, q, 0, 1, 0)    # aq = M^-1 q
    cholesky_substitute(M, 0, n, ae, 0, 1, 0)   # ae = M^-1 e_1
    den = 1.0 / sc[_MASS]
    bce = 0.0
    for j in range(n):
        rhs0 += rho[j] * c[j] * r[j]
        den -= rho[j] * c[j] * q[j]
        bce += rho[j] * c[j] * ae[j]
    tg = 0.0
    d_normal = den
    a_free = -rhs0
    if held:  # [aq_1 ae_1; den -bce] (F_y, tau_g) = (-a0_1, rhs0)
        det = -q[0] * bce - ae[0] * den
        Fy = (r[0] * bce - ae[0] * rhs0) / det
        tg = (q[0] * rhs0 + den * r[0]) / det
        d_normal = den + bce * q[0] / ae[0]    # = -det / ae_1
        a_free = bce * r[0] / ae[0] - rhs0
    else:
        Fy = rhs0 / den
    prev = 0.0
    for j in range(n):
        al = r[j] + Fy * q[j] + tg * ae[j]
        if held and j == 0:
            al = 0.0
        sdd[j] = al - prev
        prev = al
    return Fy, tg, d_normal, a_free


@nb.njit(**_JIT)
def _heel_accelerations(s, sd, tnet, P, sdd, w, sliding):
    """The foot pivoting on its heel (link 1's far end P_2 held on the ground, the tip free):
    the flight equations about the COM (eq. 5) with the ground force F at the heel, whose
    acceleration is held at zero. The heel lies at c - sum_j rho_j u(psi_j) + l_1 u(theta_1)
    (psi_j = theta_j + phi_j, see _RHO), so with its velocity J v (v = (c', omega)):
    M alpha = r + F_x j_x + F_y j_y, j_x,j = rho_j sin psi_j - [j = 1] l_1 sin theta_1,
    j_y,j = -rho_j cos psi_j + [j = 1] l_1 cos theta_1; m c'' = F - m g e_y; and
    c'' + (j_x, j_y) . alpha + h = 0, h = sum_j rho_j omega_j^2 u(psi_j) - l_1 omega_1^2
    u(theta_1): a 2 x 2 system in F (the Delassus matrix 1/m + j^T M^-1 j, symmetric
    positive definite). With ``sliding`` the heel slides with Coulomb friction F_x = sigma mu
    F_y and only its height is held: the 2 x 2 system's y row, (D_yy + sigma mu D_xy) F_y =
    b_y (the phase HEEL_SLIDE). Fills sdd, returns (F_x, F_y, D, a_free): the heel's
    vertical acceleration is D F_y + a_free (D = D_yy + sigma mu D_xy sliding, D_yy held;
    a_free = -b_y, with no ground force)."""
    pm, pv = P.plant_mats, P.plant_vecs
    sc = pv[_SC]
    n = s.shape[0]
    nn = n * n
    th = w[0:n]
    om = w[n:2 * n]
    r = w[2 * n:3 * n]
    jx = w[3 * n:4 * n]
    c = w[4 * n:5 * n]
    sn = w[5 * n:6 * n]
    tz = w[6 * n:7 * n]
    M = w[7 * n:7 * n + nn]
    jy = w[7 * n + nn:8 * n + nn]
    ax = w[8 * n + nn:9 * n + nn]
    ay = w[9 * n + nn:10 * n + nn]
    th[0] = s[0]
    om[0] = sd[0]
    for i in range(1, n):
        th[i] = th[i - 1] + s[i]
        om[i] = om[i - 1] + sd[i]
    for i in range(n - 1):
        tz[i] = tnet[i]
    tz[n - 1] = 0.0
    chain_terms_into(th, om, tz, 0.0, pm[_KFLIGHT], pv[_I], pv[_ZEROS], M.reshape((n, n)), r,
                     c, sn)
    rho, phi, l1 = pv[_RHO], pv[_PHI], pv[_L][0]
    hx = 0.0
    hy = 0.0
    for j in range(n):
        cp = np.cos(th[j] + phi[j])
        sp = np.sin(th[j] + phi[j])
        jx[j] = rho[j] * sp
        jy[j] = -rho[j] * cp
        hx += rho[j] * om[j] * om[j] * cp
        hy += rho[j] * om[j] * om[j] * sp
    c1 = np.cos(th[0])
    s1 = np.sin(th[0])
    jx[0] -= l1 * s1
    jy[0] += l1 * c1
    hx -= l1 * om[0] * om[0] * c1
    hy -= l1 * om[0] * om[0] * s1
    for j in range(n):
        ax[j] = jx[j]
        ay[j] = jy[j]
    cholesky_factor(M, 0, n, 0)
    cholesky_substitute(M, 0, n, r, 0, 1, 0)    # a0 = M^-1 r
    cholesky_substitute(M, 0, n, ax, 0, 1, 0)   # M^-1 j_x
    cholesky_substitute(M, 0, n, ay, 0, 1, 0)   # M^-1 j_y
    inv_m = 1.0 / sc[_MASS]
    dxx = inv_m
    dxy = 0.0
    dyy = inv_m
    bx = -hx
    by = sc[_G] - hy
    for j in range(n):
        dxx += jx[j] * ax[j]
        dxy += jx[j] * ay[j]
        dyy += jy[j] * ay[j]
        bx -= jx[j] * r[j]
        by -= jy[j] * r[j]
    if sliding:
        smu = sc[_SIGMA] * sc[_MU]
        dn = dyy + smu * dxy
        Fy = by / dn
        Fx = smu * Fy
    else:
        dn = dyy
        det = dxx * dyy - dxy * dxy
        Fx = (dyy * bx - dxy * by) / det
        Fy = (dxx * by - dxy * bx) / det
    prev = 0.0
    for j in range(n):
        al = r[j] + Fx * ax[j] + Fy * ay[j]
        sdd[j] = al - prev
        prev = al
    return Fx, Fy, dn, -by


@nb.njit(inline="always", **_JIT)
def _heel_acc_free(s, sd, sdd, pv):
    """The heel's vertical acceleration, m/s^2, with no ground force (the COM falling
    freely) and the chain's accelerations sdd (n,) in s coordinates: the heel at
    c - sum_j rho_j u(psi_j) + l_1 u(theta_1) (see _RHO)."""
    rho, phi = pv[_RHO], pv[_PHI]
    a = -pv[_SC][_G]
    th = 0.0
    om = 0.0
    al = 0.0
    for j in range(s.shape[0]):
        th += s[j]
        om += sd[j]
        al += sdd[j]
        psi = th + phi[j]
        a -= rho[j] * (np.cos(psi) * al - np.sin(psi) * om * om)
    return a + pv[_L][0] * (np.cos(s[0]) * sdd[0] - np.sin(s[0]) * sd[0] * sd[0])


@nb.njit(**_JIT)
def _graze(t, s, sd, W, qr, vr, ar, ff, hff, P, tau_cmd, tau, tnet, dW, rho_hat, a_c, sdd,
           w):
    """The heel grazing the ground (GRAZE): the controller's ground law (its outputs in
    tau_cmd, tau, tnet, dW, rho_hat, a_c on entry) lifts the heel off, its flight law drives
    it back down, so neither contact set holds with its own law's torques. The rigid limit
    of a foot switching its law at the ground (Filippov's convex combination of the two
    vector fields on the switching surface): the heel stays at the ground with no force
    (no friction either), the torques the blend lam tau_ground + (1 - lam) tau_flight that
    holds its vertical acceleration at zero, lam = a_f / (a_f - a_g) with a_g > 0 > a_f the
    heel's vertical acceleration in flight under each law's delivered torques. The
    accelerations are affine in the torques, so the blend's are the same blend of the two
    flight accelerations. Fills the blended outputs and sdd; returns (a_g, a_f). ``w``:
    scratch."""
    cmf, cvf, cints = P.ctrl_mats_flight, P.ctrl_vecs_flight, P.ctrl_ints
    pm, pv, pints = P.plant_mats, P.plant_vecs, P.plant_ints
    n = s.shape[0]
    m = n - 1
    Rr = pints[_R]
    sc = pv[_SC]
    o = 0
    tcf, o = take(w, o, m)
    tauf, o = take(w, o, m)
    tnetf, o = take(w, o, m)
    tstopf, o = take(w, o, m)
    rhf, o = take(w, o, m)
    acf, o = take(w, o, m)
    sddf, o = take(w, o, n)
    dWf, o = take(w, o, m * Rr)
    dWf = dWf.reshape((m, Rr))
    bq, o = take(w, o, m)
    bs, o = take(w, o, n)
    Mq, o = take(w, o, m * m)
    Mq = Mq.reshape((m, m))
    Ms, o = take(w, o, n * n)
    Ms = Ms.reshape((n, n))
    control_law(s, sd, W, qr, vr, ar, ff, hff, cmf, cvf, cints, w[o:], tcf, dWf, rhf, acf)
    joint_torques(s, sd, tcf, pints[_SERVO], pv[_STALL], pv[_W0], pv[_VISC], pv[_COUL],
                  sc[_EPS], pints[_STOPS], pv[_LOWER], pv[_UPPER], pv[_KSTOP], pv[_CSTOP],
                  tauf, tstopf, tnetf)
    terms_into(s, sd, pm[_KFLIGHT], pv[_I], pv[_ZEROS], 0, Mq, bq, Ms, bs, w[o:])
    plant_accelerations(0, tnet, bq, bs, Mq, Ms, sdd)     # the ground law's; Ms factored
    sddf[0] = -bs[0]
    for i in range(m):
        sddf[i + 1] = tnetf[i] - bs[i + 1]
    cholesky_substitute(Ms.reshape(n * n), 0, n, sddf, 0, 1, 0)
    a_g = _heel_acc_free(s, sd, sdd, pv)
    a_f = _heel_acc_free(s, sd, sddf, pv)
    if a_g > a_f:
        lam = min(1.0, max(0.0, a_f / (a_f - a_g)))
    else:
        lam = 0.0 if a_f >= 0.0 else 1.0
    mu_ = 1.0 - lam
    for i in range(n):
        sdd[i] = lam * sdd[i] + mu_ * sddf[i]
    for i in range(m):
        tau_cmd[i] = lam * tau_cmd[i] + mu_ * tcf[i]
        tau[i] = lam * tau[i] + mu_ * tauf[i]
        tnet[i] = lam * tnet[i] + mu_ * tnetf[i]
        rho_hat[i] = lam * rho_hat[i] + mu_ * rhf[i]
        a_c[i] = lam * a_c[i] + mu_ * acf[i]
        for j in range(Rr):
            dW[i, j] = lam * dW[i, j] + mu_ * dWf[i, j]
    return a_g, a_f


evaluate = rhs = nb.njit(_SIG, **_JIT)(evaluate)
"""The system's right-hand side (kernels/dopri.py): :func:`evaluate` itself."""


@nb.njit(inline="always", **_JIT)
def _angles(y, n, ph, flat_angle, th, om):
    """Absolute angles and rates of the state (theta_1 held in flat)."""
    th[0] = flat_angle if _held(ph) else y[0]
    om[0] = 0.0 if _held(ph) else y[n]
    for i in range(1, n):
        th[i] = th[i - 1] + y[i]
        om[i] = om[i - 1] + y[n + i]


@nb.njit(**_JIT)
def _tip(y, P, th, om, out):
    """The foot tip's (x, y, vx, vy)."""
    pv, pints = P.plant_vecs, P.plant_ints
    n = pints[_N]
    _, oX, _ = _offsets(n, pints[_R])
    out[0] = y[oX]
    out[1] = y[oX + 1]
    out[2] = 0.0
    out[3] = 0.0
    if _com_based(pints[_PHASE]):
        rho, phi = pv[_RHO], pv[_PHI]
        out[2] = y[oX + 2]
        out[3] = y[oX + 3]
        for j in range(n):
            c = np.cos(th[j] + phi[j])
            sn = np.sin(th[j] + phi[j])
            out[0] -= rho[j] * c
            out[1] -= rho[j] * sn
            out[2] += rho[j] * sn * om[j]
            out[3] -= rho[j] * c * om[j]


@nb.njit(inline="always", **_JIT)
def _cone_armed(Fx, Fy, sc):
    """Whether the friction cone is checked: F_y or |F_x| at least the slip floor (both
    below it, the contact is opening and their ratio free)."""
    return Fy >= sc[_SLIPFLOOR] or abs(Fx) >= sc[_SLIPFLOOR]


@nb.njit(_GUARD_SIG, **_JIT)
def guard(t, y, g, P, f):
    """The guards of the module's table."""
    pv, pints, aux, scr = P.plant_vecs, P.plant_ints, P.aux, P.scratch
    n = pints[_N]
    m = n - 1
    ph = pints[_PHASE]
    sc = pv[_SC]
    ny = y.shape[0]
    th = scr[3 * ny:3 * ny + n]
    om = scr[3 * ny + n:3 * ny + 2 * n]
    tip = scr[3 * ny + 2 * n:3 * ny + 2 * n + 4]
    _angles(y, n, ph, sc[_FLATANGLE], th, om)
    _tip(y, P, th, om, tip)
    _, oX, _ = _offsets(n, pints[_R])
    heel = _on_heel(ph) or ph == GRAZE
    g[0] = tip[1] + GROUND_SKIN if (ph == FLIGHT or heel) else 1.0
    L = pv[_L]
    h = tip[1]
    for j in range(n):
        h += L[j] * np.sin(th[j])
        g[1 + j] = 1.0 if ((_held(ph) or heel) and j == 0) else h + GROUND_SKIN
    for k in range(n + 1, n + 6):
        g[k] = 1.0
    if ph == GRAZE:
        if not _memo_hit(t, y, P):
            f(t, y, scr[:ny], P)
        g[n + 1] = aux[8 * m + n + 4]      # the ground law no longer lifts the heel
        g[n + 2] = -aux[8 * m + n + 5]     # the flight law no longer drives it down
    elif _sliding(ph):
        if not _memo_hit(t, y, P):
            f(t, y, scr[:ny], P)
        Fy = aux[8 * m + n + 1]
        g[n + 1] = Fy
        g[n + 2] = -sc[_SIGMA] * tip[2]      # the tip's speed along its sliding direction
        if ph == SLIDE:
            g[n + 3] = aux[8 * m + n + 6]    # the slide's normal coefficient (Painleve)
        if ph == FLAT_SLIDE:
            g[n + 5] = aux[8 * m + n + 6]    # the held foot's normal coefficient (Painleve)
            if Fy >= sc[_SLIPFLOOR]:
                xi = aux[8 * m + n + 2] * np.cos(th[0])
                g[n + 3] = xi
                g[n + 4] = L[0] * Fy - xi
    elif _on_heel(ph):
        if not _memo_hit(t, y, P):
            f(t, y, scr[:ny], P)
        Fx = aux[8 * m + n]
        Fy = aux[8 * m + n + 1]
        g[n + 1] = Fy
        if ph == HEEL_SLIDE:   # the heel's speed along its sliding direction
            g[n + 2] = -sc[_SIGMA] * (tip[2] - L[0] * np.sin(th[0]) * om[0])
            g[n + 3] = aux[8 * m + n + 6]    # the slide's normal coefficient (Painleve)
        elif sc[_MU] >= 0.0 and _cone_armed(Fx, Fy, sc):
            g[n + 2] = sc[_MU] * Fy - abs(Fx)
    elif ph != FLIGHT:
        if not _memo_hit(t, y, P):
            f(t, y, scr[:ny], P)
        Fx = aux[8 * m + n]
        Fy = aux[8 * m + n + 1]
        g[n + 1] = Fy
        if sc[_MU] >= 0.0 and _cone_armed(Fx, Fy, sc):
            g[n + 2] = sc[_MU] * Fy - abs(Fx)
        if ph == FLAT and Fy >= sc[_SLIPFLOOR]:   # tau_ground and F_y vanish together
            xi = aux[8 * m + n + 2] * np.cos(th[0])
            g[n + 3] = xi
            g[n + 4] = L[0] * Fy - xi
    else:
        g[n + 5] = y[oX + 3]
    refs.triggers(P.ref_floats, P.ref_ints, P.switches, t, y[1:n], g, n + 6)


@nb.njit(**_JIT)
def _log_joint_impulse(P, out, n, scale):
    """Record the touchdown's peak joint impulse (N s), the largest |R_j| of the impact
    result ``out`` times ``scale`` (1 + e for the sticking map under Poisson's restitution),
    in the last logged row."""
    k = P.plant_ints[_NLOG]
    if k >= 1:
        P.log[k - 1, 10] = scale * peak_joint_impulse(out, 0, n)


# explicit signatures: called with int and float mixes and literal constants, these would
# compile one specialisation per mix
@nb.njit(types.void(PARAMS, f8, f8, f8, f8, f8, f8, f8, f8, f8, f8), **_JIT)
def _log(P, t, kind, before, after, a0, a1, a2, a3, a4, a5):
    log, pints = P.log, P.plant_ints
    k = pints[_NLOG]
    if k < log.shape[0]:
        row = log[k]
        row[0] = t
        row[1] = kind
        row[2] = before
        row[3] = after
        row[4] = a0
        row[5] = a1
        row[6] = a2
        row[7] = a3
        row[8] = a4
        row[9] = a5
        pints[_NLOG] = k + 1


@nb.njit(**_JIT)
def _segment_gains(P, k):
    """Segment k's controller (law and gains) becomes the active one."""
    cmf, cints, pm, pv = P.ctrl_mats_flight, P.ctrl_ints, P.plant_mats, P.plant_vecs
    m = cints[I_N] - 1
    for i in range(m):
        for j in range(m):
            cmf[M_KP][i, j] = pm[_KP_TABLE][k, i * m + j]
            cmf[M_KV][i, j] = pm[_KV_TABLE][k, i * m + j]
    S = pv[_SEG].shape[0] // 2   # the segments' laws, then their CoP margins
    cints[I_LAW] = int(pv[_SEG][k])
    pv[_SC][_COPMARGIN] = pv[_SEG][S + k]


@nb.njit(**_JIT)
def _enter_segment(P, k, t, y):
    """Segment k of the program starts at t: its gains, and its start state if it captures."""
    n = P.plant_ints[_N]
    refs.capture(P.ref_floats, P.ref_ints, P.switches, k, t, y[1:n], y[n + 1:2 * n])
    refs.switch(P.switches, k, t)
    _segment_gains(P, k)


@nb.njit(types.void(PARAMS, i8, f8, i8, f8a), **_JIT)
def _fire(P, code, t, ph, y):
    k = refs.next_on_event(P.ref_ints, P.switches, code)
    if k >= 0:
        _enter_segment(P, k, t, y)
        _log(P, t, EV_PROGRAM, ph, ph, k, code, 0.0, 0.0, 0.0, 0.0)


@nb.njit(**_JIT)
def _set_rates(y, n, om):
    y[n] = om[0]
    for i in range(1, n):
        y[n + i] = om[i] - om[i - 1]


# explicit signatures: the tests call these two from Python with the compiled rhs, which
# then reuses these compiles instead of building one that inlines the whole rhs
@nb.njit(f8(f8, f8a, PARAMS, f8a, f8a, _RHS), **_JIT)
def _tip_normal_acc_flight(t, y, P, th, om, f):
    """The foot tip's vertical acceleration if the chain flew freely from state y (flight)."""
    pv, pints, aux, scr = P.plant_vecs, P.plant_ints, P.aux, P.scratch
    n = pints[_N]
    m = n - 1
    ny = y.shape[0]
    keep = pints[_PHASE]
    pints[_PHASE] = FLIGHT
    f(t, y, scr[ny:2 * ny], P)
    pints[_PHASE] = keep
    rho, phi = pv[_RHO], pv[_PHI]
    a = -pv[_SC][_G]
    al = 0.0
    for j in range(n):
        al += aux[8 * m + j]
        psi = th[j] + phi[j]
        a -= rho[j] * (np.cos(psi) * al - np.sin(psi) * om[j] * om[j])
    return a


@nb.njit(**_JIT)
def _touchdown(t, y, P, f):
    """The touchdown of the foot tip (see the module's text). Returns the reset's action."""
    pv, pints, scr = P.plant_vecs, P.plant_ints, P.scratch
    n = pints[_N]
    m = n - 1
    ny = y.shape[0]
    sc = pv[_SC]
    e = sc[_E]
    mu = sc[_MU]
    _, oX, oE = _offsets(n, pints[_R])
    o = 3 * ny
    th = scr[o:o + n]
    om = scr[o + n:o + 2 * n]
    tip = scr[o + 2 * n:o + 2 * n + 4]
    vc = scr[o + 2 * n + 4:o + 2 * n + 6]
    rs = 3 * n + 12  # impact.result_size(n)
    out = scr[o + 2 * n + 6:o + 2 * n + 6 + rs]
    out0 = scr[o + 2 * n + 6 + rs:o + 2 * n + 6 + 2 * rs]
    _angles(y, n, FLIGHT, 0.0, th, om)
    _tip(y, P, th, om, tip)
    vc[0] = y[oX + 2]
    vc[1] = y[oX + 3]
    imp = pv[_IMP]
    S1 = np.empty((scratch_rows(n), 1))  # the impact kernels' scratch (a touchdown is rare)
    sticking = False
    if pints[_CONTACT] == STICKING:
        st = impact_one(th, om, vc, imp, S1, STICKING, 0.0, mu, out)
        if st == 0 and out[n + FEASIBLE] == 1.0:
            sticking = True
        else:
            _log(P, t, EV_FALLBACK, FLIGHT, FLIGHT, out[n + REQUIRED_FRICTION], mu,
                 out[n + IMPULSE], out[n + IMPULSE + 1],
                 0.0, 0.0)
    if not sticking:
        st = impact_one(th, om, vc, imp, S1, FRICTIONLESS, e, -1.0, out)
    if st != 0:
        _log(P, t, EV_FAILED, FLIGHT, FLIGHT, st, tip[3], 0.0, 0.0, 0.0, 0.0)
        return 1
    ke_before = out[n + KINETIC_ENERGY_BEFORE]
    ke_after = out[n + KINETIC_ENERGY_AFTER]
    if sticking and e > 0.0:  # Poisson: (1 + e) times the plastic impulse
        for j in range(n):
            out[j] = om[j] + (1.0 + e) * (out[j] - om[j])
        for k in range(2):
            out[n + COM_VEL_PLUS + k] = vc[k] + (1.0 + e) * (out[n + COM_VEL_PLUS + k] - vc[k])
            out[n + IMPULSE + k] *= 1.0 + e
            out[n + FOOT_VEL_PLUS + k] = -e * out[n + FOOT_VEL_MINUS + k]
        ke_after = ke_before + (1.0 - e * e) * (ke_after - ke_before)
    vn_minus = out[n + FOOT_VEL_MINUS + 1]
    vn_plus = out[n + FOOT_VEL_PLUS + 1]
    bounce = e > 0.0 and vn_plus > 0.0   # e = 0: a plastic touchdown (vn_plus is round-off)
    zeno = False
    t_acc = t
    if bounce and vn_plus <= sc[_ZENO]:
        # the free flight from the post-impact state: does the foot come straight back?
        ytmp = scr[2 * ny:3 * ny]
        for i in range(ny):
            ytmp[i] = y[i]
        _set_rates(ytmp, n, out[:n])
        ytmp[oX + 2] = out[n + COM_VEL_PLUS]
        ytmp[oX + 3] = out[n + COM_VEL_PLUS + 1]
        a_n = _tip_normal_acc_flight(t, ytmp, P, th, out[:n], f)
        if a_n < 0.0:
            zeno = True
            bounce = False
            t_acc = t + 2.0 * vn_plus / (-a_n * (1.0 - e)) if e < 1.0 else np.inf
    if bounce:
        _set_rates(y, n, out[:n])
        y[oX + 2] = out[n + COM_VEL_PLUS]
        y[oX + 3] = out[n + COM_VEL_PLUS + 1]
        y[oE + m + 1] += ke_before - ke_after
        pints[_BOUNCES] += 1
        _log(P, t, EV_BOUNCE, FLIGHT, FLIGHT, out[n + IMPULSE], out[n + IMPULSE + 1],
             ke_before - ke_after,
             vn_minus, vn_plus, pints[_BOUNCES])
        _log_joint_impulse(P, out, n, 1.0 + e if sticking else 1.0)
        _fire(P, PE_TOUCHDOWN, t, FLIGHT, y)
        return 0
    if zeno:
        _log(P, t, EV_ZENO, FLIGHT, STANCE, pints[_BOUNCES], t_acc, vn_plus, 0.0, 0.0, 0.0)
    # the foot comes to rest: it stays only by sticking (the plastic sticking map)
    if not (sticking and e == 0.0):
        st = impact_one(th, om, vc, imp, S1, STICKING, 0.0, mu, out0)
        if st != 0 or out0[n + FEASIBLE] != 1.0:
            # cannot stick: the frictionless plastic map, and the tip slides on
            if e != 0.0 or sticking:
                st = impact_one(th, om, vc, imp, S1, FRICTIONLESS, 0.0, -1.0, out)
                if st != 0:
                    _log(P, t, EV_FAILED, FLIGHT, FLIGHT, st, tip[3], 0.0, 0.0, 0.0, 0.0)
                    return 1
                ke_after = out[n + KINETIC_ENERGY_AFTER]
            _set_rates(y, n, out[:n])
            y[oX + 2] = out[n + COM_VEL_PLUS]
            y[oX + 3] = out[n + COM_VEL_PLUS + 1]
            y[oE + m + 1] += ke_before - ke_after
            pints[_BOUNCES] = 0
            if mu < 0.0:
                # unlimited friction, yet sticking would need the ground to pull: the
                # frictionless map leaves the foot on the ground unpressed, and the flight
                # goes on (a new touchdown follows if the body brings it down later)
                _log(P, t, EV_TOUCHDOWN, FLIGHT, FLIGHT, out[n + IMPULSE], out[n + IMPULSE + 1],
                     ke_before - ke_after, vn_minus, out[n + FOOT_VEL_PLUS + 1],
                     out0[n + REQUIRED_FRICTION])
                _log_joint_impulse(P, out, n, 1.0)
                ytmp = scr[2 * ny:3 * ny]
                for i in range(ny):
                    ytmp[i] = y[i]
                a_n = _tip_normal_acc_flight(t, ytmp, P, th, out[:n], f)
                if out[n + FOOT_VEL_PLUS + 1] <= sc[_ZENO] and a_n < 0.0:
                    # ... but it drives the foot straight back into the ground: the tip
                    # would have to slide, with no friction coefficient to slide with (mu
                    # None); touchdowns at this same instant would repeat without end
                    _log(P, t, EV_SLIP, FLIGHT, FLIGHT, out[n + FOOT_VEL_PLUS], a_n, mu, 0.0,
                         0.0, 0.0)
                    return 1
                return 0
            _log(P, t, EV_TOUCHDOWN, FLIGHT, SLIDE, out[n + IMPULSE], out[n + IMPULSE + 1],
                 ke_before - ke_after, vn_minus, out[n + FOOT_VEL_PLUS + 1],
                 out0[n + REQUIRED_FRICTION])
            _log_joint_impulse(P, out, n, 1.0)
            vt = out[n + FOOT_VEL_PLUS]
            sigma = -1.0 if vt > 0.0 else 1.0       # friction against the sliding
            _enter_slide(t, y, P, sigma, sigma * mu, 0.0, f)
            _fire(P, PE_TOUCHDOWN, t, SLIDE, y)
            _fire(P, PE_LANDING, t, SLIDE, y)
            return 0
        for i in range(rs):
            out[i] = out0[i]
        ke_after = out[n + KINETIC_ENERGY_AFTER]
    _set_rates(y, n, out[:n])
    y[oX] = tip[0]
    y[oX + 1] = 0.0
    y[oX + 2] = 0.0
    y[oX + 3] = 0.0
    y[oE + m + 1] += ke_before - ke_after
    pints[_PHASE] = STANCE
    _log(P, t, EV_TOUCHDOWN, FLIGHT, STANCE, out[n + IMPULSE], out[n + IMPULSE + 1],
         ke_before - ke_after, vn_minus, out[n + FOOT_VEL_PLUS + 1], out[n + REQUIRED_FRICTION])
    _log_joint_impulse(P, out, n, 1.0)
    pints[_BOUNCES] = 0
    _fire(P, PE_TOUCHDOWN, t, STANCE, y)
    _fire(P, PE_LANDING, t, STANCE, y)
    return 0


@nb.njit(**_JIT)
def _foot_rows(th, P, J):
    """J (4, n + 2): the velocities of the foot tip (rows TIP_X, TIP_Y) and of the heel
    (HEEL_X, HEEL_Y) in terms of the chain's free-body velocities v = (c_x', c_y', omega_1 ..
    omega_n) (absolute rates): tip = c - sum_j rho_j u(psi_j), heel = tip + l_1 u(theta_1)."""
    pv = P.plant_vecs
    n = th.shape[0]
    rho, phi, l1 = pv[_RHO], pv[_PHI], pv[_L][0]
    for a in range(4):
        for k in range(n + 2):
            J[a, k] = 0.0
    J[TIP_X, 0] = 1.0
    J[TIP_Y, 1] = 1.0
    J[HEEL_X, 0] = 1.0
    J[HEEL_Y, 1] = 1.0
    for j in range(n):
        J[TIP_X, 2 + j] = rho[j] * np.sin(th[j] + phi[j])
        J[TIP_Y, 2 + j] = -rho[j] * np.cos(th[j] + phi[j])
        J[HEEL_X, 2 + j] = J[TIP_X, 2 + j]
        J[HEEL_Y, 2 + j] = J[TIP_Y, 2 + j]
    J[HEEL_X, 2] -= l1 * np.sin(th[0])
    J[HEEL_Y, 2] += l1 * np.cos(th[0])


@nb.njit(**_JIT)
def _foot_impulse(th, om, vc, P, rows, target, lam, om_out, vc_out, smu=np.nan):
    """The impulse on the foot's points that sets the point velocities ``rows`` (TIP_X ..
    HEEL_Y, k of them) to ``target``, the chain a free body at angles th, rates om (absolute)
    and COM velocity vc: with the free body's mass matrix blockdiag(m, m, M(theta)) (eq. 5's
    rotational one about the COM), D lam = target - J v with D = J M^-1 J^T, and
    v+ = v + M^-1 J^T lam. Fills lam (k, N s along the rows), om_out and vc_out; returns
    the kinetic energy lost (J). With ``smu`` a number, rows[0] a tangential row and the
    others normal ones, the foot slides through the impact: the tangential impulse is smu
    times the normal ones' sum (Coulomb's, smu = sigma mu; on the flat foot the two points'
    tangential impulses act along one line, the ground) and only the normal velocities are
    set: for one point (D_yy + smu D_yx) lam_y = target_y - v_y. Allocates: impacts are
    rare."""
    pm, pv = P.plant_mats, P.plant_vecs
    n = th.shape[0]
    k = rows.shape[0]
    mass = pv[_SC][_MASS]
    J = np.empty((4, n + 2))
    _foot_rows(th, P, J)
    M = np.empty((n, n))
    r = np.empty(n)
    cc = np.empty(n)
    ss = np.empty(n)
    chain_terms_into(th, om, np.zeros(n), 0.0, pm[_KFLIGHT], pv[_I], pv[_ZEROS], M, r, cc, ss)
    ke_before = 0.5 * mass * (vc[0] ** 2 + vc[1] ** 2)
    for i in range(n):
        for j in range(n):
            ke_before += 0.5 * om[i] * M[i, j] * om[j]
    Mf = M.copy().reshape(n * n)
    cholesky_factor(Mf, 0, n, 0)
    A = np.empty((k, n + 2))        # row a: M^-1 J_a^T
    x = np.empty(n)
    for a in range(k):
        A[a, 0] = J[rows[a], 0] / mass
        A[a, 1] = J[rows[a], 1] / mass
        for j in range(n):
            x[j] = J[rows[a], 2 + j]
        cholesky_substitute(Mf, 0, n, x, 0, 1, 0)
        for j in range(n):
            A[a, 2 + j] = x[j]
    D = np.empty(k * k)
    for a in range(k):
        v = J[rows[a], 0] * vc[0] + J[rows[a], 1] * vc[1]
        for j in range(n):
            v += J[rows[a], 2 + j] * om[j]
        lam[a] = target[a] - v
        for b in range(k):
            d = 0.0
            for q in range(n + 2):
                d += J[rows[a], q] * A[b, q]
            D[a * k + b] = d
    if np.isfinite(smu):   # lam_0 = smu (lam_1 + ...): the normal rows' system in lam_1..
        if k == 2:
            lam[1] = lam[1] / (D[3] + smu * D[2])
        else:                  # k == 3: the other point's (x, y) and the struck point's y
            a11 = D[4] + smu * D[3]
            a12 = D[5] + smu * D[3]
            a21 = D[7] + smu * D[6]
            a22 = D[8] + smu * D[6]
            r1 = lam[1]
            r2 = lam[2]
            det = a11 * a22 - a12 * a21
            lam[1] = (a22 * r1 - a12 * r2) / det
            lam[2] = (a11 * r2 - a21 * r1) / det
        total = 0.0
        for a in range(1, k):
            total += lam[a]
        lam[0] = smu * total
    else:
        cholesky_factor(D, 0, k, 0)
        cholesky_substitute(D, 0, k, lam, 0, 1, 0)
    vc_out[0] = vc[0]
    vc_out[1] = vc[1]
    for j in range(n):
        om_out[j] = om[j]
    for a in range(k):
        vc_out[0] += A[a, 0] * lam[a]
        vc_out[1] += A[a, 1] * lam[a]
        for j in range(n):
            om_out[j] += A[a, 2 + j] * lam[a]
    ke_after = 0.5 * mass * (vc_out[0] ** 2 + vc_out[1] ** 2)
    for i in range(n):
        for j in range(n):
            ke_after += 0.5 * om_out[i] * M[i, j] * om_out[j]
    return ke_before - ke_after


@nb.njit(**_JIT)
def _log7(P, t, kind, before, after, a0, a1, a2, a3, a4, a5, a6):
    """:func:`_log` with a seventh number, in the row's last column."""
    k = P.plant_ints[_NLOG]
    _log(P, t, kind, before, after, a0, a1, a2, a3, a4, a5)
    if P.plant_ints[_NLOG] > k:
        P.log[k, 10] = a6


@nb.njit(**_JIT)
def _put_on_ground(y, P, heel):
    """The base point (the COM: a phase of :func:`_com_based`) moved so that the foot's tip,
    or with ``heel`` its heel, is at y = 0. A touchdown's or a strike's guard fires with the
    point GROUND_SKIN below the ground; a slide or the heel phase that kept it there would
    start the flight after its lift-off with that point's guard at 0, so a point sinking
    again was never seen (paper: 0.1-0.5 um below in 2.8 % of the draws; humanoid4: the heel
    34 um below for 8 ms after a lift-off from the heel)."""
    th, _, tip = _foot_state(y, P)
    h = tip[1] + (P.plant_vecs[_L][0] * np.sin(th[0]) if heel else 0.0)
    _, oX, _ = _offsets(P.plant_ints[_N], P.plant_ints[_R])
    y[oX + 1] -= h


@nb.njit(**_JIT)
def _foot_state(y, P):
    """(theta, omega (n,), the tip's (x, y, vx, vy)) of the state y in the current phase,
    views into P's scratch."""
    pv, pints, scr = P.plant_vecs, P.plant_ints, P.scratch
    n = pints[_N]
    ny = y.shape[0]
    th = scr[3 * ny:3 * ny + n]
    om = scr[3 * ny + n:3 * ny + 2 * n]
    tip = scr[3 * ny + 2 * n:3 * ny + 2 * n + 4]
    _angles(y, n, pints[_PHASE], pv[_SC][_FLATANGLE], th, om)
    _tip(y, P, th, om, tip)
    return th, om, tip


@nb.njit(**_JIT)
def _apply_impact(t, y, P, after, om2, vc2, loss):
    """The rates after an impact (absolute om2, COM velocity vc2) put in y, in the base point
    of the phase ``after`` (the COM, or the tip at rest), and the loss booked."""
    pints, scr = P.plant_ints, P.scratch
    n = pints[_N]
    ny = y.shape[0]
    _, oX, oE = _offsets(n, pints[_R])
    th = scr[3 * ny:3 * ny + n]
    om = scr[3 * ny + n:3 * ny + 2 * n]
    tip = scr[3 * ny + 2 * n:3 * ny + 2 * n + 4]
    _angles(y, n, pints[_PHASE], P.plant_vecs[_SC][_FLATANGLE], th, om)
    _com_from_tip(y, P, th, om)   # the COM's position (the base point of a tip phase)
    _set_rates(y, n, om2)
    y[oX + 2] = vc2[0]
    y[oX + 3] = vc2[1]
    pints[_PHASE] = FLIGHT
    if not _com_based(after):      # the tip, pinned, becomes the base point
        _tip(y, P, th, om2, tip)
        y[oX] = tip[0]
        y[oX + 1] = 0.0
        y[oX + 2] = 0.0
        y[oX + 3] = 0.0
    pints[_PHASE] = after
    if after == SLIDE or _on_heel(after):   # the struck point on the ground, not below
        _put_on_ground(y, P, _on_heel(after))
    y[oE + n] += loss              # the impact losses' slot (E's m + 1)


@nb.njit(**_JIT)
def _two_point(t, y, P, struck, kind):
    """An impact of the foot on the ground at its point ``struck`` (0: the tip, 1: the heel)
    while the other point is on the ground (held, at rest on it, or sliding: ``other_down``)
    or in the air. Unilateral over the two points (issue: the ground pushes, never pulls):

    1. both held: the other point's x and y stopped (a sliding tip too), the struck
       point's normal velocity -e times its own (Newton's restitution; e = 0 below
       ``zeno_speed``); kept when both normal impulses are >= 0;
    2. else the struck point alone: its x stopped and its normal velocity -e times its own;
       the other point then leaves (its normal velocity after comes out >= 0: with the
       Delassus matrix positive definite, the complementarity problem has one solution).

    Friction: the points in contact stick (their tangential velocity stopped) where that
    needs no more friction than mu; else they slide through the impact (Coulomb's impulse,
    sigma mu times the normal ones: in 1. along the other point's sliding, or for a point
    at rest against the friction sticking needed; in 2. against the struck point's
    tangential velocity) and slide on after. The validity record checks the
    tangential impulse against mu times the normal ones. The phase after: flat (both on the
    ground, at rest or sliding: FLAT_SLIDE), the struck point pivoting (stance on the tip,
    heel on the heel, or sliding: SLIDE, HEEL_SLIDE) with the other rising or bouncing, or
    flight (the struck point bounced, the other left). Logged as ``kind`` (heel_strike, tip_strike) with the
    struck point's normal impulse, the loss, its normal velocity before and after, the
    other point's (x, y) impulses and the struck point's tangential impulse."""
    pv, pints = P.plant_vecs, P.plant_ints
    n = pints[_N]
    sc = pv[_SC]
    e = sc[_E]
    ph = pints[_PHASE]
    th = np.empty(n)
    om = np.empty(n)
    _angles(y, n, ph, sc[_FLATANGLE], th, om)
    ytmp = y.copy()
    _com_from_tip(ytmp, P, th, om)
    _, oX, _ = _offsets(n, pints[_R])
    vc = np.array([ytmp[oX + 2], ytmp[oX + 3]])
    J = np.empty((4, n + 2))
    _foot_rows(th, P, J)
    sx, sy = (TIP_X, TIP_Y) if struck == 0 else (HEEL_X, HEEL_Y)
    ox, oy = (HEEL_X, HEEL_Y) if struck == 0 else (TIP_X, TIP_Y)
    vn = J[sy, 0] * vc[0] + J[sy, 1] * vc[1]
    vo = J[oy, 0] * vc[0] + J[oy, 1] * vc[1]
    for j in range(n):
        vn += J[sy, 2 + j] * om[j]
        vo += J[oy, 2 + j] * om[j]
    if not vn < 0.0:
        return 0
    ee = e if e * abs(vn) > sc[_ZENO] else 0.0
    om2 = np.empty(n)
    vc2 = np.empty(2)
    # 1. both points held: the other point's x and y, the struck point's y (a sliding point
    # is stopped by the impact too where that needs no more friction than mu; else it
    # slides on through the impact: Coulomb's impulse along its sliding, kept where it
    # loses energy and both normal impulses push)
    other_down = ph == STANCE or ph == SLIDE or _on_heel(ph)
    if other_down:
        lam = np.empty(3)
        rows3 = np.array([ox, oy, sy])
        target3 = np.array([0.0, 0.0, -ee * vn])
        loss = _foot_impulse(th, om, vc, P, rows3, target3, lam, om2, vc2)
        slow = abs(vn) <= sc[_ZENO]
        slid = False
        if sc[_MU] >= 0.0 and abs(lam[0]) > sc[_MU] * (lam[1] + lam[2]):
            # a sliding point slides on (its sigma); one at rest starts to slide against
            # the friction the sticking impulse needed (sigma its sign)
            sig = sc[_SIGMA] if (ph == SLIDE or ph == HEEL_SLIDE) else (
                1.0 if lam[0] > 0.0 else -1.0)
            lam_s = np.empty(3)
            om_s = np.empty(n)
            vc_s = np.empty(2)
            loss_s = _foot_impulse(th, om, vc, P, rows3, target3, lam_s, om_s, vc_s,
                                   sig * sc[_MU])
            if loss_s >= 0.0 and (slow or (lam_s[1] >= 0.0 and lam_s[2] >= 0.0)):
                slid = True
                sc[_SIGMA] = sig
                loss = loss_s
                lam[:] = lam_s
                om2[:] = om_s
                vc2[:] = vc_s
        if slow or (lam[1] >= 0.0 and lam[2] >= 0.0):
            if ee > 0.0:   # the struck point bounces; the other stays (a slid point, stopped)
                if slid:
                    stay = SLIDE if struck == 1 else HEEL_SLIDE
                else:
                    stay = STANCE if struck == 1 else HEEL
                _apply_impact(t, y, P, stay, om2, vc2, loss)
                _log7(P, t, kind, ph, stay, lam[2], loss, vn, -ee * vn, lam[0], lam[1], 0.0)
                return 0
            # both on the ground, at rest or sliding on: flat (theta_1 the nearest of 0 and pi)
            after = FLAT_SLIDE if slid else FLAT
            _apply_impact(t, y, P, after, om2, vc2, loss)
            flat = np.pi * np.floor(y[0] / np.pi + 0.5)
            y[0] = flat
            y[n] = 0.0
            sc[_FLATANGLE] = flat
            if after == FLAT_SLIDE:
                _put_on_ground(y, P, False)
            if slow and not (lam[1] >= 0.0 and lam[2] >= 0.0):
                # the rocking's end: alternate one-point impacts, each pushing, slower than
                # zeno_speed; taken to its limit, the foot at rest on both points (the
                # plastic two-point map, whose split of the impulse stands for the sum of
                # the sequence's and is not logged as an impact)
                _log(P, t, EV_ZENO, ph, after, 0.0, t, abs(vn), 0.0, 0.0, 0.0)
            else:
                _log7(P, t, kind, ph, after, lam[2], loss, vn, 0.0, lam[0], lam[1], 0.0)
            _fire(P, PE_FLAT, t, after, y)
            return 0
    # 2. the struck point alone; the other leaves (or was in the air): sticking, or where
    # that needs the ground to pull or more friction than mu, sliding (Coulomb's impulse
    # against the point's tangential velocity before; kept where it loses energy, else the
    # frictionless impulse), the point then sliding on (SLIDE, HEEL_SLIDE)
    lam = np.empty(2)
    rows = np.array([sx, sy])
    target = np.array([0.0, -ee * vn])
    loss = _foot_impulse(th, om, vc, P, rows, target, lam, om2, vc2)
    slides = False
    mu = sc[_MU]
    if mu >= 0.0 and (lam[1] < 0.0 or abs(lam[0]) > mu * lam[1]):
        vt = J[sx, 0] * vc[0] + J[sx, 1] * vc[1]
        for j in range(n):
            vt += J[sx, 2 + j] * om[j]
        sigma = -1.0 if vt > 0.0 else 1.0
        loss = _foot_impulse(th, om, vc, P, rows, target, lam, om2, vc2, sigma * mu)
        if not (loss >= 0.0 and lam[1] >= 0.0):
            loss = _foot_impulse(th, om, vc, P, rows, target, lam, om2, vc2, 0.0)
        slides = True
        sc[_SIGMA] = sigma
    if ee > 0.0:
        after = FLIGHT
    elif struck == 0:
        after = SLIDE if slides else STANCE
    else:
        after = HEEL_SLIDE if slides else HEEL
    _apply_impact(t, y, P, after, om2, vc2, loss)
    _log7(P, t, kind, ph, after, lam[1], loss, vn, -ee * vn, 0.0, 0.0, lam[0])
    if ph == FLIGHT:   # the heel first: a touchdown of the foot, and a landing if it stays
        _fire(P, PE_TOUCHDOWN, t, after, y)
        if after != FLIGHT:
            _fire(P, PE_LANDING, t, after, y)
    return 0


@nb.njit(**_JIT)
def _heel_strike(t, y, P):
    """Link 1's far end (the heel) reaches the ground in stance or while the tip slides, or
    first in flight: the two-point impact of :func:`_two_point` at the heel. Logged as ``heel_strike``: the heel's
    normal impulse, the loss, its normal velocity before and after, the tip's (x, y)
    impulses (zero when the tip was not held) and the heel's tangential impulse; the phase
    after says which points stay."""
    return _two_point(t, y, P, 1, EV_HEEL)


@nb.njit(**_JIT)
def _com_from_tip(y, P, th, om):
    """Base point: the pinned tip (stance, flat) -> the COM and its velocity (flight,
    slide); nothing to do when the base point is the COM already."""
    pv, pints = P.plant_vecs, P.plant_ints
    ph = pints[_PHASE]
    if _com_based(ph):
        return
    n = pints[_N]
    _, oX, _ = _offsets(n, pints[_R])
    rho, phi = pv[_RHO], pv[_PHI]
    cx = y[oX]
    cy = y[oX + 1]
    vx = 0.0
    vy = 0.0
    for j in range(n):
        c = np.cos(th[j] + phi[j])
        sn = np.sin(th[j] + phi[j])
        cx += rho[j] * c
        cy += rho[j] * sn
        vx -= rho[j] * sn * om[j]
        vy += rho[j] * c * om[j]
    y[oX] = cx
    y[oX + 1] = cy
    y[oX + 2] = vx
    y[oX + 3] = vy


@nb.njit(f8(f8, f8a, PARAMS, _RHS), **_JIT)
def _tip_acceleration_x(t, y, P, f):
    """The sliding point's horizontal acceleration in the current (slide) phase: the tip's,
    x_tip'' = x_cm'' + sum_j rho_j (sin psi_j alpha_j + cos psi_j omega_j^2), or in
    HEEL_SLIDE the heel's, x_tip'' - l_1 (sin theta_1 alpha_1 + cos theta_1 omega_1^2)."""
    pv, pints, aux, scr = P.plant_vecs, P.plant_ints, P.aux, P.scratch
    n = pints[_N]
    m = n - 1
    ny = y.shape[0]
    f(t, y, scr[ny:2 * ny], P)
    rho, phi = pv[_RHO], pv[_PHI]
    a = aux[8 * m + n] / pv[_SC][_MASS]
    th = 0.0
    om = 0.0
    al = 0.0
    for j in range(n):
        th += pv[_SC][_FLATANGLE] if (j == 0 and _held(pints[_PHASE])) else y[j]
        om += 0.0 if (j == 0 and _held(pints[_PHASE])) else y[n + j]
        al += aux[8 * m + j]
        psi = th + phi[j]
        a += rho[j] * (np.sin(psi) * al + np.cos(psi) * om * om)
    if pints[_PHASE] == HEEL_SLIDE:
        a -= pv[_L][0] * (np.sin(y[0]) * aux[8 * m] + np.cos(y[0]) * y[n] * y[n])
    return a


@nb.njit(**_JIT)
def _choose_sigma(t, y, P, sigma, f):
    """The friction must oppose the sliding it causes: if the sliding point (the tip, or the
    heel in HEEL_SLIDE; at rest) would accelerate along sigma mu F_y, the other direction is
    the consistent one (neither: Painleve's paradox; the first is kept and False
    returned)."""
    sc = P.plant_vecs[_SC]
    sc[_SIGMA] = sigma
    if _tip_acceleration_x(t, y, P, f) * sigma > 0.0:
        sc[_SIGMA] = -sigma
        if _tip_acceleration_x(t, y, P, f) * -sigma > 0.0:
            sc[_SIGMA] = sigma
            return False
    return True


@nb.njit(**_JIT)
def _enter_slide(t, y, P, sigma, Fx, Fy, f):
    """Stance, flat, heel (or a touchdown that cannot stick) -> the slide of the point on the
    ground (SLIDE, FLAT_SLIDE, HEEL_SLIDE): the friction force sigma mu F_y."""
    pv, pints, scr = P.plant_vecs, P.plant_ints, P.scratch
    n = pints[_N]
    ph = pints[_PHASE]
    ny = y.shape[0]
    th = scr[3 * ny:3 * ny + n]
    om = scr[3 * ny + n:3 * ny + 2 * n]
    _angles(y, n, ph, pv[_SC][_FLATANGLE], th, om)
    _com_from_tip(y, P, th, om)
    if ph == FLIGHT:   # a touchdown's sliding tip, put on the ground as a pinned one is
        _put_on_ground(y, P, False)
    after = FLAT_SLIDE if _held(ph) else (HEEL_SLIDE if _on_heel(ph) else SLIDE)
    pints[_PHASE] = after
    _choose_sigma(t, y, P, sigma, f)
    _log(P, t, EV_SLIDE, ph, after, Fx, Fy, pv[_SC][_MU], pv[_SC][_SIGMA], 0.0, 0.0)


@nb.njit(**_JIT)
def _stick(t, y, P):
    """Slide -> stance (flat slide -> flat): the sliding tip has stopped; the base point
    becomes the tip. Heel slide -> heel: the heel has stopped (the base point stays the
    COM)."""
    pints, scr = P.plant_ints, P.scratch
    n = pints[_N]
    ny = y.shape[0]
    _, oX, _ = _offsets(n, pints[_R])
    th = scr[3 * ny:3 * ny + n]
    om = scr[3 * ny + n:3 * ny + 2 * n]
    tip = scr[3 * ny + 2 * n:3 * ny + 2 * n + 4]
    ph = pints[_PHASE]
    _angles(y, n, ph, P.plant_vecs[_SC][_FLATANGLE], th, om)
    _tip(y, P, th, om, tip)
    if ph == HEEL_SLIDE:
        l1 = P.plant_vecs[_L][0]
        pints[_PHASE] = HEEL
        _log(P, t, EV_STICK, ph, HEEL, tip[0] + l1 * np.cos(th[0]),
             tip[2] - l1 * np.sin(th[0]) * om[0], 0.0, 0.0, 0.0, 0.0)
        return
    y[oX] = tip[0]
    y[oX + 1] = 0.0
    y[oX + 2] = 0.0
    y[oX + 3] = 0.0
    after = FLAT if ph == FLAT_SLIDE else STANCE
    pints[_PHASE] = after
    _log(P, t, EV_STICK, ph, after, tip[0], tip[2], 0.0, 0.0, 0.0, 0.0)


@nb.njit(**_JIT)
def _liftoff(t, y, P):
    """Contact -> flight: the base point becomes the COM, with its velocity."""
    pv, pints, scr = P.plant_vecs, P.plant_ints, P.scratch
    n = pints[_N]
    ph = pints[_PHASE]
    sc = pv[_SC]
    _, oX, _ = _offsets(n, pints[_R])
    ny = y.shape[0]
    th = scr[3 * ny:3 * ny + n]
    om = scr[3 * ny + n:3 * ny + 2 * n]
    _angles(y, n, ph, sc[_FLATANGLE], th, om)
    _com_from_tip(y, P, th, om)
    cx, cy, vx, vy = y[oX], y[oX + 1], y[oX + 2], y[oX + 3]
    if _held(ph):
        y[0] = sc[_FLATANGLE]
        y[n] = 0.0
    y[oX] = cx
    y[oX + 1] = cy
    y[oX + 2] = vx
    y[oX + 3] = vy
    pints[_PHASE] = FLIGHT
    _log(P, t, EV_LIFTOFF, ph, FLIGHT, cx, cy, vx, vy, 0.0, 0.0)
    _fire(P, PE_LIFTOFF, t, FLIGHT, y)


@nb.njit(**_JIT)
def _painleve(t, y, P, f):
    """A slide of the tip or the heel alone (SLIDE, HEEL_SLIDE), or of the flat foot
    (FLAT_SLIDE: D and a_free of the foot held flat), whose normal coefficient D
    (aux; the sliding point's vertical acceleration is D F_y + a_free) is <= 0: Painleve's
    paradox. Then a_free > 0 has two solutions, the point leaving the ground and a contact
    force feeding itself (F_y = -a_free / D grows as it accelerates the point into the
    ground); the first is taken: the point lifts off (from the heel as
    :func:`_leave_heel` does; from the tip, or the flat foot, only when the flight torques
    drive neither the tip nor, for the flat foot, the heel straight back). a_free <= 0 has
    no solution without an impulsive force (a tangential impact, outside this model): the
    run ends with ``painleve`` (1 returned). For a uniform rod on its end D = (1 + 3 cos^2 theta - 3 sigma mu sin theta cos theta) / m,
    which needs mu > 4/3."""
    pints, aux, sc = P.plant_ints, P.aux, P.plant_vecs[_SC]
    n = pints[_N]
    m = n - 1
    ph = pints[_PHASE]
    f(t, y, P.scratch[:y.shape[0]], P)
    d_normal = aux[8 * m + n + 6]
    a_free = aux[8 * m + n + 7]
    if a_free > 0.0:
        if ph == HEEL_SLIDE:
            return _leave_heel(t, y, P, f)
        a_tip, a_heel = _flight_foot_acc(t, y, P, f)
        if a_tip >= 0.0 and (ph != FLAT_SLIDE or a_heel >= 0.0):
            _liftoff(t, y, P)
            return 0
    _log(P, t, EV_PAINLEVE, ph, ph, d_normal, a_free, sc[_SIGMA], sc[_MU], 0.0, 0.0)
    return 1


@nb.njit(**_JIT)
def _entry_check(t, y, P, f, pressing):
    """A contact phase just entered (touchdown, heel strike, roll) may already be impossible:
    a ground that would pull lifts off at once, a force outside the friction cone slips,
    a centre of pressure off the flat foot rolls onto the tip or tips over, a slide in
    Painleve's paradox lifts off or ends the run. Returns the reset's action. With
    ``pressing`` (the heel just back from grazing, where the ground law's heel acceleration
    crossed zero downwards) the heel's normal force, zero to rounding there and positive
    just after, is not read for a lift-off on the first pass."""
    pv, pints, aux, scr = P.plant_vecs, P.plant_ints, P.aux, P.scratch
    n = pints[_N]
    m = n - 1
    sc = pv[_SC]
    ny = y.shape[0]
    for k in range(3):
        ph = pints[_PHASE]
        if ph == FLIGHT or ph == GRAZE:
            return 0
        f(t, y, scr[:ny], P)
        Fx = aux[8 * m + n]
        Fy = aux[8 * m + n + 1]
        if (_sliding(ph) or ph == HEEL_SLIDE) and aux[8 * m + n + 6] <= 0.0:
            return _painleve(t, y, P, f)
        if pressing and k == 0 and _on_heel(ph) and Fy < 0.0:
            Fy = 0.0
        if Fy < 0.0 and ph == FLAT:
            k = _rest_contact(t, y, P, f)
            if k < 0:
                return 1      # chatter: the end
            if k == FLIGHT:
                return 0
            continue
        if Fy < 0.0:
            if _on_heel(ph):
                return _leave_heel(t, y, P, f)
            _liftoff(t, y, P)
            return 0
        if ph == SLIDE or ph == HEEL_SLIDE:
            return 0
        if ph != FLAT_SLIDE and sc[_MU] >= 0.0 and _cone_armed(Fx, Fy, sc) \
                and abs(Fx) > sc[_MU] * Fy:
            _enter_slide(t, y, P, 1.0 if Fx > 0.0 else -1.0, Fx, Fy, f)
            continue
        if not _held(ph) or Fy < sc[_SLIPFLOOR]:
            return 0
        xi = aux[8 * m + n + 2] * np.cos(y[0])
        if xi < 0.0:
            y[n] = 0.0
            after = SLIDE if ph == FLAT_SLIDE else STANCE
            pints[_PHASE] = after
            _log(P, t, EV_ROLL, ph, after, xi / Fy, 0.0, 0.0, 0.0, 0.0, 0.0)
            if after == SLIDE and not _choose_sigma(t, y, P, sc[_SIGMA], f):
                _stick(t, y, P)   # the tip at rest slides neither way: it sticks
            continue
        if xi > pv[_L][0] * Fy:
            if _heel_holds(t, y, P, f, xi / Fy):
                continue
            _log(P, t, EV_TIPPED, ph, ph, xi / Fy, 0.0, 0.0, 0.0, 0.0, 0.0)
            return 1
        return 0
    return 0


@nb.njit(**_JIT)
def _heel_vx(y, P):
    """The heel's horizontal velocity, m/s, in a COM-based phase."""
    th, om, tip = _foot_state(y, P)
    return tip[2] - P.plant_vecs[_L][0] * np.sin(th[0]) * om[0]


@nb.njit(**_JIT)
def _graze_to_heel(y, P):
    """A grazing heel (no force, free along the ground) taken back onto the ground: at rest
    on it (HEEL), or sliding on with friction against its motion (HEEL_SLIDE, sigma =
    -sign of its velocity) where it moves faster than GROUND_SKIN m/s; put on the ground."""
    vx = _heel_vx(y, P)
    if abs(vx) > GROUND_SKIN:
        P.plant_vecs[_SC][_SIGMA] = -1.0 if vx > 0.0 else 1.0
        P.plant_ints[_PHASE] = HEEL_SLIDE
    else:
        P.plant_ints[_PHASE] = HEEL
    _put_on_ground(y, P, True)


@nb.njit(**_JIT)
def _leave_heel(t, y, P, f):
    """The heel phase's normal force at or below 0: flight, unless the heel then falls into
    the ground (the controller's flight torques are not its heel phase's). Then no contact
    set holds: the run ends with ``chatter`` (1 returned; a real foot would vibrate at the
    ground). Lifted off regardless, the heel struck again at once: 1,000 events within 0.1
    ms on paper's deepest squat."""
    a_tip, a_heel = _flight_foot_acc(t, y, P, f)
    if a_heel >= 0.0:
        _liftoff(t, y, P)
        return 0
    pints, aux, sc = P.plant_ints, P.aux, P.plant_vecs[_SC]
    n = pints[_N]
    m = n - 1
    before = pints[_PHASE]
    sigma = sc[_SIGMA]
    scr = P.scratch[:y.shape[0]]
    if before == HEEL and sc[_MU] >= 0.0:
        # the heel at rest, held, pulled: it may slide instead, with the ground law's own
        # torques (its normal force >= 0, its friction against the sliding it causes)
        for sg in (1.0, -1.0):
            pints[_PHASE] = HEEL_SLIDE
            sc[_SIGMA] = sg
            f(t, y, scr, P)
            Fy = aux[8 * m + n + 1]
            if Fy >= 0.0 and aux[8 * m + n + 6] > 0.0 \
                    and _tip_acceleration_x(t, y, P, f) * sg <= 0.0:
                _log(P, t, EV_SLIDE, before, HEEL_SLIDE, sg * sc[_MU] * Fy, Fy, sc[_MU], sg,
                     0.0, 0.0)
                return 0
    pints[_PHASE] = GRAZE
    f(t, y, scr, P)
    a_g = aux[8 * m + n + 4]
    a_f = aux[8 * m + n + 5]
    if a_g > 0.0 and a_f < 0.0:
        _log(P, t, EV_GRAZE, before, GRAZE, a_g, a_f, 0.0, 0.0, 0.0, 0.0)
        return 0
    pints[_PHASE] = before
    sc[_SIGMA] = sigma
    _log(P, t, EV_CHATTER, before, FLIGHT, a_tip, a_heel, 0.0, 0.0, 0.0, 0.0)
    return 1


@nb.njit(**_JIT)
def _flight_foot_acc(t, y, P, f):
    """(tip, heel) vertical accelerations, m/s^2, were the foot of a COM-based phase in flight
    at the same state (the same layout: the base point is the COM); the phase is left as it
    was."""
    pints, scr = P.plant_ints, P.scratch
    ny = y.shape[0]
    before = pints[_PHASE]
    pints[_PHASE] = FLIGHT
    f(t, y, scr[:ny], P)
    a_tip, a_heel = _foot_normal_acc(y, P)
    pints[_PHASE] = before
    return a_tip, a_heel


@nb.njit(**_JIT)
def _foot_normal_acc(y, P):
    """(tip, heel) vertical accelerations, m/s^2, in the current phase, from the aux of the
    last evaluation at y: the base point's (the COM's, F / m - g; or the pinned tip's, 0)
    and the chain's angular accelerations."""
    pv, pints, aux, scr = P.plant_vecs, P.plant_ints, P.aux, P.scratch
    n = pints[_N]
    m = n - 1
    ny = y.shape[0]
    ph = pints[_PHASE]
    th = scr[3 * ny:3 * ny + n]
    om = scr[3 * ny + n:3 * ny + 2 * n]
    _angles(y, n, ph, pv[_SC][_FLATANGLE], th, om)
    rho, phi = pv[_RHO], pv[_PHI]
    a_tip = 0.0
    if _com_based(ph):
        a_tip = aux[8 * m + n + 1] / pv[_SC][_MASS] - pv[_SC][_G]
        al = 0.0
        for j in range(n):
            al += aux[8 * m + j]
            psi = th[j] + phi[j]
            a_tip -= rho[j] * (np.cos(psi) * al - np.sin(psi) * om[j] * om[j])
    al1 = aux[8 * m] if not _held(ph) else 0.0
    a_heel = a_tip + pv[_L][0] * (np.cos(th[0]) * al1 - np.sin(th[0]) * om[0] * om[0])
    return a_tip, a_heel


@nb.njit(**_JIT)
def _rest_contact(t, y, P, f):
    """The flat foot at rest whose two points the ground would both have to pull (F_y < 0
    with the foot held): the contact set that holds (the complementarity problem at the
    level of forces), tried in turn: the heel alone (its force >= 0, the tip not pressed
    into the ground), the tip alone (likewise), else flight. Returns the phase chosen; a
    roll is logged, a lift-off by :func:`_liftoff`. When flight presses a point into the
    ground too, no set holds and -1 is returned after logging ``chatter`` (terminal)."""
    pv, pints, aux, scr = P.plant_vecs, P.plant_ints, P.aux, P.scratch
    n = pints[_N]
    m = n - 1
    ny = y.shape[0]
    l1 = pv[_L][0]
    y[0] = pv[_SC][_FLATANGLE]
    y[n] = 0.0
    keep = y.copy()
    if _heel_holds(t, y, P, f, l1):
        return HEEL
    y[:] = keep
    pints[_PHASE] = STANCE
    f(t, y, scr[:ny], P)
    _, a_heel = _foot_normal_acc(y, P)
    if aux[8 * m + n + 1] >= 0.0 and a_heel >= 0.0:
        _log(P, t, EV_ROLL, FLAT, STANCE, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        return STANCE
    y[:] = keep
    pints[_PHASE] = FLAT
    _liftoff(t, y, P)
    f(t, y, scr[:ny], P)
    a_tip, a_heel = _foot_normal_acc(y, P)
    if a_tip >= 0.0 and a_heel >= 0.0:
        return FLIGHT
    # no contact set is consistent: the controller's torques differ with the phase it is
    # in, and each set's torques contradict that set (a point pressed into the ground in
    # flight, a pulling ground on it): the foot would chatter at the ground
    _log(P, t, EV_CHATTER, FLAT, FLIGHT, a_tip, a_heel, 0.0, 0.0, 0.0, 0.0)
    return -1


@nb.njit(**_JIT)
def _heel_holds(t, y, P, f, cop):
    """Flat -> heel (flat slide -> heel slide) if the heel alone holds the foot (its force
    >= 0 and the tip not pressed into the ground, with the controller's torques of the heel
    phase): the roll is made and logged, True; else y and the phase are left as they were,
    False."""
    pints, aux, scr = P.plant_ints, P.aux, P.scratch
    n = pints[_N]
    m = n - 1
    ny = y.shape[0]
    before = pints[_PHASE]
    keep = y.copy()
    k = pints[_NLOG]
    _roll_to_heel(t, y, P, cop)
    pints[_NLOG] = k
    f(t, y, scr[:ny], P)
    a_tip, _ = _foot_normal_acc(y, P)
    if aux[8 * m + n + 1] >= 0.0 and a_tip >= 0.0:
        _log(P, t, EV_ROLL, before, pints[_PHASE], cop, 0.0, 0.0, 0.0, 0.0, 0.0)
        return True
    y[:] = keep
    pints[_PHASE] = before
    return False


@nb.njit(**_JIT)
def _roll_to_heel(t, y, P, cop):
    """Flat -> heel (flat slide -> heel slide, sliding on along sigma): the centre of
    pressure reached the heel (or the tip's share of the force went below zero); the foot
    starts to turn about its heel, the base point becomes the COM."""
    pv, pints, scr = P.plant_vecs, P.plant_ints, P.scratch
    n = pints[_N]
    ny = y.shape[0]
    th = scr[3 * ny:3 * ny + n]
    om = scr[3 * ny + n:3 * ny + 2 * n]
    ph = pints[_PHASE]
    _angles(y, n, ph, pv[_SC][_FLATANGLE], th, om)
    y[0] = pv[_SC][_FLATANGLE]
    y[n] = 0.0
    _com_from_tip(y, P, th, om)
    after = HEEL_SLIDE if ph == FLAT_SLIDE else HEEL
    pints[_PHASE] = after
    _log(P, t, EV_ROLL, ph, after, cop, 0.0, 0.0, 0.0, 0.0, 0.0)


@nb.njit(_RESET_SIG, **_JIT)
def reset(t, y, i, P, f):
    """The event of guard i (the module's table)."""
    pv, pints, ctx = P.plant_vecs, P.plant_ints, P.contexts
    n = pints[_N]
    ph = pints[_PHASE]
    sc = pv[_SC]
    _, oX, _ = _offsets(n, pints[_R])
    action = 0
    # the contact just entered is checked once, below (one call site: numba links each
    # callee's code into its caller, and LLVM compiles every inlined copy; with a call per
    # branch this kernel took minutes to compile)
    check = False
    pressing = False
    if i == 0:
        if ph == GRAZE:     # the heel on the ground, at rest or sliding along it
            _graze_to_heel(y, P)
            ph = pints[_PHASE]
        if _on_heel(ph):    # the tip comes down while the heel is on the ground
            action = _two_point(t, y, P, 0, EV_TIPSTRIKE)
        else:
            action = _touchdown(t, y, P, f)
        check = action == 0
    elif i <= n:
        if i == 1 and (ph == STANCE or ph == FLIGHT or ph == SLIDE):
            action = _heel_strike(t, y, P)
            check = action == 0
        else:
            _log(P, t, EV_FELL, ph, ph, i, 0.0, 0.0, 0.0, 0.0, 0.0)
            action = 1
    elif i == n + 1:    # lift-off
        if ph == GRAZE:     # ... the ground law no longer lifts the heel: it presses on it
            _graze_to_heel(y, P)
            _log(P, t, EV_GRAZE_END, GRAZE, pints[_PHASE], _heel_vx(y, P), 0.0, 0.0, 0.0, 0.0,
                 0.0)
            check = True
            pressing = True
        elif _on_heel(ph):
            action = _leave_heel(t, y, P, f)
        else:
            _liftoff(t, y, P)
    elif i == n + 2 and ph == GRAZE:   # the flight law no longer drives the heel down
        _liftoff(t, y, P)
    elif i == n + 2:    # the friction cone left (the point slides on) or the slide stops
        m = n - 1
        aux = P.aux
        if _sliding(ph) or ph == HEEL_SLIDE:
            _stick(t, y, P)
        else:
            Fx = aux[8 * m + n]
            _enter_slide(t, y, P, 1.0 if Fx > 0.0 else -1.0, Fx, aux[8 * m + n + 1], f)
        check = True
    elif (i == n + 3 and (ph == SLIDE or ph == HEEL_SLIDE)) or (i == n + 5 and
                                                               ph == FLAT_SLIDE):
        action = _painleve(t, y, P, f)
    elif i == n + 3:    # the centre of pressure at the tip: the foot rolls onto it
        y[0] = sc[_FLATANGLE]
        y[n] = 0.0
        after = SLIDE if ph == FLAT_SLIDE else STANCE
        pints[_PHASE] = after
        _log(P, t, EV_ROLL, ph, after, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        if after == SLIDE and not _choose_sigma(t, y, P, sc[_SIGMA], f):
            _stick(t, y, P)
        check = True
    elif i == n + 4:    # ... at the heel: the foot rolls onto it (sliding on: HEEL_SLIDE)
        if _heel_holds(t, y, P, f, pv[_L][0]):
            check = True
        else:
            _log(P, t, EV_TIPPED, ph, ph, pv[_L][0], 0.0, 0.0, 0.0, 0.0, 0.0)
            action = 1
    elif i == n + 5:
        _log(P, t, EV_APEX, FLIGHT, FLIGHT, y[oX], y[oX + 1], 0.0, 0.0, 0.0, 0.0)
        _fire(P, PE_APEX, t, FLIGHT, y)
    else:
        k = i - (n + 6) + 1
        _enter_segment(P, k, t, y)
        _log(P, t, EV_PROGRAM, ph, ph, k, -1.0, 0.0, 0.0, 0.0, 0.0)
    if check:
        action = _entry_check(t, y, P, f, pressing)
    kev = pints[_NEV]
    if kev < ctx.shape[0]:
        ctx[kev, 0] = pints[_PHASE]
        ctx[kev, 1] = P.switches[0]
        ctx[kev, 2] = P.switches[1]
        ctx[kev, 3] = sc[_FLATANGLE]
        ctx[kev, 4] = pints[_BOUNCES]
        ctx[kev, 5] = sc[_SIGMA]
        pints[_NEV] = kev + 1
    P.scratch[_memo_offset(P, y.shape[0]) + 1] = 0.0   # the phase or segment may have changed
    return action


@nb.njit(**_JIT)
def restore(P, phase, seg, seg_start, flat_angle):
    """Put the run's context (phase, reference segment, flat angle) back, for replays."""
    P.plant_ints[_PHASE] = phase
    P.switches[0] = seg
    P.switches[1] = seg_start
    P.plant_vecs[_SC][_FLATANGLE] = flat_angle
    _segment_gains(P, int(seg))


def aux_series(T, Y, P, ctx_index, ctx):
    """aux at every saved state (T (N,), Y (N, ny)); sample i in the context
    ctx[ctx_index[i]] (-1: the start's)."""
    c = np.ascontiguousarray
    return _aux_series(rhs, c(T, dtype=float), c(Y, dtype=float), P,
                       c(ctx_index, dtype=np.int64), c(ctx, dtype=float))


@nb.njit(f8m(_RHS, f8a, f8m, PARAMS, i8a, f8m), **_JIT)
def _aux_series(f, T, Y, P, ctx_index, ctx):
    na = P.aux.shape[0]
    out = np.empty((T.shape[0], na))
    dy = np.empty(Y.shape[1])
    for i in range(T.shape[0]):
        k = ctx_index[i]
        if k >= 0:
            restore(P, int(ctx[k, 0]), ctx[k, 1], ctx[k, 2], ctx[k, 3])
            # sigma too: each slide's own (replayed with the last slide's, an earlier slide
            # of the other sign recorded its friction force along its sliding)
            P.plant_vecs[_SC][_SIGMA] = ctx[k, 5]
        f(T[i], Y[i], dy, P)
        out[i] = P.aux
    return out


def scratch_size(n, R):
    """The scratch array P.scratch; its last ny + 2 entries hold :func:`evaluate`'s memo."""
    ny = n_state(n, R)
    return 3 * ny + 2 * n + 6 + 2 * result_size(n) + 6 * n + n * n + (n + 1) ** 2 \
        + workspace_size(n, 0) + 16 + ny + 2


def n_guards(P) -> int:
    n = int(P.plant_ints[_N])
    return n + 6 + int(P.ref_ints[0]) - 1


def directions(P) -> np.ndarray:
    n = int(P.plant_ints[_N])
    G = n_guards(P)
    out = np.full(G, -1, dtype=np.int64)
    refs.trigger_directions(P.ref_ints, out, n + 6)
    return out


def solve(P, y0, t_eval, rtol, atol, max_steps, max_events, samples=0, interpolate=True):
    """Integrate the jump (see :func:`jumpbot.kernels.dopri.solver`); P is changed (its
    phase, program segment and logs are the run's). ``samples`` = 0 (the default): the
    guards are checked at the integrator's stages, where the contact guards reuse the
    stage's right-hand side (:func:`_memo_hit`), and only a step with a sign change there is
    scanned on its dense output (``samples`` > 0: that many dense samples per step too).
    ``interpolate``: the output samples inside a step come from its dense output, so the
    output grid costs no steps."""
    G = n_guards(P)
    return dopri.solver(PARAMS)(rhs, guard, reset, y0, t_eval, rtol, atol, 0.0,
                                int(max_steps), directions(P), np.zeros(G, dtype=np.int64),
                                int(max_events), int(samples), int(bool(interpolate)), P)


# --------------------------------------------------------------------------------------
# building the parameters, and reading what the kernel returns (Python, not compiled)
# --------------------------------------------------------------------------------------

ChainArrays = namedtuple("ChainArrays", ["K_flight", "I", "K_stance", "gb_stance"])
"""One robot's chain coefficients (:meth:`jumpbot.Robot.chain_arrays`): K about the COM
(flight) and about the foot tip (stance), the link inertias I and the stance's gravity
arms m g b (with off-line COMs the extended layouts [K | N] and [m g b | m g b'])."""

PlantArrays = namedtuple("PlantArrays", [
    "chain",           # ChainArrays of the true robot
    "gravity",         # g, m/s^2
    "mass",            # the total mass, kg
    "lengths",         # (n,) link lengths, m
    "rho", "phi",      # (n,) the whole COM's arms in polar form (see the module text)
    "com_offset",      # bool: some link's COM lies off its line
    "visc", "coul",    # (m,) joint friction, N m s/rad and N m
    "coulomb_velocity",  # rad/s: the width of the smoothed Coulomb law
    "servo", "stall", "no_load_speed",   # bool and (m,) servo limits (inf: none)
    "stops", "lower", "upper", "k_stop", "c_stop",  # bool and (m,) joint stops
    "impact",          # the impact pack of kernels/impact.py (kernels.packs)
    "slip_floor",      # N: the normal force below which a contact counts as opening
])
"""What the plant is made of, as :func:`pack` takes it."""

StageArrays = namedtuple("StageArrays", ["laws", "cop_margins", "Kp", "Kv"])
"""The program's stages: each one's law (closed_loop.PD, COMPUTED_TORQUE, HYBRID), its CoP
margin (m; < 0: off) and its gains (S, m*m) row-major."""

GroundArrays = namedtuple("GroundArrays", ["restitution", "mu", "zeno_speed", "sticking"])
"""e, mu (None: unlimited), the Zeno speed (m/s), the sticking touchdown map (bool)."""


def _fresh(a, dtype=float):
    """A fresh writable C array: one numba type for every case."""
    return np.array(a, dtype=dtype, order="C", copy=True)


def pack(*, model: ChainArrays, plant: PlantArrays, stages: StageArrays, hybrid, ground:
         GroundArrays, program, start_phase: int, flat_angle: float,
         max_events: int) -> JumpParams:
    """The :class:`JumpParams` of one run.

    ``model``: the controller's chain (the nominal robot); ``plant``: the true robot;
    ``hybrid``: the program's hybrid law (``Controller.compiled_law()`` of
    :class:`jumpbot.control.HybridFuzzy`) or None; ``program``: the reference program's
    pack ``(floats, ints)`` (:meth:`jumpbot.references.Program.pack`); ``start_phase``:
    FLIGHT, STANCE or FLAT.
    """
    from . import closed_loop as _cl

    n = plant.lengths.shape[0]
    m = n - 1
    S = stages.laws.shape[0]
    laws = np.r_[np.asarray(stages.laws, float), np.asarray(stages.cop_margins, float)]
    KP, KV = np.asarray(stages.Kp, float), np.asarray(stages.Kv, float)
    Kp = _fresh(KP[0].reshape(m, m).copy())
    Kv = _fresh(KV[0].reshape(m, m).copy())
    z2 = np.zeros((2 * m, 2 * m)) if hybrid is None else hybrid["P"]
    Gi = np.zeros((m, m)) if hybrid is None else hybrid["Gamma_inv"]
    R = 0 if hybrid is None else len(hybrid["basis"][0])
    eps = plant.coulomb_velocity
    zn = np.zeros(n)
    # the control law's (mats, vecs, ints) in closed_loop's named slots, one set for flight
    # and one for the ground; the slots the law does not read (the plant's, friction, the
    # servo: the jump's plant is its own) hold placeholders
    sc_ctrl = np.zeros(6)
    sc_ctrl[_cl.S_FOOT_ANGLE], sc_ctrl[_cl.S_COULOMB_WIDTH] = flat_angle, eps
    if hybrid is None:
        sc_ctrl[[_cl.S_W_MAX, _cl.S_W_BAND, _cl.S_SIGN, _cl.S_ROBUST_GAIN]] = 1.0, 0.5, 1.0, 0.0
        basis = (np.zeros(1), np.zeros(1), np.ones(1))
    else:
        sc_ctrl[[_cl.S_W_MAX, _cl.S_W_BAND, _cl.S_SIGN, _cl.S_ROBUST_GAIN]] = (
            hybrid["W_max"], hybrid["W_band"], hybrid["compensator_sign"], hybrid["robust_gain"])
        basis = hybrid["basis"]
    mo = model
    cm_f, cm_s = [None] * 6, [None] * 6
    cm_f[_cl.M_PLANT_K], cm_f[_cl.M_MODEL_K] = _fresh(mo.K_flight), _fresh(mo.K_flight.copy())
    cm_s[_cl.M_PLANT_K], cm_s[_cl.M_MODEL_K] = _fresh(mo.K_stance), _fresh(mo.K_stance.copy())
    cm_f[_cl.M_KP] = cm_s[_cl.M_KP] = Kp
    cm_f[_cl.M_KV] = cm_s[_cl.M_KV] = Kv
    cm_f[_cl.M_P] = cm_s[_cl.M_P] = _fresh(z2)
    cm_f[_cl.M_GAMMA_INV] = cm_s[_cl.M_GAMMA_INV] = _fresh(Gi)
    cv_f = [None] * 12
    cv_f[_cl.V_PLANT_I], cv_f[_cl.V_MODEL_I] = _fresh(mo.I), _fresh(mo.I.copy())
    for k in (_cl.V_PLANT_GB, _cl.V_MODEL_GB, _cl.V_VISC, _cl.V_COUL, _cl.V_STALL, _cl.V_W0):
        cv_f[k] = zn.copy()      # flight: no gravity term about the COM
    cv_f[_cl.V_SCALARS] = sc_ctrl
    cv_f[_cl.V_MF_KIND], cv_f[_cl.V_MF_CENTER], cv_f[_cl.V_MF_SLOPE] = (_fresh(b)
                                                                        for b in basis)
    cv_s = list(cv_f)
    cv_s[_cl.V_MODEL_GB] = _fresh(mo.gb_stance.copy())
    cints = np.zeros(6, dtype=np.int64)
    cints[_cl.I_N], cints[_cl.I_LO] = n, 1 if start_phase == FLAT else 0
    cints[_cl.I_LAW], cints[_cl.I_SERVO] = int(laws[0]), int(plant.servo)
    cints[_cl.I_ADAPT], cints[_cl.I_R] = int(hybrid is not None and hybrid["adapt"]), R
    cm_f, cm_s, cv_f, cv_s = tuple(cm_f), tuple(cm_s), tuple(cv_f), tuple(cv_s)
    stall = np.where(np.isfinite(plant.stall), plant.stall, 1e300)
    w0 = np.where(np.isfinite(plant.no_load_speed), plant.no_load_speed, 1e300)
    mu = ground.mu
    sc = np.array([plant.gravity, plant.mass, eps, ground.restitution,
                   -1.0 if mu is None else mu, ground.zeno_speed, flat_angle, plant.slip_floor,
                   1.0, laws[S]])
    pc = plant.chain
    pm = (_fresh(pc.K_flight), _fresh(pc.K_stance), _fresh(KP), _fresh(KV))
    pv = (_fresh(pc.I), _fresh(pc.gb_stance), _fresh(plant.rho), _fresh(plant.lengths),
          _fresh(plant.visc), _fresh(plant.coul), _fresh(stall), _fresh(w0), sc,
          _fresh(plant.lower), _fresh(plant.upper), _fresh(plant.k_stop), _fresh(plant.c_stop),
          np.array(plant.impact, dtype=float), _fresh(laws), zn.copy(), _fresh(plant.phi))
    pints = np.array([n, start_phase, int(plant.servo), 1 if ground.sticking else 0,
                      int(plant.stops), 0, 0, R, 0, 0, int(bool(plant.com_offset))],
                     dtype=np.int64)
    Rf, Ri = program
    ws = np.zeros(_cl.workspace_size(n, R) + 16 * n + 2 * n * R + 16)
    aux = np.zeros(aux_size(n))
    log = np.zeros((3 * max_events + 8, LOG_WIDTH))
    ctx = np.zeros((max_events + 1, CTX_WIDTH))
    scr = np.zeros(scratch_size(n, R))
    return JumpParams(cm_f, cm_s, cv_f, cv_s, cints, pm, pv, pints, ws, aux, _fresh(Rf),
                      _fresh(Ri, dtype=np.int64), np.zeros(2), log, ctx, scr)


def n_weights(P: JumpParams) -> int:
    """R, the fuzzy rules of the hybrid law (0 without one): the state holds m R weights."""
    return int(P.plant_ints[_R])


StateParts = namedtuple("StateParts", ["s", "sd", "W", "X", "Xd", "work_servo",
                                       "loss_friction", "loss_impact", "loss_stops",
                                       "loss_sliding"])
"""The parts of the state y (one sample or a leading sample axis): see the module text."""


def state_parts(Y, P: JumpParams) -> StateParts:
    """The named parts of states ``Y`` (..., ny) of a run with parameters ``P`` (views)."""
    n = int(P.plant_ints[_N])
    m = n - 1
    R = n_weights(P)
    oW, oX, oE = 2 * n, 2 * n + m * R, 2 * n + m * R + 4
    return StateParts(Y[..., :n], Y[..., n:2 * n], Y[..., oW:oX], Y[..., oX:oX + 2],
                      Y[..., oX + 2:oX + 4], Y[..., oE:oE + m], Y[..., oE + m],
                      Y[..., oE + m + 1], Y[..., oE + m + 2], Y[..., oE + m + 3])


def initial_state(P: JumpParams, s0, sd0, X0, Xd0) -> np.ndarray:
    """y0: the chain's angles and rates, the base point (COM or tip) and its velocity; the
    weights and the energy bookkeeping start at zero."""
    n = int(P.plant_ints[_N])
    y0 = np.zeros(n_state(n, n_weights(P)))
    v = state_parts(y0, P)
    v.s[:], v.sd[:], v.X[:], v.Xd[:] = s0, sd0, X0, Xd0
    return y0


AuxSeries = namedtuple("AuxSeries", [
    "tau_command", "tau", "rho_hat", "a_c", "q_d", "qd_d", "qdd_d", "tau_stop",  # (N, m)
    "sdd",             # (N, n) the accelerations of s
    "ground_force",    # (N, 2) N: the ground's force on the chain (0 in flight)
    "ground_torque",   # (N,) N m: the ground's torque on the flat foot about its tip
    "stop_energy",     # (N,) J: the stops' spring energy
    "graze_heel_acc",  # (N, 2) m/s^2: while the heel grazes (GRAZE), its vertical
    #                    acceleration under the ground law's and the flight law's torques
    "slide_normal",    # (N, 2): while the tip or the heel slides alone (SLIDE,
    #                    HEEL_SLIDE), the sliding point's normal coefficient D (1/kg) and
    #                    its vertical acceleration with no ground force a_free (m/s^2);
    #                    the flat foot's (FLAT_SLIDE), with the couple holding it flat
])
"""What :func:`evaluate` computes besides the rates, at each sample (:func:`aux_series`)."""


def read_aux(aux, n: int) -> AuxSeries:
    """The named columns of :func:`aux_series`'s (N, aux_size(n)) array."""
    m = n - 1
    cols = [aux[:, k * m:(k + 1) * m] for k in range(8)]
    return AuxSeries(*cols, aux[:, 8 * m:8 * m + n], aux[:, 8 * m + n:8 * m + n + 2],
                     aux[:, 8 * m + n + 2], aux[:, 8 * m + n + 3],
                     aux[:, 8 * m + n + 4:8 * m + n + 6], aux[:, 8 * m + n + 6:8 * m + n + 8])


LogRow = namedtuple("LogRow", ["t", "kind", "phase_before", "phase_after", "numbers"])
"""One logged event: its time, EVENT_KINDS name, PHASES names and its numbers (the six of
its kind, then a touchdown's peak joint impulse)."""


def read_log(P: JumpParams) -> list[LogRow]:
    """The run's event log, in order."""
    rows = P.log[:int(P.plant_ints[_NLOG])]
    return [LogRow(float(r[0]), EVENT_KINDS[int(r[1])], PHASES[int(r[2])], PHASES[int(r[3])],
                   r[4:].copy()) for r in rows]


def contexts(P: JumpParams, n_events: int) -> np.ndarray:
    """(n_events, CTX_WIDTH): the context after each integrator event, to replay the
    samples with :func:`aux_series`; columns phase, segment, segment start (s), flat
    angle (rad), bounces, the slide's sign sigma (as :func:`start_context`)."""
    return P.contexts[:n_events].copy()


def start_context(phase: int, flat_angle: float) -> tuple:
    """The context row of the run's start (no event yet)."""
    return (float(phase), 0.0, 0.0, float(flat_angle), 0.0, 1.0)


def flat_angles(ctx_rows) -> tuple[np.ndarray, np.ndarray]:
    """(phase codes, flat angles) of context rows."""
    c = np.asarray(ctx_rows)
    return c[:, 0].astype(int), c[:, 3]


def set_slide_sign(P: JumpParams, sigma: float) -> None:
    """Set sigma, the sign of the sliding friction force F_x = sigma mu F_y (a slide's
    resets choose it; a check of :func:`evaluate` in a slide sets it)."""
    P.plant_vecs[_SC][_SIGMA] = sigma
