"""Default programs are kept on disk between runs (jumpbot.program_design.CACHE_ENV): the
kept one is the designed one exactly, a robot or source change designs anew, a damaged or
unwritable cache only costs the design."""

from __future__ import annotations

import dataclasses
import json

import pytest

import jumpbot
from jumpbot import program_design as pd


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(pd.CACHE_ENV, str(tmp_path))
    pd._default_program.cache_clear()
    yield tmp_path / "programs"
    pd._default_program.cache_clear()


def _as_text(program) -> str:
    return json.dumps(program.to_dict(), sort_keys=True)


def _count_designs(monkeypatch):
    calls = []
    design = pd._design_program

    def counted(*args):
        calls.append(args)
        return design(*args)

    monkeypatch.setattr(pd, "_design_program", counted)
    return calls


def test_a_kept_program_is_the_designed_one_and_is_not_designed_again(cache, monkeypatch):
    robot = jumpbot.load_robot("paper")
    calls = _count_designs(monkeypatch)
    first = jumpbot.default_program(robot)
    assert len(calls) == 1 and len(list(cache.glob("*.json"))) == 1
    pd._default_program.cache_clear()               # a new process: only the disk remains
    again = jumpbot.default_program(robot)
    assert len(calls) == 1, "designed again although it was kept"
    assert _as_text(again) == _as_text(first)
    assert _as_text(again) == _as_text(pd._design_program(robot))   # and exactly the design


def test_another_robot_or_other_arguments_or_sources_are_designed_anew(cache, monkeypatch):
    robot = jumpbot.load_robot("paper")
    calls = _count_designs(monkeypatch)
    jumpbot.default_program(robot, land_check=False)
    heavier = dataclasses.replace(robot, links=tuple(
        dataclasses.replace(lk, mass=lk.mass * 1.01) for lk in robot.links))
    jumpbot.default_program(heavier, land_check=False)
    jumpbot.default_program(robot, crouch=0.7, land_check=False)
    assert len(calls) == 3 and len(list(cache.glob("*.json"))) == 3
    pd._default_program.cache_clear()
    monkeypatch.setattr(pd, "_sources_digest", lambda: "other sources")
    jumpbot.default_program(robot, land_check=False)
    assert len(calls) == 4


def test_a_damaged_file_is_designed_again_and_replaced(cache, monkeypatch):
    robot = jumpbot.load_robot("paper")
    good = _as_text(jumpbot.default_program(robot, land_check=False))
    (path,) = cache.glob("*.json")
    path.write_text('{"name": "trunc')
    pd._default_program.cache_clear()
    calls = _count_designs(monkeypatch)
    assert _as_text(jumpbot.default_program(robot, land_check=False)) == good
    assert len(calls) == 1 and json.loads(path.read_text())["name"]


def test_off_keeps_nothing_and_an_unwritable_place_only_costs_the_design(tmp_path,
                                                                          monkeypatch):
    robot = jumpbot.load_robot("paper")
    monkeypatch.setenv(pd.CACHE_ENV, "off")
    pd._default_program.cache_clear()
    assert pd._cache_file(robot, ()) is None
    blocker = tmp_path / "a file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(pd.CACHE_ENV, str(blocker))
    pd._default_program.cache_clear()
    try:
        assert jumpbot.default_program(robot, land_check=False).stages
    finally:
        pd._default_program.cache_clear()
