"""paper's default plans, solved once per test process (a Plan is immutable): the height,
distance and landing tests of several modules replay the same few solves (each 15-30 s)."""

from __future__ import annotations

from functools import lru_cache


@lru_cache(maxsize=None)
def paper_plan(objective: str, land_capture: float | None = None):
    from jumpbot.planning import PlanSolver, Target, plan
    return plan("paper", Target(objective, land_capture=land_capture),
                solver=PlanSolver(progress=False))
