"""Simulation core of jumpbot: what every simulator returns (:class:`Trajectory`, :class:`Event`)."""

from __future__ import annotations

from .trajectory import Event as Event
from .trajectory import Trajectory as Trajectory

__all__ = ["Trajectory", "Event"]
