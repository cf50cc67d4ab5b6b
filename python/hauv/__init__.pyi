import os
from typing import Any, Sequence

import numpy as np
import numpy.typing as npt

from ._hauv import (
    ConfigError as ConfigError,
    HauvError as HauvError,
    ModelError as ModelError,
    OutputError as OutputError,
    RefusedError as RefusedError,
    Result as Result,
    Scenario as Scenario,
    SimulationError as SimulationError,
    __version__ as __version__,
)

def run(scenario: Scenario, record: bool = True, *, allow_infeasible: bool = False, record_every: int = 1) -> Result: ...
def body(scenario: Scenario) -> dict[str, Any]: ...
def allocation(scenario: Scenario) -> dict[str, Any]: ...
def trajectory(times: Any, values: Any, query_times: Any, rest_at: Any = None) -> dict[str, npt.NDArray[np.float64]]: ...
def read_runs(directory: str | os.PathLike[str], *, source: str = "csv") -> Any: ...
def campaign(
    file: str | os.PathLike[str], out: str | os.PathLike[str], *, threads: int = 0, shard: Any = None,
    resume: bool = False, report: bool = True,
) -> Any: ...
def merge(dirs: Sequence[str | os.PathLike[str]], out: str | os.PathLike[str], *, report: bool = True) -> Any: ...
def design(
    file: str | os.PathLike[str], out: str | os.PathLike[str], *, force: bool = False, plots: bool = True,
) -> dict[str, Any]: ...
