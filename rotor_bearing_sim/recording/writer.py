"""Writing recordings (no ROS here): one MCAP file in rosbag2's layout (:class:`Ros2McapFile`)
and a recording that splits into numbered files (:class:`Recording`).

Output naming: a path ending in ``.mcap`` is a file (splits continue as ``<stem>_1.mcap``,
``<stem>_2.mcap``, ..., skipping numbers whose file exists); any other path is a rosbag2 bag
directory ``<dir>/<name>_0.mcap``, ``<name>_1.mcap``, ... with ``metadata.yaml`` (rewritten at
each split and at the end).
"""
from __future__ import annotations

import os
import tempfile
import warnings
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import BinaryIO

from mcap.data_stream import RecordBuilder
from mcap.records import Channel, ChunkIndex, Schema
from mcap.writer import CompressionType, Writer

from . import ros2_mcap as fmt
from .ros2_mcap import FileStats, TopicStats

COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                "none": CompressionType.NONE}


#: message record (opcode, length, channel id, sequence, log time, publish time) and its entry
#: in the chunk's message index (log time, offset), bytes
_MESSAGE_RECORD_OVERHEAD = 1 + 8 + 2 + 4 + 8 + 8 + 16


def default_output(now: datetime | None = None) -> str:
    """``./spindle_<UTC time>.mcap``."""
    now = now or datetime.now(timezone.utc)
    return f"spindle_{now.astimezone(timezone.utc):%Y%m%dT%H%M%SZ}.mcap"


def _record_size(record) -> int:
    builder = RecordBuilder()
    record.write(builder)
    return builder.count


class _SpilledChunkIndexes:
    """Stands in for the mcap Writer's in-memory list of chunk indexes (one per chunk, kept for
    the summary): each is serialized to a temporary file as its chunk is written and read back
    only when the summary is, so memory does not grow with the length of a recording."""

    def __init__(self):
        self._file = tempfile.TemporaryFile()

    def append(self, index: ChunkIndex) -> None:
        builder = RecordBuilder()
        index.write(builder)
        self._file.write(builder.end())

    def __iter__(self):
        self._file.seek(0)
        yield _RawRecords(self._file.read())

    def close(self) -> None:
        self._file.close()


def _spill_chunk_indexes(writer: Writer, spill: _SpilledChunkIndexes) -> bool:
    """Make ``writer`` keep its chunk indexes in ``spill``. mcap's Writer has no public option for
    it, so this replaces the private list of mcap 1.6 (the range setup.py allows is checked by
    ``test_recording_writer``); elsewhere the indexes stay in memory, with a warning."""
    name = "_Writer__chunk_indices"
    if isinstance(getattr(writer, name, None), list) and not getattr(writer, name):
        setattr(writer, name, spill)
        return True
    warnings.warn("this mcap version keeps chunk indexes in memory: a long recording's memory "
                  "grows by about 0.5 kB per chunk", RuntimeWarning, stacklevel=3)
    return False


class _RawRecords:
    """Serialized records, written as they are."""

    def __init__(self, data: bytes):
        self._data = data

    def write(self, builder: RecordBuilder) -> None:
        builder.write(self._data)


class Ros2McapFile:
    """One MCAP file as rosbag2 writes it. Chunked; :meth:`flush` ends the chunk in progress
    and hands everything to the OS, so a reader sees every message written before it even if
    the process dies afterwards."""

    def __init__(self, path: Path, compression: str = "zstd", chunk_size: int = 1 << 20,
                 compression_ratio: float | None = None):
        self.path = path
        self._stream: BinaryIO = open(path, "xb")  # never overwrite a recording
        self._writer = Writer(self._stream, chunk_size=chunk_size,
                              compression=COMPRESSIONS[compression])
        self._writer.start(profile=fmt.PROFILE, library="rotor_bearing_sim mcap_recorder")
        self._spill = _SpilledChunkIndexes()
        #: whether the chunk indexes go to a temporary file (memory bounded whatever the length)
        self.spills_chunk_indexes = _spill_chunk_indexes(self._writer, self._spill)
        self._schemas: dict[str, int] = {}
        self._sequence: dict[int, int] = {}
        self._written = self._stream.tell()
        self._pending = 0  # bytes of the records in the chunk in progress (uncompressed)
        self._chunked = [0, 0]  # chunks written so far: bytes on disk, bytes of their records
        #: bytes on disk per uncompressed byte of the chunks so far (None: not known yet)
        self.compression_ratio = 1.0 if compression == "none" else compression_ratio
        self.closed = False

    def add_channel(self, topic: TopicStats) -> int:
        schema_id = self._schemas.get(topic.type)
        if schema_id is None:
            encoding, text = fmt.message_definition(topic.type)
            data = text.encode()
            schema_id = self._writer.register_schema(topic.type, encoding, data)
            self._schemas[topic.type] = schema_id
            self._pending += _record_size(Schema(id=schema_id, name=topic.type, encoding=encoding,
                                                 data=data))
        metadata = {fmt.QOS_KEY: fmt.qos_profiles_yaml(topic.offered_qos),
                    fmt.TYPE_HASH_KEY: topic.type_hash}
        channel_id = self._writer.register_channel(topic.name, fmt.MESSAGE_ENCODING, schema_id,
                                                   metadata)
        self._pending += _record_size(Channel(id=channel_id, topic=topic.name,
                                              message_encoding=fmt.MESSAGE_ENCODING,
                                              metadata=metadata, schema_id=schema_id))
        self._sequence[channel_id] = 0
        return channel_id

    def write(self, channel_id: int, log_time_ns: int, publish_time_ns: int, data: bytes) -> None:
        seq = self._sequence[channel_id]
        self._sequence[channel_id] = seq + 1
        self._writer.add_message(channel_id, log_time_ns, data, publish_time_ns, seq)
        self._pending += len(data) + _MESSAGE_RECORD_OVERHEAD
        if self._stream.tell() != self._written:  # the writer has just ended a chunk
            self._chunk_written()

    def _chunk_written(self) -> None:
        written = self._stream.tell()
        if self._pending:
            self._chunked[0] += written - self._written
            self._chunked[1] += self._pending
            self.compression_ratio = self._chunked[0] / self._chunked[1]
        self._written, self._pending = written, 0

    def flush(self) -> None:
        self._writer.flush()
        self._chunk_written()

    @property
    def size(self) -> int:
        """Bytes in the file so far, the chunk in progress estimated at the compression ratio of
        the chunks before it (while none is known: not counted, the bytes on disk as rosbag2
        counts them)."""
        return self._written + round(self._pending * (self.compression_ratio or 0.0))

    def close(self, serialized_metadata: str) -> None:
        """The ``rosbag2`` metadata record, the summary, the footer."""
        if self.closed:
            return
        self._writer.add_metadata(fmt.METADATA_RECORD, {fmt.METADATA_KEY: serialized_metadata})
        self._writer.finish()
        self._stream.close()
        self._spill.close()
        self.closed = True

    def abandon(self) -> None:
        """Close the file as it stands, after a failed write (a full disk): no summary; the
        chunks written before stay readable (:mod:`.reader` takes a file its writer never
        finished, up to its first incomplete record)."""
        if self.closed:
            return
        self.closed = True
        self._spill.close()
        try:
            self._stream.close()
        except OSError:  # what is still buffered cannot be written either
            pass


@dataclass
class _Topic:
    stats: TopicStats
    latched: bool  # transient-local: its last message opens every split file
    last: tuple[int, bytes] | None = None  # (publish time ns, data)
    channel_id: int = 0
    received: int = 0


class Recording:
    """A recording into one file or a series of split files.

    ``max_file_size`` (bytes) and ``max_duration_ns`` (log time) close the current file and open
    the next one (0: no limit). Each new split file starts with the last message of every
    transient-local topic (stamped with the split time), so every file describes itself.
    """

    def __init__(self, output: str | os.PathLike, compression: str = "zstd",
                 chunk_size: int = 1 << 20, max_file_size: int = 0, max_duration_ns: int = 0):
        out = Path(output)
        self.directory_mode = out.suffix.lower() != ".mcap"
        if self.directory_mode:
            if out.exists() and (not out.is_dir() or any(out.iterdir())):
                raise FileExistsError(f"{out} exists and is not an empty directory")
            out.mkdir(parents=True, exist_ok=True)
        else:
            if out.exists():
                raise FileExistsError(f"{out} exists")
            out.parent.mkdir(parents=True, exist_ok=True)
        self._out = out
        self._compression = compression
        self._chunk_size = chunk_size
        self.max_file_size = max_file_size
        self.max_duration_ns = max_duration_ns
        self._topics: dict[str, _Topic] = {}
        self.files: list[FileStats] = []
        self._file_topics: dict[str, int] = {}  # topic -> messages in the current file
        self._file: Ros2McapFile  # the file being written, from _open_next on
        self._file_start_ns: int | None = None
        self._number = 0  # split number of the next file
        self._open_next(None)

    # --- files ----------------------------------------------------------------------------------
    @property
    def paths(self) -> list[Path]:
        folder = self._out if self.directory_mode else self._out.parent
        return [folder / f.path for f in self.files]

    def _path(self, number: int) -> Path:
        if self.directory_mode:
            return self._out / f"{self._out.name}_{number}.mcap"
        if number == 0:
            return self._out
        return self._out.with_name(f"{self._out.stem}_{number}.mcap")

    def _open_next(self, compression_ratio: float | None) -> None:
        """Open the next file, its chunks estimated at ``compression_ratio`` (of the files
        before; None: not known yet) until one of its own is written."""
        while self._path(self._number).exists():  # a split never overwrites a file
            self._number += 1
        path = self._path(self._number)
        self._number += 1
        self._file = Ros2McapFile(path, self._compression, self._chunk_size, compression_ratio)
        self.files.append(FileStats(path.name))
        self._file_topics = {}
        self._file_start_ns = None
        for topic in self._topics.values():
            topic.channel_id = self._file.add_channel(topic.stats)
            self._file_topics[topic.stats.name] = 0

    def _close_file(self) -> None:
        file_stats = self.files[-1]
        topics = [TopicStats(t.stats.name, t.stats.type, t.stats.offered_qos, t.stats.type_hash,
                             self._file_topics.get(name, 0)) for name, t in self._topics.items()]
        self._file.close(fmt.bag_metadata_yaml(topics, [file_stats]))
        if self.directory_mode:
            self._write_bag_metadata()

    def _write_bag_metadata(self) -> None:
        topics = [TopicStats(t.stats.name, t.stats.type, t.stats.offered_qos, t.stats.type_hash,
                             t.stats.message_count) for t in self._topics.values()]
        text = fmt.bag_metadata_yaml(topics, self.files, top_key=True)
        tmp = self._out / "metadata.yaml.tmp"
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(self._out / "metadata.yaml")

    def split(self, now_ns: int) -> Path:
        """Close the current file and continue in the next; returns the new file's path."""
        self._close_file()
        self._open_next(self._file.compression_ratio)
        for topic in self._topics.values():
            if topic.latched and topic.last is not None:
                self._write(topic, now_ns, *topic.last)
        return self._file.path

    # --- topics and messages --------------------------------------------------------------------
    def add_topic(self, name: str, type_name: str, offered_qos: tuple[fmt.Qos, ...],
                  type_hash: str) -> None:
        latched = bool(offered_qos) and all(q.durability == "transient_local"
                                            for q in offered_qos)
        topic = _Topic(TopicStats(name, type_name, tuple(offered_qos), type_hash), latched)
        topic.channel_id = self._file.add_channel(topic.stats)
        self._topics[name] = topic
        self._file_topics[name] = 0

    def write(self, topic_name: str, log_time_ns: int, publish_time_ns: int, data: bytes) -> None:
        topic = self._topics[topic_name]
        if (self.max_duration_ns and self._file_start_ns is not None
                and log_time_ns - self._file_start_ns >= self.max_duration_ns):
            self.split(log_time_ns)
        topic.received += 1
        if topic.latched:
            topic.last = (publish_time_ns, data)
        self._write(topic, log_time_ns, publish_time_ns, data)
        if self.max_file_size and self._file.size >= self.max_file_size:
            self.split(log_time_ns)

    def _write(self, topic: _Topic, log_time_ns: int, publish_time_ns: int, data: bytes) -> None:
        self._file.write(topic.channel_id, log_time_ns, publish_time_ns, data)
        if self._file_start_ns is None:
            self._file_start_ns = log_time_ns
        self.files[-1].add(log_time_ns)
        topic.stats.message_count += 1
        self._file_topics[topic.stats.name] += 1

    def flush(self) -> None:
        self._file.flush()

    def close(self) -> None:
        if not self._file.closed:
            self._close_file()

    def abandon(self) -> None:
        """After a failed write: the current file closed as it stands (see
        :meth:`Ros2McapFile.abandon`), nothing more written."""
        self._file.abandon()

    @property
    def received(self) -> dict[str, int]:
        """Messages received per topic (split repeats of transient-local messages excluded)."""
        return {name: t.received for name, t in self._topics.items()}

