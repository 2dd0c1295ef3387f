"""jumpbot: dynamics, landing impacts and trajectory-tracking control of planar jumping robots.

Units are SI and radians throughout; angles are absolute, counter-clockwise from +x, and
gravity acts along -y. See the README for the robot file format and the conventions.

The names below load on first use (PEP 562): ``import jumpbot`` itself is cheap and does
nothing, so the command line can say that the kernels compile before they do, and a
script pays only for what it uses.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

__version__ = "0.2.0.dev0"

_SUBMODULES = ("coordinates", "dynamics", "kinematics", "references")
_EXPORTS = {
    "ForwardDynamics": "dynamics",
    "InverseDynamics": "dynamics",
    "forward_dynamics": "dynamics",
    "inverse_dynamics": "dynamics",
    "InputError": "errors",
    "JumpbotError": "errors",
    "RobotFileError": "errors",
    "SimulationError": "errors",
    "JumpProgram": "jumps",
    "Stage": "jumps",
    "default_program": "jumps",
    "jump": "jumps",
    "jump_many": "jumps",
    "load_program": "jumps",
    "Impact": "impact_map",
    "impact": "impact_map",
    "LandingPosture": "landing",
    "PostureSearch": "landing",
    "best_landing_posture": "landing",
    "Actuator": "model",
    "Joint": "model",
    "Link": "model",
    "Robot": "model",
    "builtin_robots": "model",
    "load_robot": "robot_files",
    "robot_from_dict": "model",
    "Actuation": "options",
    "Ground": "options",
    "Solver": "options",
    "angular_momentum_com": "quantities",
    "kinetic_energy": "quantities",
    "potential_energy": "quantities",
    "simulate_flight": "sim.flight",
    "Case": "sim.tracking",
    "ControllerSettings": "sim.tracking",
    "Plant": "sim.tracking",
    "track": "sim.tracking",
    "Event": "sim.trajectory",
    "JumpSummary": "sim.trajectory",
    "Trajectory": "sim.trajectory",
    "Violation": "sim.trajectory",
    "plan": "planning",
    "load_study": "studies",
    "run_study": "studies",
    "track_batch": "studies",
    "design": "studies",
}
__all__ = sorted((*_SUBMODULES, *_EXPORTS, "__version__"))


def __getattr__(name: str):
    """The public names, each imported from its module on first use."""
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module 'jumpbot' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__


if TYPE_CHECKING:  # the same names for type checkers and editors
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
    from .landing import PostureSearch as PostureSearch
    from .landing import best_landing_posture as best_landing_posture
    from .model import Actuator as Actuator
    from .model import Joint as Joint
    from .model import Link as Link
    from .model import Robot as Robot
    from .model import builtin_robots as builtin_robots
    from .model import robot_from_dict as robot_from_dict
    from .options import Actuation as Actuation
    from .options import Ground as Ground
    from .options import Solver as Solver
    from .quantities import angular_momentum_com as angular_momentum_com
    from .quantities import kinetic_energy as kinetic_energy
    from .quantities import potential_energy as potential_energy
    from .robot_files import load_robot as load_robot
    from .sim.flight import simulate_flight as simulate_flight
    from .sim.tracking import Case as Case
    from .sim.tracking import ControllerSettings as ControllerSettings
    from .sim.tracking import Plant as Plant
    from .sim.tracking import track as track
    from .sim.trajectory import Event as Event
    from .sim.trajectory import JumpSummary as JumpSummary
    from .sim.trajectory import Trajectory as Trajectory
    from .sim.trajectory import Violation as Violation
    from .planning import plan as plan
    from .studies import load_study as load_study
    from .studies import run_study as run_study
    from .studies import track_batch as track_batch
    from .studies import design as design
