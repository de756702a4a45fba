"""The recoil models, one module each, and the one table that names them.

Every place that needs the list of models (the vehicle file's schema, the
launch command's param2 decoding, the tools' ``--model`` choices, the manual's
table) reads :data:`MODELS`.  Adding a model is one new module with ``NAME``,
``SUMMARY``, ``check`` and ``separate`` (see :mod:`sitl.physics.recoil.recoil_common`)
and one row here.

``code`` is the model's number in ``MAV_CMD_USER_1`` param2; 0 there means
"the vehicle's own model" (:data:`VEHICLE_DEFAULT_CODE`).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType

from sitl.physics.recoil import momentum, thesis, tube
from sitl.physics.recoil.recoil_common import LaunchSettings, RecoilForce, Refusal, Separation

#: param2 = 0 in the launch command: use the vehicle's configured model.
VEHICLE_DEFAULT_CODE = 0


@dataclass(frozen=True)
class RecoilModel:
    """One row of the registry: a model's name, its wire code and its module."""

    name: str
    code: int
    module: ModuleType

    @property
    def summary(self) -> str:
        """One line describing the model (the manual, ``--help``)."""
        return self.module.SUMMARY

    def check(self, *args, **kwargs) -> Refusal | None:
        return self.module.check(*args, **kwargs)

    def separate(self, *args, **kwargs) -> Separation:
        return self.module.separate(*args, **kwargs)


MODELS: tuple[RecoilModel, ...] = (
    RecoilModel(thesis.NAME, 1, thesis),
    RecoilModel(momentum.NAME, 2, momentum),
    RecoilModel(tube.NAME, 3, tube),
)

_BY_NAME = {m.name: m for m in MODELS}
_BY_CODE = {m.code: m for m in MODELS}
assert len(_BY_NAME) == len(_BY_CODE) == len(MODELS), "recoil model names and codes must be unique"
assert VEHICLE_DEFAULT_CODE not in _BY_CODE


def names() -> tuple[str, ...]:
    """Every model's name, in table order."""
    return tuple(m.name for m in MODELS)


def get(name: str) -> RecoilModel | None:
    """The model called ``name``, or None."""
    return _BY_NAME.get(name)


def by_code(code: int) -> RecoilModel | None:
    """The model with launch-command code ``code``, or None."""
    return _BY_CODE.get(code)


def code_of(name: str) -> int:
    """The launch-command code of ``name`` (``"vehicle"`` → 0); KeyError if unknown."""
    if name == "vehicle":
        return VEHICLE_DEFAULT_CODE
    return _BY_NAME[name].code


__all__ = ["MODELS", "RecoilModel", "LaunchSettings", "Refusal", "RecoilForce", "Separation",
           "VEHICLE_DEFAULT_CODE", "names", "get", "by_code", "code_of"]
