"""Type stub of the native module ``mmauv._mmauv`` (re-exported by ``mmauv``)."""

from os import PathLike
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str
#: The plant's nine states, in the order of the time series: x, y, theta, u, v, r, s, s_dot, w1.
STATE_NAMES: List[str]

#: A scenario: a preset name, a path to a TOML file, TOML text, or a dict of its tables.
ScenarioSpec = Union[str, "PathLike[str]", Mapping[str, Any]]
#: Overrides by key path, as the CLI's --set: {"controller.k_e": 50}.
Overrides = Optional[Mapping[str, Any]]

class ScenarioError(ValueError):
    """Bad input; ``str(err)`` is the CLI's message, ``problems`` lists every problem."""

    problems: List["Problem"]

class ScenarioWarning(UserWarning):
    """A problem of a scenario that does not stop the run."""

class Problem:
    """One problem: ``location: path: message`` as the CLI prints it."""

    #: Key path, e.g. "controller.k_e" ("" for a problem with the whole input).
    path: str
    #: What is wrong and what is allowed.
    message: str
    #: "file:line:column", "--set KEY=VALUE", or None.
    location: Optional[str]

class Divergence(TypedDict):
    t: float
    reason: str
    state: Dict[str, float]
    message: str

class Command(TypedDict):
    thrust: float
    w1c: float
    s_c: Optional[float]

class Result:
    """A finished run."""

    #: One float64 array per column of timeseries.csv, in its order.
    timeseries: Dict[str, npt.NDArray[np.float64]]
    #: The SI unit of each column.
    units: Dict[str, str]
    #: The figures of summary.json.
    summary: Dict[str, Any]
    #: "ok" or "diverged".
    status: str
    divergence: Optional[Divergence]
    #: The resolved scenario as TOML.
    scenario: str
    name: str
    warnings: List[Problem]
    def to_pandas(self) -> Any:
        """The time series as a pandas.DataFrame (units in df.attrs["units"])."""
    def write(
        self,
        dir: Union[str, "PathLike[str]"],
        plots: bool = True,
        report: bool = True,
        force: bool = False,
    ) -> List[Path]:
        """Writes the files of ``mmauv run`` into ``dir`` (``report.html`` when ``report``), by
        its folder rules (``force`` writes beside files mmauv did not write); returns their
        paths. Ctrl-C raises KeyboardInterrupt, none of the run's files written."""
    def __len__(self) -> int: ...

class Simulation:
    """The closed loop of a scenario, advanced one control period per ``step``."""

    def __init__(self, scenario: ScenarioSpec = "paper-nominal", set: Overrides = None) -> None: ...
    def step(self, thrust: Optional[float] = None, w1c: Optional[float] = None) -> None:
        """Records the current sample and advances one control period: ``step()`` with the
        scenario's controller, ``step(thrust, w1c)`` (N, N) with yours."""
    def controller_command(self) -> Command:
        """The scenario's controller's command at the current sample (asked once per sample)."""
    def result(self) -> Result:
        """The run as a Result, once ``done``."""
    #: Time of the current sample, s.
    t: float
    index: int
    periods: int
    #: x, y (m), theta (rad), u, v (m/s), r (rad/s), s (m), s_dot (m/s), w1 (N).
    state: Dict[str, float]
    #: x_d, y_d (m), x_d_dot, y_d_dot (m/s), x_d_ddot, y_d_ddot (m/s^2).
    reference: Dict[str, float]
    #: "free", "upper" or "lower".
    contact: str
    #: "running", "ok" or "diverged".
    status: str
    done: bool
    divergence: Optional[Divergence]
    scenario: str
    name: str
    control_period: float
    duration: float
    thrust_limits: Tuple[float, float]
    w1_max: float
    signals: List[str]

class CampaignResult:
    """A finished campaign."""

    #: Columns of runs.csv: index, varied keys, status, success, metrics, reason.
    runs: Dict[str, npt.NDArray[Any]]
    #: The figures of aggregate.json.
    aggregate: Dict[str, Any]
    name: str
    def to_pandas(self) -> Any: ...
    def __len__(self) -> int: ...

class CheckResult(TypedDict):
    name: str
    origin: str
    duration: float
    step: float
    control_period: float
    rows: int
    warnings: List[Problem]
    scenario: str
    message: str

def run(scenario: ScenarioSpec = "paper-nominal", set: Overrides = None) -> Result:
    """Runs a scenario to its end (the GIL released; Ctrl-C raises KeyboardInterrupt)."""

def check(scenario: ScenarioSpec, set: Overrides = None) -> CheckResult:
    """Validates a scenario without running it."""

def presets() -> Dict[str, str]:
    """The presets, scenarios then campaigns: {name: summary}."""

def show(name: str) -> str:
    """The TOML text of a preset."""

def campaign(
    spec: ScenarioSpec, set: Overrides = None, threads: Optional[int] = None
) -> CampaignResult:
    """Runs a campaign (the GIL released); identical results for any thread count."""
