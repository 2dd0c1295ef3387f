"""Simulation core of jumpbot: what every simulator returns (a Trajectory, its Events)."""

from __future__ import annotations

from .trajectory import Event as Event
from .trajectory import Trajectory as Trajectory

__all__ = ["Trajectory", "Event"]
