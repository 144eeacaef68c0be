"""Write and read run recordings as MCAP files in rosbag2's (Jazzy) MCAP layout, without rosbag2.

What :class:`McapRunWriter` writes (as ``rosbag2_storage_mcap`` does, checked against rosbag2 Jazzy's
``mcap_storage.cpp``, ``rosbag2_storage/yaml.hpp`` and ``qos.cpp``):

* Header profile ``ros2``; one Schema per type (``ros2msg``, :func:`schema.message_definition`); one
  Channel per topic (``cdr``; metadata ``offered_qos_profiles`` as YAML text and ``topic_type_hash``).
* Messages: the CDR bytes as received; ``log_time`` = receive time, ``publish_time`` = the sender's
  source timestamp (both from the middleware, see the recorder), as rosbag2 records them.
* A Metadata record ``rosbag2`` / ``serialized_metadata`` (BagMetadata YAML, version 9, every topic's
  ``offered_qos_profiles`` a nested sequence of QoS mappings), written at open (so that a crashed file
  has one, as rosbag2's ``SequentialWriter::open`` does) and again at close, with the counts.
* zstd chunks (1 MiB) with CRCs, message indexes and a full summary: mcap's ``Writer``.

Hand-written here because the libraries lack it: write-through to the kernel (a SIGKILL loses at most
the open chunk), a time-based chunk flush, a truncation-tolerant scan (mcap's ``StreamReader`` and
``breakup_chunk`` over a stream whose short reads end the scan cleanly) and :func:`recover`. Messages
are decoded by ``mcap_ros2`` from the stored schema text.
"""

from __future__ import annotations

import errno
import os
import stat
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import IO, Any, NamedTuple

import yaml
from mcap.exceptions import EndOfFile, McapError
from mcap.reader import make_reader
from mcap.records import Attachment, Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import CompressionType, IndexType, Writer

from baxter_dac.recording import schema as _schema
from baxter_model.errors import RecordingError

DEFAULT_CHUNK_SIZE = 1024 * 1024
DEFAULT_MIN_FREE_BYTES = 32 * 1024 * 1024  # free space required at open
SCENARIO_METADATA_NAME = "baxter_dac.scenario"
PARAMETERS_METADATA_NAME = "baxter_dac.parameters"
ROSBAG2_METADATA_NAME = "rosbag2"  # reserved: written by the writer itself
ROSBAG2_METADATA_VERSION = 9  # rosbag2 Jazzy
_COMPRESSION = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
_MAGIC = b"\x89MCAP0\r\n"


def _version(dist: str) -> str:
    try:
        return version(dist)
    except PackageNotFoundError:
        return "unknown"


LIBRARY = f"baxter_dac/{_version('baxter_dac')}; mcap-python/{_version('mcap')}"


class RunMessage(NamedTuple):
    """One recorded message as raw bytes."""

    topic: str
    type_name: str
    data: bytes
    log_time_ns: int
    publish_time_ns: int


class DecodedRunMessage(NamedTuple):
    """One recorded message, deserialized (mcap_ros2 dynamic types)."""

    topic: str
    type_name: str
    message: Any
    log_time_ns: int
    publish_time_ns: int


@dataclass
class RecoveryReport:
    """What :func:`recover` found and copied."""

    source_complete: bool
    messages: int
    topics: dict[str, int] = field(default_factory=dict)
    metadata_records: int = 0
    attachments: int = 0
    stop_reason: str = ""


def _uint(name: str, value: object, bits: int = 64) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2**bits:
        raise RecordingError(f"{name}: expected an int in [0, 2**{bits}), got {value!r}")
    return value


def _str_map(name: str, data: object) -> dict[str, str]:
    if not isinstance(data, Mapping) or not all(isinstance(k, str) and isinstance(v, str) for k, v in data.items()):
        raise RecordingError(f"{name}: expected a mapping of str to str, got {data!r:.200}")
    return dict(data)


# --------------------------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------------------------


class _UnbufferedFile:
    """Write stream for mcap's Writer: every write goes to the kernel at once (crash safety)."""

    def __init__(self, fd: int, path: Path) -> None:
        self.fd, self._path, self._position = fd, path, 0

    def write(self, data: bytes | bytearray | memoryview) -> int:
        view = memoryview(data)
        while view:
            try:
                written = os.write(self.fd, view)
            except OSError as err:
                reason = "disk full (ENOSPC)" if err.errno == errno.ENOSPC else f"write failed: {err.strerror or err}"
                raise RecordingError(f"{self._path}: {reason} after {self._position} bytes; the file is "
                                     "truncated, read it with read_run() or repair it with recover()") from err
            self._position += written
            view = view[written:]
        return len(data)

    def tell(self) -> int:
        return self._position

    def flush(self) -> None:
        """Nothing is buffered here."""

    def fsync(self) -> None:
        try:
            os.fsync(self.fd)
        except OSError as err:
            if err.errno not in (errno.EINVAL, errno.EROFS):  # character devices, pipes
                raise RecordingError(f"{self._path}: fsync failed: {err.strerror or err}") from err

    def close(self) -> None:
        if self.fd >= 0:
            fd, self.fd = self.fd, -1
            os.close(fd)


@dataclass
class _Topic:
    channel_id: int
    type_name: str
    message_encoding: str
    qos: list  # rosbags Qos of the offered profiles
    type_hash: str
    count: int = 0


def _open_for_writing(path: Path, overwrite: bool, min_free_bytes: int) -> tuple[_UnbufferedFile, bool]:
    if path.is_dir():
        raise RecordingError(f"path: {path} is a directory, expected a file path like {path / 'run.mcap'}")
    if not path.parent.is_dir():
        raise RecordingError(f"path: directory {path.parent} does not exist")
    if path.exists() and not overwrite:
        raise RecordingError(f"path: {path} already exists (pass overwrite=True to replace it)")
    flags = os.O_WRONLY | os.O_CREAT | os.O_CLOEXEC | (os.O_TRUNC if overwrite else os.O_EXCL)
    try:
        fd = os.open(path, flags, 0o644)
    except OSError as err:
        raise RecordingError(f"path: cannot open {path} for writing: {err.strerror or err}") from err
    regular = stat.S_ISREG(os.fstat(fd).st_mode)
    try:
        vfs = os.fstatvfs(fd)
        free = vfs.f_bavail * vfs.f_frsize
    except OSError:
        free = None  # not every file system reports free space; the first write will tell
    if free is not None and free < min_free_bytes:
        os.close(fd)
        if regular:
            path.unlink(missing_ok=True)
        raise RecordingError(f"path: only {free / 2**20:.1f} MiB free on the file system of {path}, "
                             f"need at least min_free_bytes={min_free_bytes / 2**20:.1f} MiB")
    return _UnbufferedFile(fd, path), regular


class McapRunWriter:
    """Record raw CDR messages of a run into one MCAP file laid out like rosbag2's.

    Thread-safe. Every failure is a :class:`RecordingError`; after a write error (e.g. disk full) the
    writer refuses further writes and :meth:`close` only releases the file, readable up to its last chunk.

    Args:
        path: Target ``.mcap`` file; its directory must exist.
        chunk_size: Uncompressed bytes per chunk.
        compression: ``"zstd"``, ``"lz4"`` or ``"none"``.
        min_free_bytes: Free space the file system must have at open.
        overwrite: Replace an existing file (otherwise an existing path is an error).
        flush_interval_s: Close the open chunk on the first write this many seconds after the last
            one, bounding what a crash loses at low rates; ``None``: on size only.
        ros_distro: For the ``rosbag2`` record; default ``$ROS_DISTRO`` or ``jazzy``.

    """

    def __init__(self, path: str | os.PathLike[str], *, chunk_size: int = DEFAULT_CHUNK_SIZE,
                 compression: str = "zstd", min_free_bytes: int = DEFAULT_MIN_FREE_BYTES, overwrite: bool = False,
                 flush_interval_s: float | None = 1.0, ros_distro: str | None = None) -> None:
        """Open ``path`` and write the header and the first ``rosbag2`` record; fail here, not later."""
        if _uint("chunk_size", chunk_size) == 0:
            raise RecordingError("chunk_size: expected a positive int, got 0")
        if compression not in _COMPRESSION:
            raise RecordingError(f"compression: expected one of {sorted(_COMPRESSION)}, got {compression!r}")
        _uint("min_free_bytes", min_free_bytes)
        if flush_interval_s is not None and (isinstance(flush_interval_s, bool) or not isinstance(
                flush_interval_s, int | float) or not flush_interval_s > 0):
            raise RecordingError(f"flush_interval_s: expected a positive number or None, got {flush_interval_s!r}")
        self._path = Path(os.fspath(path))
        self._ros_distro = ros_distro or os.environ.get("ROS_DISTRO", "jazzy")
        self._flush_interval_s = flush_interval_s
        self._lock = threading.RLock()
        self._topics: dict[str, _Topic] = {}
        self._schema_ids: dict[str, int] = {}
        self._total = self._durable = 0
        self._start_ns: int | None = None
        self._end_ns = 0
        self._closed = False
        self._failure: RecordingError | None = None
        self._stream, regular = _open_for_writing(self._path, overwrite, min_free_bytes)
        self._last_chunk_time = time.monotonic()
        self._writer = Writer(self._stream, chunk_size=chunk_size, compression=_COMPRESSION[compression],  # type: ignore[arg-type]
                              index_types=IndexType.ALL, repeat_channels=True, repeat_schemas=True,
                              use_chunking=True, use_statistics=True, use_summary_offsets=True, enable_crcs=True)
        try:
            self._guarded(lambda: self._writer.start(profile="ros2", library=LIBRARY), chunk_event=False)
            self._write_rosbag2_record()
        except RecordingError:
            self._stream.close()
            if regular:
                self._path.unlink(missing_ok=True)
            self._closed = True
            raise

    @property
    def path(self) -> Path:
        """Path of the file being written."""
        return self._path

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return self._closed

    @property
    def message_counts(self) -> dict[str, int]:
        """Messages written so far, per topic (topics without messages included)."""
        with self._lock:
            return {topic: info.count for topic, info in self._topics.items()}

    @property
    def message_count(self) -> int:
        """Messages written so far, all topics."""
        return self._total

    @property
    def durable_message_count(self) -> int:
        """Messages already handed to the kernel in complete chunks (survive a process kill)."""
        return self._durable

    def _check_usable(self) -> None:
        if self._closed:
            raise RecordingError(f"{self._path}: writer is closed")
        if self._failure is not None:
            raise RecordingError(f"{self._path}: writer failed earlier: {self._failure}")

    def _guarded(self, action: Callable[[], Any], *, chunk_event: bool = True) -> Any:
        """Run a writer call; a failure poisons the writer. Output during a chunk event is a finished chunk."""
        before = self._stream.tell()
        try:
            result = action()
        except RecordingError as err:
            self._failure = err
            raise
        except (OSError, McapError, ValueError) as err:
            self._failure = RecordingError(f"{self._path}: MCAP write failed: {err}")
            raise self._failure from err
        if chunk_event and self._stream.tell() != before:
            self._durable = self._total
            self._last_chunk_time = time.monotonic()
        return result

    def add_topic(self, topic: str, type_name: str, qos_yaml: str = "", *, type_hash: object | None = None) -> int:
        """Register a topic (Channel) and, once per type, its Schema; return the channel id.

        Args:
            topic: Fully qualified topic name, e.g. ``/robot/joint_states``.
            type_name: ``pkg/msg/Type``.
            qos_yaml: ``offered_qos_profiles`` (:func:`schema.offered_qos_profiles_yaml`).
            type_hash: RIHS01 hash (str or rclpy's ``TypeHash``); default: the installed ``<Type>.json``'s.

        Raises:
            RecordingError: Bad arguments, the topic exists with another type, the definition is not
                installed, or the writer is closed/failed.

        """
        if not isinstance(topic, str) or not topic:
            raise RecordingError(f"topic: expected a non-empty str, got {topic!r}")
        _schema.split_type_name(type_name)
        _schema.parse_offered_qos_profiles(qos_yaml)  # refuse what replay could not parse
        hash_text = _schema.type_description_hash(type_name) if type_hash is None else str(type_hash)
        if hash_text and not (hash_text.startswith("RIHS01_") and len(hash_text) == 71):
            raise RecordingError(f"type_hash: expected '' or 'RIHS01_<64 hex>', got {hash_text!r}")
        with self._lock:
            self._check_usable()
            existing = self._topics.get(topic)
            if existing is not None:
                if existing.type_name != type_name:
                    raise RecordingError(f"topic: {topic} already registered with type {existing.type_name}, "
                                         f"got {type_name}")
                return existing.channel_id
            text = None if type_name in self._schema_ids else _schema.message_definition(type_name)
            schema = ("ros2msg", text.encode("utf-8", errors="surrogateescape")) if text is not None else None
            metadata = {"offered_qos_profiles": qos_yaml, "topic_type_hash": hash_text}
            return self._register(topic, type_name, schema, "cdr", metadata)

    def _register(self, topic: str, type_name: str, schema: tuple[str, bytes] | None, message_encoding: str,
                  metadata: dict[str, str]) -> int:
        """Schema (if new; ``schema`` None: known or schemaless) and channel; the caller holds the lock."""
        schema_id = self._schema_ids.get(type_name, 0)
        if schema is not None and type_name not in self._schema_ids:
            schema_id = self._guarded(lambda: self._writer.register_schema(type_name, *schema))
            self._schema_ids[type_name] = schema_id
        channel_id = self._guarded(lambda: self._writer.register_channel(topic, message_encoding, schema_id,
                                                                         dict(metadata)))
        try:
            qos = _schema.parse_offered_qos_profiles(metadata.get("offered_qos_profiles", ""))
        except RecordingError:
            qos = []  # a foreign file's unparsable profiles (recover): the rosbag2 record lists none
        self._topics[topic] = _Topic(channel_id, type_name, message_encoding, qos,
                                     metadata.get("topic_type_hash", ""))
        return channel_id

    def write(self, topic: str, data: bytes | bytearray | memoryview, log_time_ns: int,
              publish_time_ns: int | None = None, *, sequence: int = 0) -> None:
        """Append one serialized message.

        Args:
            topic: A topic registered with :meth:`add_topic`.
            data: The CDR bytes as received (``raw=True`` subscription).
            log_time_ns: [ns] receive time.
            publish_time_ns: [ns] the sender's source timestamp; default ``log_time_ns``.
            sequence: Publisher sequence number (uint32), 0 if unknown.

        Raises:
            RecordingError: Unknown topic, bad data/time, writer closed/failed, or the write fails.

        """
        if not isinstance(data, bytes | bytearray | memoryview):
            raise RecordingError(f"data: expected bytes, got {type(data).__name__}")
        log_time = _uint("log_time_ns", log_time_ns)
        publish_time = log_time if publish_time_ns is None else _uint("publish_time_ns", publish_time_ns)
        with self._lock:
            self._check_usable()
            info = self._topics.get(topic)
            if info is None:
                raise RecordingError(f"topic: {topic!r} is not registered; call add_topic() first")
            self._append(info, bytes(data), log_time, publish_time, _uint("sequence", sequence, 32))

    def _append(self, info: _Topic, data: bytes, log_time: int, publish_time: int, sequence: int) -> None:
        self._total += 1
        info.count += 1
        self._start_ns = log_time if self._start_ns is None else min(self._start_ns, log_time)
        self._end_ns = max(self._end_ns, log_time)
        self._guarded(lambda: self._writer.add_message(channel_id=info.channel_id, log_time=log_time, data=data,
                                                       publish_time=publish_time, sequence=sequence))
        if (self._flush_interval_s is not None and self._durable != self._total
                and time.monotonic() - self._last_chunk_time >= self._flush_interval_s):
            self._guarded(self._writer.flush)

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """Write an MCAP Metadata record (``name`` other than ``rosbag2``; string keys and values)."""
        if not isinstance(name, str) or not name or name == ROSBAG2_METADATA_NAME:
            raise RecordingError(f"name: expected a non-empty str other than {ROSBAG2_METADATA_NAME!r}, got {name!r}")
        record = _str_map("data", data)
        with self._lock:
            self._check_usable()
            self._guarded(lambda: self._writer.add_metadata(name, record), chunk_event=False)

    def add_attachment(self, name: str, data: bytes | bytearray | memoryview,
                       media_type: str = "application/octet-stream", *, log_time_ns: int | None = None,
                       create_time_ns: int | None = None) -> None:
        """Write an MCAP Attachment record (e.g. the parameter file of the run); times default to now."""
        if not isinstance(name, str) or not name or not isinstance(media_type, str):
            raise RecordingError(f"name, media_type: expected non-empty str, got {name!r}, {media_type!r}")
        if not isinstance(data, bytes | bytearray | memoryview):
            raise RecordingError(f"data: expected bytes, got {type(data).__name__}")
        log_time = time.time_ns() if log_time_ns is None else _uint("log_time_ns", log_time_ns)
        create_time = log_time if create_time_ns is None else _uint("create_time_ns", create_time_ns)
        with self._lock:
            self._check_usable()
            self._guarded(lambda: self._writer.add_attachment(create_time, log_time, name, media_type, bytes(data)),
                          chunk_event=False)

    def flush(self, *, fsync: bool = False) -> None:
        """Close the open chunk so that everything written so far is in the file (``fsync``: on disk too)."""
        with self._lock:
            self._check_usable()
            self._guarded(self._writer.flush)
            if fsync:
                self._stream.fsync()

    def rosbag2_metadata(self) -> dict[str, Any]:
        """The BagMetadata rosbag2 Jazzy writes (``rosbag2_storage/yaml.hpp`` encode, version 9), as of now."""
        start = self._start_ns or 0
        duration = self._end_ns - start if self._start_ns is not None else 0
        with self._lock:
            topics = [{"topic_metadata": {"name": name, "type": t.type_name,
                                          "serialization_format": t.message_encoding,
                                          "offered_qos_profiles": _schema.qos_dicts(t.qos),
                                          "type_description_hash": t.type_hash},
                       "message_count": t.count} for name, t in self._topics.items()]
        return {
            "version": ROSBAG2_METADATA_VERSION, "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration}, "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": self._total, "topics_with_message_count": topics,
            "compression_format": "", "compression_mode": "", "relative_file_paths": [self._path.name],
            "files": [{"path": self._path.name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": self._total}],
            "custom_data": {}, "ros_distro": self._ros_distro,
        }

    def _write_rosbag2_record(self) -> None:
        text = yaml.safe_dump(self.rosbag2_metadata(), sort_keys=False, default_flow_style=False)
        self._guarded(lambda: self._writer.add_metadata(ROSBAG2_METADATA_NAME, {"serialized_metadata": text}),
                      chunk_event=False)

    def close(self) -> None:
        """Write the final ``rosbag2`` record, the summary and footer, fsync and close. Idempotent.

        Raises:
            RecordingError: Finishing failed (the file is then truncated; :func:`read_run` and
                :func:`recover` handle that). After an earlier failure only the descriptor is released.

        """
        with self._lock:
            if self._closed:
                return
            self._closed = True
            try:
                if self._failure is None:
                    self._write_rosbag2_record()
                    self._guarded(self._writer.finish)
                    self._durable = self._total
                    self._stream.fsync()
            finally:
                self._stream.close()

    def __enter__(self) -> McapRunWriter:
        """Return the writer."""
        return self

    def __exit__(self, *exc_info: object) -> None:
        """Close the writer."""
        self.close()


# --------------------------------------------------------------------------------------------
# Reading: one truncation-tolerant pass for complete and crashed files alike
# --------------------------------------------------------------------------------------------


class _StrictStream:
    """File wrapper whose short reads raise EndOfFile, so a truncated record is never half-parsed."""

    def __init__(self, raw: IO[bytes]) -> None:
        self._raw = raw

    def read(self, size: int = -1) -> bytes:
        data = self._raw.read(size)
        if size is not None and size >= 0 and len(data) != size:
            raise EndOfFile()
        return data


def _open_run(path: str | os.PathLike[str]) -> IO[bytes]:
    source = Path(os.fspath(path))
    if not source.is_file():
        raise RecordingError(f"path: {source} does not exist or is not a file")
    try:
        stream = open(source, "rb")  # noqa: SIM115 - closed by the callers
    except OSError as err:
        raise RecordingError(f"path: cannot open {source}: {err.strerror or err}") from err
    if stream.read(len(_MAGIC)) != _MAGIC:
        stream.close()
        raise RecordingError(f"path: {source} is not an MCAP file (bad magic)")
    return stream


class _Scan:
    """Records of the data section in file order, chunks broken up and CRC-checked (``breakup_chunk``).

    Stops cleanly at the first truncated or corrupt record or chunk: ``complete`` tells whether the
    footer was reached, ``stop_reason`` why not.
    """

    def __init__(self, path: str | os.PathLike[str], *, decode_chunks: bool = True) -> None:
        self._stream = _open_run(path)  # raises before iterating
        self._decode_chunks = decode_chunks
        self.complete, self.stop_reason, self.chunks = False, "", 0
        self.cut = False  # the scan stopped at the file's end inside a record (truncated, not corrupt)

    def __iter__(self) -> Iterator[Any]:
        with self._stream:
            self._stream.seek(0)
            records = StreamReader(_StrictStream(self._stream), emit_chunks=True, record_size_limit=None).records
            while True:
                try:
                    record = next(records)
                    inner = (breakup_chunk(record, validate_crc=True)
                             if isinstance(record, Chunk) and self._decode_chunks else None)
                except StopIteration:
                    return
                except Exception as err:  # noqa: BLE001 - parse, zstd/lz4 and CRC errors all mean "cut here"
                    self.stop_reason = f"truncated or corrupt after {self.chunks} chunks: {type(err).__name__}: {err}"
                    self.cut = isinstance(err, EndOfFile)
                    return
                if isinstance(record, Chunk):
                    self.chunks += 1
                    yield from inner or ()
                elif isinstance(record, Footer):
                    self.complete = True
                    return
                elif not isinstance(record, DataEnd):
                    yield record


def _topic_filter(topics: Iterable[str] | str | None) -> set[str] | None:
    if topics is None:
        return None
    selected = {topics} if isinstance(topics, str) else set(topics)
    if not all(isinstance(t, str) for t in selected):
        raise RecordingError(f"topics: expected str topic names, got {sorted(map(repr, selected))}")
    return selected


def _messages(path: str | os.PathLike[str], topics: Iterable[str] | str | None
              ) -> Iterator[tuple[Schema | None, Channel, Message]]:
    selected = _topic_filter(topics)
    scan = _Scan(path)

    def generate() -> Iterator[tuple[Schema | None, Channel, Message]]:
        schemas: dict[int, Schema] = {}
        channels: dict[int, Channel] = {}
        for record in scan:
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
            elif isinstance(record, Message):
                channel = channels.get(record.channel_id)
                if channel is not None and (selected is None or channel.topic in selected):
                    yield schemas.get(channel.schema_id), channel, record

    return generate()


def read_run(path: str | os.PathLike[str], topics: Iterable[str] | str | None = None) -> Iterator[RunMessage]:
    """Raw messages in file order; a truncated file ends cleanly after its last complete chunk.

    Raises:
        RecordingError: The path is missing or not MCAP (raised here, before iterating).

    """
    return (RunMessage(c.topic, s.name if s else "", m.data, m.log_time, m.publish_time)
            for s, c, m in _messages(path, topics))


def read_messages_decoded(path: str | os.PathLike[str], topics: Iterable[str] | str | None = None, *,
                          skipped: dict[str, int] | None = None) -> Iterator[DecodedRunMessage]:
    """Messages decoded by ``mcap_ros2`` from the stored schema text (no installed interfaces needed).

    Args:
        path: The ``.mcap`` file (complete or truncated).
        topics: Only these topics (default all).
        skipped: If given, a message that cannot be decoded is counted here per topic and skipped;
            otherwise it raises RecordingError naming topic and log time.

    """
    from mcap_ros2.decoder import DecoderFactory

    records = _messages(path, topics)
    factory = DecoderFactory()

    def generate() -> Iterator[DecodedRunMessage]:
        for schema, channel, message in records:
            type_name = schema.name if schema is not None else ""
            try:
                decoder = factory.decoder_for(channel.message_encoding, schema)
                if decoder is None:
                    raise RecordingError(f"no decoder for {channel.message_encoding!r} / {type_name!r}")
                decoded = decoder(message.data)
            except Exception as err:  # noqa: BLE001 - decoders raise anything on malformed bytes
                if skipped is None:
                    raise RecordingError(f"{channel.topic} @ {message.log_time}: cannot decode {type_name}: "
                                         f"{type(err).__name__}: {err}") from err
                skipped[channel.topic] = skipped.get(channel.topic, 0) + 1
                continue
            yield DecodedRunMessage(channel.topic, type_name, decoded, message.log_time, message.publish_time)

    return generate()


def read_metadata(path: str | os.PathLike[str]) -> dict[str, dict[str, str]]:
    """All Metadata records, ``name -> {key: value}`` (a repeated name keeps the last, e.g. ``rosbag2``)."""
    return {r.name: dict(r.metadata) for r in _Scan(path, decode_chunks=False) if isinstance(r, Metadata)}


def read_attachments(path: str | os.PathLike[str]) -> dict[str, tuple[str, bytes]]:
    """All Attachment records, ``name -> (media_type, data)``."""
    return {r.name: (r.media_type, bytes(r.data)) for r in _Scan(path, decode_chunks=False)
            if isinstance(r, Attachment)}


def run_is_complete(path: str | os.PathLike[str]) -> bool:
    """Whether the file was closed properly (footer and closing magic); ``False`` after a crash."""
    scan = _Scan(path, decode_chunks=False)
    for _ in scan:
        pass
    return _closed(scan, path)


def _closed(scan: _Scan, path: str | os.PathLike[str]) -> bool:
    """Whether a finished scan reached the footer and the file ends with the closing magic."""
    with open(path, "rb") as stream:
        stream.seek(max(0, os.path.getsize(path) - len(_MAGIC)))
        return scan.complete and stream.read() == _MAGIC


def run_damage(path: str | os.PathLike[str]) -> str:
    """Why the file is not whole, '' when it is: cut short (a crash), or a record or chunk that fails its check.

    A corrupt chunk (a CRC or decompression error) ends the readable part as a cut does, but the file goes on
    after it: the text says so, since everything after it is left unread, unlike a crash's last moments. A
    file that ends with a readable footer and summary was closed: whatever stops its scan early is damage,
    and fewer messages than its summary counts (a record whose opcode was hit is skipped as unknown) too.
    """
    scan = _Scan(path)
    read = sum(isinstance(r, Message) for r in scan)
    counted = _summary_message_count(path)  # None: no readable summary (a crash, or damage at the end)
    if scan.stop_reason and (not scan.cut or counted is not None):
        return (f"damaged: the record after chunk {scan.chunks} fails its check ({scan.stop_reason.split(': ', 1)[1]}),"
                " and nothing after it is read")
    if not scan.complete and counted is not None:
        return f"damaged: its data section does not parse up to its end ({read} of the {counted} messages read)"
    if not _closed(scan, path):
        return "truncated (the recorder did not close it)"
    if counted is not None and read < counted:
        return (f"damaged: {read} of the {counted} messages its summary counts are readable (a record of its "
                "data section is not what it should be)")
    return ""


def _summary_message_count(path: str | os.PathLike[str]) -> int | None:
    """The message count of the file's summary (its Statistics record); None when it has none or is unreadable."""
    try:
        with open(path, "rb") as stream:
            summary = make_reader(stream).get_summary()
    except Exception:  # noqa: BLE001 - a damaged summary: nothing to compare with
        return None
    stats = None if summary is None else summary.statistics
    return None if stats is None else int(stats.message_count)


def topic_info(path: str | os.PathLike[str]) -> dict[str, dict[str, Any]]:
    """``topic -> {"type", "count", "qos" (rosbags Qos list), "qos_yaml", "type_hash", "message_encoding",
    "schema_encoding"}`` of what the file holds (a truncated one: its readable prefix)."""  # noqa: D205, D209
    schemas: dict[int, Schema] = {}
    info: dict[str, dict[str, Any]] = {}
    by_id: dict[int, dict[str, Any]] = {}
    for record in _Scan(path):
        if isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel) and record.id not in by_id:
            schema = schemas.get(record.schema_id)
            qos_yaml = record.metadata.get("offered_qos_profiles", "")
            try:
                qos = _schema.parse_offered_qos_profiles(qos_yaml)
            except RecordingError:
                qos = []
            by_id[record.id] = info.setdefault(record.topic, {
                "type": schema.name if schema else "", "count": 0, "qos": qos, "qos_yaml": qos_yaml,
                "type_hash": record.metadata.get("topic_type_hash", ""), "message_encoding": record.message_encoding,
                "schema_encoding": schema.encoding if schema else ""})
        elif isinstance(record, Message) and record.channel_id in by_id:
            by_id[record.channel_id]["count"] += 1
    return info


def recover(src: str | os.PathLike[str], dst: str | os.PathLike[str], *, compression: str = "zstd",
            chunk_size: int = DEFAULT_CHUNK_SIZE, overwrite: bool = False) -> RecoveryReport:
    """Rewrite a (possibly truncated) run into a complete, indexed MCAP file.

    Everything up to the last complete, CRC-valid chunk is kept: schemas and channels with their metadata
    byte for byte, messages with their times and sequence numbers, Metadata records and attachments; the
    ``rosbag2`` record is written afresh.

    Raises:
        RecordingError: Bad paths (``dst`` must differ from ``src``), or the output cannot be written.

    """
    src_path, dst_path = Path(os.fspath(src)), Path(os.fspath(dst))
    if dst_path.exists() and src_path.exists() and os.path.samefile(src_path, dst_path):
        raise RecordingError(f"dst: must differ from src ({src_path})")
    scan = _Scan(src_path)
    report = RecoveryReport(source_complete=False, messages=0)
    schemas: dict[int, Schema] = {}
    channels: dict[int, _Topic] = {}
    profile = "ros2"
    with McapRunWriter(dst_path, compression=compression, chunk_size=chunk_size, overwrite=overwrite,
                       flush_interval_s=None) as writer, writer._lock:
        for record in scan:
            if isinstance(record, Header):
                profile = record.profile
            elif isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel) and record.id not in channels:
                schema = schemas.get(record.schema_id)
                name = schema.name if schema is not None else ""
                if record.topic not in writer._topics:
                    writer._register(record.topic, name, (schema.encoding, bytes(schema.data)) if schema else None,
                                     record.message_encoding, dict(record.metadata))
                channels[record.id] = writer._topics[record.topic]
            elif isinstance(record, Message) and record.channel_id in channels:
                writer._append(channels[record.channel_id], bytes(record.data), record.log_time,
                               record.publish_time, record.sequence)
                report.messages += 1
            elif isinstance(record, Metadata) and record.name != ROSBAG2_METADATA_NAME:
                writer.add_metadata(record.name, record.metadata)
                report.metadata_records += 1
            elif isinstance(record, Attachment):
                writer.add_attachment(record.name, record.data, record.media_type, log_time_ns=record.log_time,
                                      create_time_ns=record.create_time)
                report.attachments += 1
        report.topics = writer.message_counts
    report.source_complete, report.stop_reason = scan.complete, scan.stop_reason
    if profile != "ros2":
        report.stop_reason += f"{'; ' if report.stop_reason else ''}source profile {profile!r} rewritten as 'ros2'"
    return report
