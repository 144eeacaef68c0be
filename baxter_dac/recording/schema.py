r"""Schema text, type hashes and QoS profiles in the form rosbag2 (Jazzy) stores them in MCAP.

Hand-written here (rosbag2 is not on PyPI, and no library gives these bytes):

* :func:`message_definition`: the schema text of rosbag2_cpp's ``LocalMessageDefinitionSource``
  (``ros2msg``): the type's ``.msg`` file verbatim, then for every dependency, depth first, each
  once, in sorted order per file: ``"\n" + "=" * 80 + "\nMSG: <pkg>/<Type>\n"`` and its text.
  rosbags' ``generate_msgdef`` writes normalized text instead of the files, so its bytes differ.

From the libraries: QoS profiles are rosbags' ``Qos`` tuples, parsed with ``rosbags.rosbag2.metadata
.parse_qos`` (strings of metadata v9 or integers of v8) and dumped with ``dump_qos_v9`` (policies as
``rmw_qos_*_policy_to_str`` names, durations ``{sec, nsec}``), the mapping rosbag2 Jazzy's
``rosbag2_storage/src/qos.cpp`` encodes. The RIHS01 hash is the one rosidl generated (``<Type>.json``).
Nothing here imports rclpy at import time.
"""

from __future__ import annotations

import json
import os
import re
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import yaml
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2.errors import ReaderError
from rosbags.rosbag2.metadata import dump_qos_v9, parse_qos

from baxter_model.errors import RecordingError

SEPARATOR = "=" * 80
# rosbag2_cpp's PRIMITIVE_TYPES and field-type pattern (local_message_definition_source.cpp).
_PRIMITIVES = frozenset(
    "bool byte char float32 float64 int8 uint8 int16 uint16 int32 uint32 int64 uint64 string".split())
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+", re.ASCII)
_NAME = re.compile(r"([a-zA-Z][a-zA-Z0-9_]*)/(?:([a-zA-Z][a-zA-Z0-9_]*)/)?([a-zA-Z][a-zA-Z0-9_]*)")
INFINITE = QosTime(9223372036, 854775807)  # RMW_DURATION_INFINITE as {sec, nsec}
# Foxy-era "infinite" durations that rosbag2 reads as RMW_DURATION_INFINITE (qos.cpp).
_FOXY_INFINITE = {QosTime(0x7FFFFFFF, 0xFFFFFFFF), QosTime(0x7FFFFFFF, 0x7FFFFFFF), INFINITE}


def split_type_name(type_name: object) -> tuple[str, str, str]:
    """``pkg/msg/Type`` or ``pkg/Type`` -> ``(pkg, namespace, Type)``; RecordingError otherwise."""
    match = _NAME.fullmatch(type_name) if isinstance(type_name, str) else None
    if match is None:
        raise RecordingError(f"type_name: expected 'pkg/msg/Type' or 'pkg/Type', got {type_name!r}")
    return match.group(1), match.group(2) or "msg", match.group(3)


def find_interface_file(type_name: str, extension: str = ".msg") -> Path:
    """The installed ``share/<pkg>/<ns>/<Type><extension>``: ament index first (as rosbag2), then the venv."""
    package, namespace, name = split_type_name(type_name)
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    for prefix in [*prefixes, sys.prefix, sys.base_prefix]:
        candidate = Path(prefix) / "share" / package / namespace / f"{name}{extension}"
        if candidate.is_file():
            return candidate
    raise RecordingError(
        f"type_name: no {namespace}/{name}{extension} of package '{package}' under AMENT_PREFIX_PATH or "
        f"{sys.prefix}/share; is the interface package built?"
    )


def message_definition(type_name: str) -> str:
    """The ``ros2msg`` schema text rosbag2 writes for ``type_name`` (see the module docstring)."""
    seen: set[str] = set()

    def text_of(name: str, depth: int) -> str:
        if depth > 50:  # ROSBAG2_CPP_LOCAL_MESSAGE_DEFINITION_SOURCE_MAX_RECURSION_DEPTH
            raise RecordingError(f"type_name: reached max recursion depth resolving definition of {type_name}")
        package = split_type_name(name)[0]
        text = find_interface_file(name).read_bytes().decode("utf-8", errors="surrogateescape")
        deps = {t if "/" in t else f"{package}/{t}" for t in _FIELD_TYPE.findall(text) if t not in _PRIMITIVES}
        for dep in sorted(deps - seen):
            if dep not in seen:
                seen.add(dep)
                text += f"\n{SEPARATOR}\nMSG: {dep}\n" + text_of(dep, depth + 1)
        return text

    return text_of(type_name, 1)


def type_description_hash(type_name: str) -> str:
    """The RIHS01 hash rosidl generated next to the ``.msg`` (``<Type>.json``), ``""`` if none is installed."""
    package, namespace, name = split_type_name(type_name)
    try:
        data = json.loads(find_interface_file(type_name, ".json").read_text(encoding="utf-8"))
        hashes = {e["type_name"]: e["hash_string"] for e in data["type_hashes"]}
    except (RecordingError, OSError, ValueError, KeyError, TypeError):
        return ""
    return str(hashes.get(f"{package}/{namespace}/{name}", ""))


def qos_from_rclpy(profile: Any) -> Qos:
    """The rosbags ``Qos`` of an rclpy ``QoSProfile`` or ``TopicEndpointInfo`` (rmw enum values are the same)."""
    p = getattr(profile, "qos_profile", profile)

    def time(duration: Any) -> QosTime:
        return QosTime(*divmod(int(duration.nanoseconds), 1_000_000_000))

    try:
        return Qos(QosHistory(int(p.history)), int(p.depth), QosReliability(int(p.reliability)),
                   QosDurability(int(p.durability)), time(p.deadline), time(p.lifespan),
                   QosLiveliness(int(p.liveliness)), time(p.liveliness_lease_duration),
                   bool(p.avoid_ros_namespace_conventions))
    except (AttributeError, TypeError, ValueError) as err:
        raise RecordingError(f"qos profile: expected an rclpy QoSProfile or TopicEndpointInfo, got {profile!r}"
                             ) from err


def qos_dicts(profiles: Iterable[Qos]) -> list[dict[str, Any]]:
    """The profiles as rosbag2 Jazzy's metadata (version 9) sequence of QoS mappings."""
    return list(dump_qos_v9(list(profiles)))


def offered_qos_profiles_yaml(profiles: Iterable[Any]) -> str:
    """Channel metadata ``offered_qos_profiles``: the YAML text of :func:`qos_dicts` (``[]`` for none).

    ``profiles`` are rosbags ``Qos`` tuples, rclpy ``QoSProfile`` or ``TopicEndpointInfo`` objects.
    """
    items = [p if isinstance(p, Qos) else qos_from_rclpy(p) for p in profiles]
    return yaml.safe_dump(qos_dicts(items), sort_keys=False, default_flow_style=False).rstrip("\n")


def parse_offered_qos_profiles(text: str) -> list[Qos]:
    """Parse ``offered_qos_profiles`` (v9 strings or v8 integers); RecordingError if it is not of that shape."""
    if not isinstance(text, str):
        raise RecordingError(f"offered_qos_profiles: expected str, got {type(text).__name__}")
    try:
        return parse_qos(text)
    except (ReaderError, KeyError, TypeError, AttributeError) as err:
        raise RecordingError(f"offered_qos_profiles: expected a YAML sequence of QoS mappings: {err}") from err


def replay_qos_profile(profiles: Sequence[Qos]) -> Any:
    """The rclpy QoS to replay a topic with, like rosbag2's ``adapt_offer_to_recorded_offers``.

    Offers that agree on reliability, durability, deadline, liveliness and lease give the first one
    with ``KEEP_LAST(10)``; otherwise (or none) rclpy's ``QoSProfile(depth=10)``.
    """
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

    def key(p: Qos) -> tuple:
        return p.reliability, p.durability, p.deadline, p.liveliness, p.liveliness_lease_duration

    if not profiles or any(key(p) != key(profiles[0]) for p in profiles[1:]):
        return QoSProfile(depth=10)
    first = profiles[0]

    def duration(t: QosTime) -> Duration:
        t = INFINITE if t in _FOXY_INFINITE else t
        return Duration(nanoseconds=min(t.sec * 1_000_000_000 + t.nsec, 2**63 - 1))

    return QoSProfile(depth=10, reliability=ReliabilityPolicy(first.reliability.value),
                      durability=DurabilityPolicy(first.durability.value), deadline=duration(first.deadline),
                      liveliness=LivelinessPolicy(first.liveliness.value),
                      liveliness_lease_duration=duration(first.liveliness_lease_duration))
