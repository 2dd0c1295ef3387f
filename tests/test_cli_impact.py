"""``jumpbot impact``: JSON keys, the table, exit status 2 with one line on bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.cli import main
from jumpbot.impact_map import impact

KEYS = {"omega_plus", "com_vel_plus", "impulse", "foot_vel_minus", "foot_vel_plus",
        "kinetic_energy_before", "kinetic_energy_after", "joint_impulses",
        "required_friction", "feasible", "energy_loss_fraction"}
BASE = ["impact", "--robot", "paper", "--theta", "0.8,1.2,1.5", "--omega", "0.3,-0.2,0.1",
        "--com-vel", "0.1,-1"]


def test_json_keys_and_values(capsys):
    assert main(BASE + ["--restitution", "0.4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == KEYS
    r = impact(jumpbot.load_robot("paper"), [0.8, 1.2, 1.5], [0.3, -0.2, 0.1], [0.1, -1], 0.4)
    assert_allclose(out["impulse"], r.impulse, rtol=1e-15)
    assert_allclose(np.array(out["joint_impulses"]), r.joint_impulses, rtol=1e-15)
    assert out["feasible"] is True and out["required_friction"] == 0.0
    assert_allclose(out["energy_loss_fraction"], r.energy_loss_fraction, rtol=1e-15)
    assert 0.0 <= out["energy_loss_fraction"] <= 1.0


def test_sticking_json_with_negative_numbers_and_mu(capsys):
    argv = ["impact", "--theta", "-0.5,1.2,1.5", "--com-vel", "-0.3,-1", "--model", "sticking",
            "--mu", "0.01", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == KEYS and out["feasible"] is False and out["required_friction"] > 0.01
    assert_allclose(out["foot_vel_plus"], [0, 0], atol=1e-12)


def test_table_output(capsys):
    assert main(BASE + ["--model", "sticking"]) == 0
    text = capsys.readouterr().out
    for word in ("omega_plus", "impulse", "joint_impulse[1] ankle", "joint_impulse[2] knee",
                 "feasible", "N s"):
        assert word in text


@pytest.mark.parametrize("extra,match", [
    (["--restitution", "1.5"], "restitution"),
    (["--restitution", "nan"], "restitution"),
    (["--mu", "-1", "--model", "sticking"], "mu"),
    (["--model", "sticking", "--restitution", "0.5"], "plastic"),
    (["--model", "elastic"], "model"),
    (["--theta", "0.8,1.2"], "theta"),
    (["--com-vel", "0.1,-1,2"], "com-vel"),
    (["--com-vel", "0.1,2"], "not moving into the ground"),
    (["--omega", "a,b,c"], "omega"),
])
def test_bad_input_exit_2_one_line(extra, match, capsys):
    with pytest.raises(SystemExit) as info:
        rc = main(BASE + extra)
        raise SystemExit(rc)
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert match in err and len(err.splitlines()) == 1


@pytest.mark.parametrize("com_vel", ["0,-1e300", "1e300,-1e300"])
def test_overflowing_state_is_an_error_not_null_energies(com_vel, capsys):
    code = main(["impact", "--theta", "0.8,1.2,1.5", "--com-vel", com_vel, "--json"])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and "overflow" in err and err.count("\n") == 1
