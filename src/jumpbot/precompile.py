"""Compile jumpbot's numba kernels ahead of use: ``python -m jumpbot.precompile``.

The kernels are compiled on their first call and kept in numba's disk cache
(``src/jumpbot/kernels/__pycache__``, or ``NUMBA_CACHE_DIR``). ``make demo`` and ``make
test`` run this module right after installing, so the compile happens once, at install,
announced kernel module by kernel module (:mod:`jumpbot.compile_notice`), and not inside
the first jump or the test suite. It makes one small call of each compiled path: whole
jumps (one robot with a flat foot and one whose push-off slides; under the hybrid law and
under PD with a feed-forward table), flights, impacts (one
state and a batch, both maps), forward dynamics in every phase, tracking with every
built-in controller and plant, and a tracking batch. With the cache warm it takes a few
seconds and prints nothing but its last line.

A step that fails is reported in one line and the others go on: compiling ahead is an
optimisation, never a reason for an install to fail.
"""

from __future__ import annotations

import sys
import time

__all__ = ["STEPS", "main"]


def _jumps():
    import jumpbot
    from jumpbot.jump_design import controller_programs

    for name in ("paper", "humanoid4"):
        jumpbot.jump(name, duration=0.4, require_progress=False)
    # the hybrid law and PD with a feed-forward torque table (``design --jump``'s comparison)
    robot = jumpbot.load_robot("paper")
    for law in ("hybrid", "pd"):
        program = controller_programs(robot, jumpbot.default_program(robot))[law]
        jumpbot.jump(robot, program, duration=0.4, require_progress=False)


def _flight():
    import numpy as np

    import jumpbot

    robot = jumpbot.load_robot("paper")
    theta, omega = np.array([1.2, 1.9, 1.4]), np.array([0.5, -1.0, 0.3])
    com = jumpbot.kinematics.com_position(robot, theta) + [0.0, 0.1]
    jumpbot.simulate_flight(robot, (theta, omega, com, [0.2, 0.5]), 0.3, stop_at_touchdown=True)


def _impacts():
    import numpy as np

    import jumpbot

    robot = jumpbot.load_robot("paper")
    theta, omega, v = np.array([0.3, 1.2, 1.0]), np.zeros(3), np.array([0.0, -0.5])
    for model in ("frictionless", "sticking"):
        jumpbot.impact(robot, theta, omega, v, model=model)
        jumpbot.impact(robot, np.tile(theta, (8, 1)), np.tile(omega, (8, 1)),
                       np.tile(v, (8, 1)), model=model)


def _dynamics():
    import numpy as np

    import jumpbot

    robot = jumpbot.load_robot("paper")
    theta, omega, tau = np.array([0.0, 1.2, 1.0]), np.zeros(3), np.zeros(2)
    for phase in ("flight", "stance", "flat"):
        jumpbot.forward_dynamics(robot, phase, theta, omega, tau)
        jumpbot.forward_dynamics(robot, phase, np.tile(theta, (4, 1)), np.tile(omega, (4, 1)),
                                 np.tile(tau, (4, 1)))


def _tracking():
    import jumpbot

    for controller in ("pd", "computed_torque", "hybrid"):
        for plant in ("flat", "stance", "flight"):
            jumpbot.track("paper", controller, "paper", 0.05, plant=plant)


def _batch():
    import jumpbot
    from jumpbot.studies.batch import TrackRun, track_batch

    runs = [TrackRun(jumpbot.ControllerSettings("hybrid"))] * 2
    track_batch("paper", runs, duration=0.05)


STEPS = (("whole jumps", _jumps), ("flights", _flight), ("impacts", _impacts),
         ("forward dynamics", _dynamics), ("tracking", _tracking),
         ("tracking batches", _batch))
"""The calls made, in order: (what, function)."""


def main(argv=None) -> int:
    """Run every step of :data:`STEPS`; 0 always (a failed step is one line on stderr)."""
    from . import compile_notice

    compile_notice.announce()
    t0 = time.perf_counter()
    failed = []
    for what, step in STEPS:
        try:
            step()
        except Exception as exc:  # noqa: BLE001 - reported, the install goes on
            failed.append(what)
            print(f"jumpbot: precompile: {what} failed ({type(exc).__name__}: {exc}); "
                  "it compiles on first use instead", file=sys.stderr)
    done = len(STEPS) - len(failed)
    print(f"jumpbot: kernels ready ({done} of {len(STEPS)} groups, "
          f"{time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
