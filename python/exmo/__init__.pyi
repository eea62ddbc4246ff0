# Type stub of the Python package exmo (docs/python.md).
import os
from typing import Any, Iterable, Literal, Mapping, Optional, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

_Array = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike  # numbers in SI, or strings with units ("30 deg", "1200 mm")
_Program = Union[Mapping[str, Any], str, os.PathLike[str]]
_Quantity = Union[float, str]
_Errors = Literal["raise", "nan"]
_Drives = TypedDict("_Drives", {"boom": float, "arm": float, "bucket": float})
_Ranges = TypedDict("_Ranges", {"boom": tuple[float, float], "arm": tuple[float, float],
                                "bucket": tuple[float, float]})

__version__: str
__all__: list[str]

class SiteProfile(TypedDict):
    x: _Array
    design: _Array
    existing: _Array

class Limits(TypedDict):
    coordinates: Literal["cylinders", "joints"]
    cylinders: Optional[_Ranges]
    joints: _Ranges
    max_speed: Optional[_Drives]
    max_acceleration: Optional[_Drives]
    pump_flow: Optional[float]

class Workspace(TypedDict):
    max_reach: float
    max_x: float
    min_y: float
    max_y: float
    max_depth_below_ground: float
    bucket_angle: tuple[float, float]

class Poses(TypedDict, total=False):
    cylinders: _Array  # (N, 3) or (3,); absent on a joint machine
    joints: _Array  # (N, 3) or (3,)
    tip: _Array  # (N, 2) or (2,)
    bucket_angle: Union[_Array, float]  # (N,), or a float for one configuration

class Event(TypedDict):
    time: float
    kind: str
    detail: str

class Error(ValueError):
    kind: str
    key: Optional[str]
    file: Optional[str]
    line: Optional[int]
    value: Optional[float]
    limit: Optional[float]
    def __init__(self, message: str, kind: str = ..., key: Optional[str] = ...,
                 file: Optional[str] = ..., line: Optional[int] = ...,
                 value: Optional[float] = ..., limit: Optional[float] = ...) -> None: ...
    @property
    def infeasible(self) -> bool: ...

class Machine:
    def __init__(self, name_or_path: str) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def coordinates(self) -> Literal["cylinders", "joints"]: ...
    @property
    def joint_values(self) -> Literal["urdf", "angles"]: ...
    @property
    def file(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def ground_y(self) -> float: ...
    @property
    def limits(self) -> Limits: ...
    def fk(self, cylinders: Optional[_ArrayLike] = None, joints: Optional[_ArrayLike] = None,
           errors: _Errors = "raise") -> Poses: ...
    def ik(self, tip: _ArrayLike, bucket_angle: _ArrayLike, errors: _Errors = "raise") -> Poses: ...
    def workspace(self, samples_per_cylinder: int = 41) -> Workspace: ...
    def bucket_angles(self, x: float, y: float) -> list[tuple[float, float]]: ...
    def __repr__(self) -> str: ...

class Plan:
    @property
    def table(self) -> dict[str, _Array]: ...
    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def columns(self) -> list[str]: ...
    def to_dataframe(self) -> Any: ...
    def write(self, directory: Union[str, os.PathLike[str]],
              format: Optional[Literal["ros", "json"]] = None) -> None: ...

class Simulation:
    plan: Plan
    @property
    def tracking(self) -> dict[str, npt.NDArray[Any]]: ...
    @property
    def metrics(self) -> dict[str, Any]: ...
    @property
    def events(self) -> list[Event]: ...
    def to_dataframe(self) -> Any: ...
    def write(self, directory: Union[str, os.PathLike[str]]) -> None: ...

def preset_names() -> list[str]: ...
def load_machine(name_or_path: Union[str, os.PathLike[str]]) -> Machine: ...
def plan(program: _Program, current: Optional[Sequence[_Quantity]] = None) -> Plan: ...
def simulate(program: _Program, faults: Iterable[Union[Mapping[str, Any], str]] = (),
             current: Optional[Sequence[_Quantity]] = None, *,
             feedforward: bool = ..., time_scaling: bool = ..., settle_time: _Quantity = ...,
             seed: int = ...,
             gravity: bool = ..., cutting_resistance: _Quantity = ...) -> Simulation: ...
def site_profile(design: Union[str, os.PathLike[str]], surface: str, *, easting: _Quantity,
                 northing: _Quantity, elevation: _Quantity, heading: _Quantity,
                 existing: Optional[str] = None, from_x: Optional[_Quantity] = None,
                 to_x: Optional[_Quantity] = None, step: _Quantity = "0.1 m") -> SiteProfile: ...
