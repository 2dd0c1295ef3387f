"""summary.md of the shock study holds the range of the ground impulse over the joint
angles at the nominal foot angle (tests/test_readme.py checks the README's 0.0230-0.0271 N s,
paper's full grid, against it)."""

import re

import numpy as np
import pytest

from jumpbot.shock import run_study
from jumpbot.viz import shock_plots


def test_summary_holds_the_joint_angle_range_at_the_nominal_foot_angle():
    result = run_study("paper", quick=True, progress=None)
    t, fa = result.table, result.summary["nominal_foot_angle"]
    post = t[(t.sweep == "posture") & (t.model == "frictionless")]
    at_foot = post[np.isclose(post["foot_angle"], fa)]
    assert at_foot[["q_1", "q_2"]].drop_duplicates().shape[0] == len(at_foot) > 10
    md = shock_plots.summary_markdown(result)
    m = re.search(r"At the nominal foot angle \(([\d.]+) rad\), the joint angles alone move "
                  r"the impulse from ([\d.]+) to ([\d.]+) \(x([\d.]+), over (\d+) grid "
                  r"postures", md)
    assert m, md
    angle, lo, hi, ratio, count = map(float, m.groups())
    assert angle == pytest.approx(fa, abs=1e-3)
    assert lo == pytest.approx(at_foot["impulse_norm"].min(), rel=1e-3)
    assert hi == pytest.approx(at_foot["impulse_norm"].max(), rel=1e-3)
    assert ratio == pytest.approx(hi / lo, rel=1e-2) and count == len(at_foot)
