"""Declare :class:`~baxter_model.paramspec.ParamSpec` tables on an rclpy node."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from baxter_model.errors import ConfigError
from baxter_model.paramspec import ParamSpec, read_param_file
from baxter_model.paths import find_config

_ROS_TYPES = {
    "bool": Parameter.Type.BOOL,
    "int": Parameter.Type.INTEGER,
    "float": Parameter.Type.DOUBLE,
    "str": Parameter.Type.STRING,
    "float[]": Parameter.Type.DOUBLE_ARRAY,
    "str[]": Parameter.Type.STRING_ARRAY,
}


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """ROS descriptor of ``spec``: type, description with unit and length, range, read-only."""
    text = spec.description + (f" [{spec.unit}]" if spec.unit else "")
    if spec.length:
        text += f" ({spec.length} values, one per joint)" if spec.length == 7 else f" ({spec.length} values)"
    if spec.choices:
        text += f" (one of {', '.join(spec.choices)})"
    d = ParameterDescriptor(
        name=spec.name, type=_ROS_TYPES[spec.type].value, description=text, read_only=spec.read_only
    )
    if spec.type in ("float", "float[]") and spec.min is not None and spec.max is not None:
        d.floating_point_range = [FloatingPointRange(from_value=float(spec.min), to_value=float(spec.max), step=0.0)]
    if spec.type == "int" and spec.min is not None and spec.max is not None:
        d.integer_range = [IntegerRange(from_value=int(spec.min), to_value=int(spec.max), step=1)]
    return d


def declare(node: Node, specs: Iterable[ParamSpec]) -> dict[str, object]:
    """Declare every spec on ``node`` and return the checked values (overrides from --params-file applied).

    Raises:
        ConfigError: if an override has a wrong value (named).

    """
    from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException

    specs = list(specs)
    out = {}
    overrides = getattr(node, "_parameter_overrides", {})
    for spec in specs:
        default = spec.default
        if spec.type == "float[]":
            default = [float(x) for x in default]
        given = overrides.get(spec.name)
        if given is not None:
            # Check (and widen ints to floats) before rclpy sees it: its errors are tracebacks, ours name the value.
            overrides[spec.name] = Parameter(spec.name, value=spec.check(_value(given)))
        try:
            param = node.declare_parameter(spec.name, default, descriptor(spec))
        except (InvalidParameterTypeException, InvalidParameterValueException) as exc:
            raise ConfigError(f"{spec.name}: {exc}") from exc
        out[spec.name] = spec.check(_value(param))
    return out


def layer_gains_file(node: Node) -> str | None:
    """Layer the ``gains_file`` a ``--params-file`` names underneath it, as :meth:`Scenario.load` does.

    A scenario file passed to a node with ``--params-file`` carries ``gains_file: dac_tuned_100hz.yaml``;
    without this the node ignored it and ran Table 2. Each value of the gains file becomes an override
    unless the command line or a params file set that parameter itself. Call before :func:`declare`.

    Returns:
        The gains file's path, or None when no ``gains_file`` override was given (or it is "").

    Raises:
        ConfigError: the name is not a string, or no such file (as given, in the working directory or config/).

    """
    overrides = getattr(node, "_parameter_overrides", {})
    given = overrides.get("gains_file")
    if given is None or given.value in ("", None):
        return None
    name = given.value
    if not isinstance(name, str):
        raise ConfigError(f"gains_file: expected a file name, got {name!r}")
    path = find_config(name)
    if not path.is_file():
        raise ConfigError(f"gains_file: {name!r} not found (as given, in {Path.cwd()} or config/); "
                          "give an absolute path")
    for key, value in read_param_file(path).items():
        if key not in overrides:
            overrides[key] = Parameter(key, value=value)
    return str(path.resolve())


def _value(param: Parameter) -> object:
    v = param.value
    if isinstance(v, list | tuple) or hasattr(v, "tolist"):
        return list(v.tolist() if hasattr(v, "tolist") else v)
    return v


def on_set(
    specs: Iterable[ParamSpec], apply: Callable[[dict[str, object]], None],
    fixed: Iterable[ParamSpec] = (), frozen: Iterable[str] = ("use_sim_time",),
) -> Callable[[list[Parameter]], SetParametersResult]:
    """A set-parameters callback: check every value with its spec, then ``apply({name: value})``.

    ``specs`` may change at run time; a parameter of ``fixed`` is refused with the reason (it is
    only read at start, so accepting it would change nothing). ``apply`` may raise ConfigError to
    refuse the change (e.g. an unsafe combination); the reason goes back to ``ros2 param set``.
    """
    table = {s.name: s for s in specs}
    frozen = ({s.name for s in fixed} | set(frozen)) - set(table)  # use_sim_time: the loop's clock

    def callback(params: list[Parameter]) -> SetParametersResult:
        changes = {}
        try:
            for p in params:
                if p.name in frozen:
                    raise ConfigError(f"{p.name}: cannot be changed at run time (restart the node)")
                spec = table.get(p.name)
                if spec is None:
                    continue
                changes[p.name] = spec.check(_value(p))
            if changes:
                apply(changes)
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    return callback
