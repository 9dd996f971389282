"""Type stubs of the massx extension module (python/module.cpp holds the docstrings).

Units SI (m, m/s, s, kg, rad), times absolute (s), vectors in the scenario's frame unless said.
Each subcommand function returns the CLI's `--json` report, parsed; propagate's "states" and
the "trajectory" of trajectory=True are NumPy arrays {"t": (N,), "position": (N, 3),
"velocity": (N, 3)}.
"""

import os
from typing import Any, Literal, Optional, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

Report = dict[str, Any]
PathLike = Union[str, os.PathLike[str]]
ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
Plan = Literal["drift-stop", "closest", "min-dv", "min-time"]
Trajectory = Union[None, bool, PathLike]

THROW_STATUS: tuple[str, str, str, str]

class InputError(ValueError):
    """Bad input: a scenario field (its JSON path and value), a file or an option (exit code 2)."""

class NoAnswer(Exception):
    """A valid question without an answer (exit code 1)."""
    reason: str
    report: Optional[Report]
    def __init__(self, reason: str, report: Optional[Report] = ...) -> None: ...

class Scenario:
    @staticmethod
    def load(path: PathLike) -> Scenario: ...
    @staticmethod
    def from_dict(d: dict[str, Any], source: str = "scenario") -> Scenario: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def frame(self) -> str: ...
    @property
    def mean_motion(self) -> float:
        """1/s"""
    @property
    def epoch(self) -> float:
        """s"""

def propagate(scenario: Scenario, *, body: Optional[Literal["thrower", "catcher"]] = None,
              to: Optional[float] = None, step: Optional[float] = None) -> Report: ...
def exchange(scenario: Scenario, *, te: Optional[float] = None, tm: Optional[float] = None,
             trajectory: Trajectory = None, safety_revs: Optional[float] = None,
             dv: Optional[Sequence[float]] = None) -> Report: ...
def solve_drift_stop(scenario: Scenario, *, roots: Optional[int] = None, window: Optional[float] = None,
                     te: Optional[float] = None, both_closed: bool = False,
                     trajectory: Trajectory = None, safety_revs: Optional[float] = None) -> Report: ...
def optimize(scenario: Scenario, objective: Literal["closest", "min-dv", "min-time"], *,
             trajectory: Trajectory = None, safety_revs: Optional[float] = None) -> Report: ...
def error_budget(scenario: Scenario, *, te: Optional[float] = None, tm: Optional[float] = None,
                 plan: Optional[Plan] = None, samples: Optional[int] = None, seed: Optional[int] = None,
                 threads: Optional[int] = None) -> Report: ...
def truth(scenario: Scenario, *, te: Optional[float] = None, tm: Optional[float] = None,
          plan: Optional[Plan] = None, gravity: Optional[Literal["two-body", "j2"]] = None,
          retarget: bool = False, revs: Optional[int] = None, trajectory: Trajectory = None,
          oem: Optional[PathLike] = None, safety_revs: Optional[float] = None,
          dv: Optional[Sequence[float]] = None) -> Report: ...
def campaign(scenario: Scenario, *, trajectory: Trajectory = None) -> Report: ...
def sweep(grid: Union[PathLike, dict[str, Any]], *, jobs: Optional[int] = None,
          shard: Optional[tuple[int, int]] = None, resume: bool = False,
          out: Optional[PathLike] = None) -> list[Any]: ...

def cw_stm(tau: ArrayLike, omega: float) -> FloatArray:
    """Phi(tau), shape tau.shape + (6, 6); paper frame, s, 1/s."""
def cw_propagate(state: ArrayLike, tau: ArrayLike, omega: float) -> FloatArray:
    """Phi(tau) @ state, shape tau.shape + (6,); paper frame, m, m/s."""
def states(scenario: Scenario, t: ArrayLike, body: Literal["thrower", "catcher"] = "thrower") -> FloatArray:
    """States at absolute times t before any exchange, shape t.shape + (6,); scenario frame."""
@overload
def drift_stop_dvx(scenario: Scenario, payload_mass: None = None) -> float: ...
@overload
def drift_stop_dvx(scenario: Scenario, payload_mass: ArrayLike) -> FloatArray: ...
@overload
def throw_dv(scenario: Scenario, t_e: ArrayLike, t_m: ArrayLike, *, status: Literal[False] = False) -> FloatArray: ...
@overload
def throw_dv(scenario: Scenario, t_e: ArrayLike, t_m: ArrayLike, *,
             status: Literal[True]) -> tuple[FloatArray, npt.NDArray[np.int8]]: ...
