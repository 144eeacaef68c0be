"""One declaration per parameter: :class:`ParamSpec` (name, type, default, unit, range, description).

From these declarations come the ROS descriptors (:mod:`baxter_model.ros.params`), the defaults of
every config dataclass and the generated ``docs/parameters.md``; ROS parameter files are read here.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from pathlib import Path

import yaml

from baxter_model.errors import BaxterDacError, ConfigError
from baxter_model.joints import N_JOINTS

TYPES = ("bool", "int", "float", "str", "float[]", "str[]")


@dataclasses.dataclass(frozen=True)
class ParamSpec:
    """Declaration of one parameter.

    Attributes:
        name: dotted ROS parameter name, e.g. ``dac.delta``.
        type: one of ``bool int float str float[] str[]``.
        default: default value (a list for arrays).
        unit: physical unit ("" if none).
        description: one line for humans (shown by ``ros2 param describe``).
        min: inclusive lower bound for numbers / array elements (None: none).
        max: inclusive upper bound (None: none).
        length: required array length (7 for per-joint arrays, None: any).
        choices: allowed strings (None: any).
        read_only: cannot change after start (ROS ``read_only``).

    """

    name: str
    type: str
    default: object
    unit: str
    description: str
    min: float | None = None
    max: float | None = None
    length: int | None = None
    choices: tuple[str, ...] | None = None
    read_only: bool = False

    def check(self, value: object) -> object:
        """Return ``value`` converted to this parameter's type, or raise ConfigError naming it."""
        n = self.name
        if self.type == "bool":
            if not isinstance(value, bool):
                raise ConfigError(f"{n}: expected true/false, got {value!r}")
            return value
        if self.type in ("int", "float"):
            return self._number(value, n)
        if self.type == "str":
            if not isinstance(value, str):
                raise ConfigError(f"{n}: expected a string, got {value!r}")
            if self.choices is not None and value not in self.choices:
                raise ConfigError(f"{n}: expected one of {list(self.choices)}, got {value!r}")
            return value
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{n}: expected a list, got {value!r}")
        if self.length is not None and len(value) != self.length:
            what = "joint values" if self.length == N_JOINTS else "values"
            raise ConfigError(f"{n}: expected {self.length} {what}, got {len(value)}")
        if self.type == "str[]":
            if not all(isinstance(v, str) for v in value):
                raise ConfigError(f"{n}: expected strings")
            return list(value)
        return [self._number(v, f"{n}[{i}]") for i, v in enumerate(value)]

    def _number(self, value: object, n: str) -> float | int:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{n}: expected a number, got {value!r}{_text_number_hint(value)}")
        if self.type == "int":
            if isinstance(value, float) and not value.is_integer():
                raise ConfigError(f"{n}: expected an integer, got {value!r}")
            value = int(value)
        else:
            value = float(value)
            if not math.isfinite(value):
                raise ConfigError(f"{n}: expected a finite number, got {value!r}")
        if self.min is not None and value < self.min:
            raise ConfigError(f"{n}: {value} is below the minimum {self.min} {self.unit}".rstrip())
        if self.max is not None and value > self.max:
            raise ConfigError(f"{n}: {value} is above the maximum {self.max} {self.unit}".rstrip())
        return value


def _text_number_hint(value: object) -> str:
    """A hint for a number that YAML 1.1 read as text (``1.0e9`` and ``1e9`` need the exponent's sign)."""
    if not isinstance(value, str):
        return ""
    try:
        float(value)
    except ValueError:
        return ""
    return f" (YAML reads {value} as text: write it with a signed exponent, e.g. 1.0e+9, or as digits)"


def per_joint(name: str, default: Iterable[float], unit: str, desc: str, lo: float | None = 0.0,
              hi: float | None = None) -> ParamSpec:
    """A per-joint float array of length 7, each element in [lo, hi]."""
    return ParamSpec(name, "float[]", [float(x) for x in default], unit, desc, lo, hi, N_JOINTS)



def defaults(specs: Iterable[ParamSpec]) -> dict[str, object]:
    """Defaults of ``specs`` as ``name -> value``."""
    return {p.name: (list(p.default) if isinstance(p.default, list) else p.default) for p in specs}


def flatten(tree: Mapping[str, object], prefix: str = "") -> dict[str, object]:
    """Flatten nested dicts to dotted names, as ROS does for parameter files."""
    out: dict[str, object] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, name + "."))
        else:
            out[name] = value
    return out


def read_yaml(path: Path, error: type[BaxterDacError] = ConfigError, label: str = "") -> object:
    """The YAML document in ``path``; an unreadable, non-UTF-8 or invalid file raises ``error("{label}{path}: …")``."""
    try:
        return yaml.safe_load(path.read_text())
    except OSError as exc:
        raise error(f"{label}{path}: {exc.strerror}") from exc
    except UnicodeDecodeError as exc:
        raise error(f"{label}{path}: not a text (UTF-8) file") from exc
    except yaml.YAMLError as exc:
        raise error(f"{label}{path}: invalid YAML ({exc})") from exc


def read_param_file(path: str | Path, node: str = "/**") -> dict[str, object]:
    """Read a ROS 2 parameter YAML file: the ``ros__parameters`` of ``/**`` then of ``node``.

    Raises:
        ConfigError: unreadable file, invalid YAML, or not a ROS parameter file.

    """
    path = Path(path)
    data = read_yaml(path)
    if not isinstance(data, Mapping):
        raise ConfigError(f"{path}: expected a ROS parameter file ('/**: ros__parameters: ...')")
    out: dict[str, object] = {}
    for key in ("/**", node):
        section = data.get(key)
        if section is None:
            continue
        if not isinstance(section, Mapping) or "ros__parameters" not in section:
            raise ConfigError(f"{path}: section {key!r} has no 'ros__parameters'")
        params = section["ros__parameters"]
        if not isinstance(params, Mapping):
            raise ConfigError(f"{path}: {key}.ros__parameters: expected a mapping")
        out.update(flatten(params))
    if not out and data:
        raise ConfigError(f"{path}: no '/**' section with ros__parameters found")
    return out


def resolve(values: Mapping[str, object], specs: Mapping[str, ParamSpec], strict: bool = True) -> dict[str, object]:
    """Defaults overlaid with ``values``, each checked; unknown names raise ConfigError if ``strict``."""
    out = defaults(specs.values())
    for name, value in values.items():
        spec = specs.get(name)
        if spec is None:
            if strict:
                raise ConfigError(f"{name}: unknown parameter")
            continue
        out[name] = spec.check(value)
    return out
