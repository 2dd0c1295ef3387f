"""jumpbot: dynamics, landing impacts and trajectory-tracking control of planar jumping robots.

Units are SI and radians throughout; angles are absolute, counter-clockwise from +x, and
gravity acts along -y. See the README for the robot file format and the conventions.
"""

from __future__ import annotations

from . import coordinates as coordinates
from . import dynamics as dynamics
from . import kinematics as kinematics
from . import references as references
from .dynamics import ForwardDynamics as ForwardDynamics
from .dynamics import InverseDynamics as InverseDynamics
from .dynamics import forward_dynamics as forward_dynamics
from .dynamics import inverse_dynamics as inverse_dynamics
from .errors import InputError as InputError
from .errors import JumpbotError as JumpbotError
from .errors import RobotFileError as RobotFileError
from .errors import SimulationError as SimulationError
from .jumps import JumpProgram as JumpProgram
from .jumps import Stage as Stage
from .jumps import default_program as default_program
from .jumps import jump as jump
from .jumps import jump_many as jump_many
from .jumps import load_program as load_program
from .impact_map import Impact as Impact
from .impact_map import impact as impact
from .landing import LandingPosture as LandingPosture
from .landing import best_landing_posture as best_landing_posture
from .model import Actuator as Actuator
from .model import Joint as Joint
from .model import Link as Link
from .model import Robot as Robot
from .model import builtin_robots as builtin_robots
from .model import load_robot as load_robot
from .model import robot_from_dict as robot_from_dict
from .options import Actuation as Actuation
from .options import Ground as Ground
from .options import Solver as Solver
from .quantities import angular_momentum_com as angular_momentum_com
from .quantities import kinetic_energy as kinetic_energy
from .quantities import potential_energy as potential_energy
from .sim.flight import simulate_flight as simulate_flight
from .sim.tracking import Case as Case
from .sim.tracking import ControllerSettings as ControllerSettings
from .sim.tracking import Plant as Plant
from .sim.tracking import track as track
from .sim.trajectory import Event as Event
from .sim.trajectory import JumpSummary as JumpSummary
from .sim.trajectory import Trajectory as Trajectory
from .sim.trajectory import Violation as Violation

__version__ = "0.2.0.dev0"

_STUDIES = ("load_study", "run_study", "track_batch", "design")


def __getattr__(name: str):
    """Studies (:mod:`jumpbot.studies`: pandas, Dask) and :func:`jumpbot.plan`
    (:mod:`jumpbot.planning`: CasADi) load on first use, not at import."""
    if name in _STUDIES:
        from . import studies
        return getattr(studies, name)
    if name == "plan":  # jump planning (CasADi) loads on first use too
        from .planning import plan
        return plan
    raise AttributeError(f"module 'jumpbot' has no attribute {name!r}")
