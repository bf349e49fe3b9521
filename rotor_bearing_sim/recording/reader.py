"""Reading recordings (no ROS here): the one place where MCAP files are opened and read.

A recording is one MCAP file, or a bag directory of split files (see :func:`recording_files`).
:class:`RecordingReader` gives its topics and its messages (CDR bytes as stored, with topic, log
and publish time), merged across files in log-time order.

- A finished file (footer, summary, chunk indexes) is read chunk by chunk through its index.
- A file without a summary (its writer was killed, or the file was cut) is read as a stream up
  to its last complete record, its messages in file order (a recorder writes them in log-time
  order); :attr:`RecordingReader.truncations` says where it ends and how many messages are
  complete.
- A chunk that does not decompress, whose CRC does not match or whose records do not parse, and
  a summary that does not, raise :class:`CorruptRecording` naming the file, the byte offset and
  the cause. :meth:`RecordingReader.verify` reads every chunk once.
"""
from __future__ import annotations

import heapq
import io
import re
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO, Callable, Iterable, Iterator, NamedTuple, TypeVar

import yaml
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, ChunkIndex, Footer, McapRecord, Message, Schema
from mcap.stream_reader import CRCValidationError, breakup_chunk, get_chunk_data_stream
from mcap.writer import MCAP0_MAGIC

from .. import safe_yaml
from ..errors import CorruptRecording, RecordingError
from .ros2_mcap import QOS_KEY, Qos, parse_qos_profiles

_HEAD = struct.Struct("<BQ")  # a record's opcode and length
_FOOTER_BYTES = _HEAD.size + 20 + len(MCAP0_MAGIC)  # footer record + closing magic
#: what a damaged record can raise while it is parsed or decompressed
_DAMAGE = (McapError, ValueError, RuntimeError, struct.error, MemoryError, zstandard.ZstdError)


@dataclass(frozen=True)
class Truncation:
    """An unfinished file: ``offset`` of its first incomplete record (None: it ends after a
    complete record), ``record`` the kind of that record, ``messages`` complete before it."""

    path: Path
    size: int
    offset: int | None
    record: str
    messages: int

    def __str__(self) -> str:
        if self.offset is None:
            where = "ends without a summary (its writer did not finish it)"
        else:
            where = f"is cut at byte {self.offset} of {self.size}, inside a {self.record} record"
        return f"{self.path} is truncated: it {where}; {self.messages} complete messages before"


@dataclass(frozen=True)
class RecordedTopic:
    """A recorded topic: type name, offered QoS, and what decoding needs (message encoding,
    schema record or None)."""

    name: str
    type: str
    offered_qos: tuple[Qos, ...]
    message_encoding: str = ""
    schema: Schema | None = None


class RecordedMessage(NamedTuple):
    """One message as stored: CDR ``data``, times in ns."""

    topic: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


def recording_files(path: str | Path) -> list[Path]:
    """The MCAP files of a recording: the file itself, or a bag directory's files (from its
    ``metadata.yaml``, else every ``*.mcap`` by split number). A series of split files is read
    as one through its bag directory (the recorder's directory output)."""
    path = Path(path)
    if not path.is_dir():
        if not path.is_file():
            raise RecordingError(f"{path}: no such file or directory")
        return [path]
    meta = path / "metadata.yaml"
    if meta.is_file():
        try:
            doc = safe_yaml.load(meta.read_text(encoding="utf-8"))
        except (OSError, ValueError, yaml.YAMLError) as e:
            raise RecordingError(f"{meta}: unreadable ({type(e).__name__})") from None
        info = doc.get("rosbag2_bagfile_information") if isinstance(doc, dict) else None
        paths = info.get("relative_file_paths") if isinstance(info, dict) else None
        files = [path / Path(str(p)).name for p in paths] if isinstance(paths, list) else []
        if files and all(f.is_file() for f in files):
            return files
    files = sorted(path.glob("*.mcap"), key=_split_number)
    if not files:
        raise RecordingError(f"{path}: no .mcap files")
    return files


def _split_number(p: Path) -> tuple[int, str]:
    m = re.search(r"_(\d+)$", p.stem)
    return (int(m.group(1)) if m else -1, p.name)


class _Cut(Exception):
    """A record runs past the end of the file."""

    def __init__(self, offset: int, opcode: int | None):
        self.offset, self.opcode = offset, opcode


def _walk(f: BinaryIO, start: int, end: int) -> Iterator[tuple[int, int, bytes]]:
    """(offset, opcode, body) of the records in bytes [start, end); :class:`_Cut` at a record
    that does not end before ``end``."""
    f.seek(start)
    offset = start
    while offset < end:
        head = f.read(_HEAD.size)
        if len(head) < _HEAD.size:
            raise _Cut(offset, None)
        opcode, length = _HEAD.unpack(head)
        if offset + _HEAD.size + length > end:
            raise _Cut(offset, opcode)
        body = f.read(length)
        if len(body) < length:
            raise _Cut(offset, opcode)
        yield offset, opcode, body
        offset += _HEAD.size + length


def _record_name(opcode: int | None) -> str:
    if opcode is None:
        return "record header"
    try:
        return Opcode(opcode).name.lower().replace("_", " ")
    except ValueError:
        return f"unknown (opcode {opcode:#x})"


def _parse(cls, body: bytes, path: Path, offset: int):
    stream = ReadDataStream(io.BytesIO(body))
    try:
        return cls.read(stream, len(body)) if cls is Message else cls.read(stream)
    except _DAMAGE as e:
        raise CorruptRecording(path, offset, f"{cls.__name__.lower()} record", str(e)) from None


def _records(chunk: Chunk) -> list[McapRecord]:
    """The records of a chunk, decompressed and CRC-checked."""
    return breakup_chunk(chunk, validate_crc=True)


def _message_count(chunk: Chunk) -> int:
    """The number of messages in a chunk, decompressed and CRC-checked (their records are not
    parsed)."""
    stream, size = get_chunk_data_stream(chunk, validate_crc=True)
    data, at, count = stream.read(size) if size else b"", 0, 0
    while at < size:
        opcode, length = _HEAD.unpack_from(data, at)
        count += opcode == Opcode.MESSAGE
        at += _HEAD.size + length
    if at != size:
        raise ValueError("its last record runs past its end")
    return count


_T = TypeVar("_T")


def _chunk_contents(chunk: Chunk, path: Path, offset: int, number: int,
                    read: Callable[[Chunk], _T]) -> _T:
    """What ``read`` (:func:`_records` or :func:`_message_count`) makes of a chunk; its damage
    raised as :class:`CorruptRecording`."""
    try:
        return read(chunk)
    except CRCValidationError as e:
        cause = (f"its data does not match its CRC (stored {e.expected:#010x}, computed "
                 f"{e.actual:#010x})")
    except _DAMAGE as e:
        cause = f"{chunk.compression or 'uncompressed'} data: {e}"
    raise CorruptRecording(path, offset, f"chunk {number}", cause) from None


class _File:
    """One MCAP file: its channels and schemas, and how to read it."""

    def __init__(self, path: Path):
        self.path = path
        self.channels: dict[int, Channel] = {}
        self.schemas: dict[int, Schema] = {}
        self.chunk_indexes: list[ChunkIndex] = []
        self.truncation: Truncation | None = None
        self.message_count: int | None = None  # known once every chunk has been read
        try:
            with open(path, "rb") as f:
                self.size = f.seek(0, io.SEEK_END)
                f.seek(0)
                if f.read(len(MCAP0_MAGIC)) != MCAP0_MAGIC:
                    raise RecordingError(f"{path}: not an MCAP file")
                if not self._read_summary(f):
                    self.message_count = sum(1 for _ in self._stream(f, scanning=True))
        except OSError as e:
            raise RecordingError(f"{path}: cannot read ({e.strerror or e})") from None

    # --- opening --------------------------------------------------------------------------------
    def _read_summary(self, f: BinaryIO) -> bool:
        """Channels, schemas and chunk indexes from the summary; False if there is none or it
        indexes no chunks (then the file is read as a stream)."""
        end = self.size - _FOOTER_BYTES
        if end < len(MCAP0_MAGIC):
            return False
        f.seek(end)
        tail = f.read(_FOOTER_BYTES)
        opcode, length = _HEAD.unpack_from(tail)
        if tail[-len(MCAP0_MAGIC):] != MCAP0_MAGIC or opcode != Opcode.FOOTER or length != 20:
            return False  # no footer: an unfinished file
        footer = _parse(Footer, tail[_HEAD.size:-len(MCAP0_MAGIC)], self.path, end)
        if footer.summary_start == 0:
            return False
        if not len(MCAP0_MAGIC) <= footer.summary_start <= end:
            raise CorruptRecording(self.path, end, "footer",
                                   f"summary start {footer.summary_start} is outside the file")
        parse: dict[int, type[McapRecord]] = {Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel,
                                              Opcode.CHUNK_INDEX: ChunkIndex}
        try:
            for offset, opcode, body in _walk(f, footer.summary_start, end):
                if opcode in parse:
                    record = _parse(parse[opcode], body, self.path, offset)
                    if isinstance(record, Schema):
                        self.schemas[record.id] = record
                    elif isinstance(record, Channel):
                        self.channels[record.id] = record
                    else:
                        self.chunk_indexes.append(record)
        except _Cut as cut:
            raise CorruptRecording(self.path, cut.offset, "summary",
                                   "a record runs past the footer") from None
        for index in self.chunk_indexes:
            if index.chunk_start_offset + index.chunk_length > footer.summary_start:
                raise CorruptRecording(self.path, index.chunk_start_offset, "chunk index",
                                       "its chunk runs past the data section")
        return bool(self.chunk_indexes)

    # --- reading --------------------------------------------------------------------------------
    def _stream(self, f: BinaryIO, scanning: bool = False) -> Iterator[Message]:
        """Every message in file order, read as a stream; ``scanning`` (on opening) collects
        the channels and schemas and notes where an unfinished file ends."""
        count, chunk_number = 0, 0
        try:
            for offset, opcode, body in _walk(f, len(MCAP0_MAGIC), self.size):
                records: list[McapRecord]
                if opcode == Opcode.CHUNK:
                    records = _chunk_contents(_parse(Chunk, body, self.path, offset), self.path,
                                              offset, chunk_number, _records)
                    chunk_number += 1
                elif opcode in (Opcode.MESSAGE, Opcode.CHANNEL, Opcode.SCHEMA):
                    cls = {Opcode.MESSAGE: Message, Opcode.CHANNEL: Channel,
                           Opcode.SCHEMA: Schema}[Opcode(opcode)]
                    records = [_parse(cls, body, self.path, offset)]
                elif opcode == Opcode.FOOTER:
                    return
                else:
                    continue
                for record in records:
                    if isinstance(record, Message):
                        count += 1
                        yield record
                    elif scanning and isinstance(record, Channel):
                        self.channels.setdefault(record.id, record)
                    elif scanning and isinstance(record, Schema):
                        self.schemas.setdefault(record.id, record)
            if scanning:  # ended after a complete record, without a footer
                self.truncation = Truncation(self.path, self.size, None, "", count)
        except _Cut as cut:
            if scanning:
                self.truncation = Truncation(self.path, self.size, cut.offset,
                                             _record_name(cut.opcode), count)

    def _chunk(self, f: BinaryIO, number: int, read: Callable[[Chunk], _T]) -> _T:
        """What ``read`` makes of chunk ``number`` of the summary's index."""
        index = self.chunk_indexes[number]
        f.seek(index.chunk_start_offset)
        head = f.read(_HEAD.size)
        opcode, length = _HEAD.unpack(head) if len(head) == _HEAD.size else (None, 0)
        if opcode != Opcode.CHUNK or length != index.chunk_length - _HEAD.size:
            raise CorruptRecording(self.path, index.chunk_start_offset, f"chunk {number}",
                                   "no chunk record where the summary's index says")
        body = f.read(length)
        chunk = _parse(Chunk, body, self.path, index.chunk_start_offset)
        return _chunk_contents(chunk, self.path, index.chunk_start_offset, number, read)

    def _indexed(self, f: BinaryIO, ids: set[int] | None, start_ns: int | None,
                 end_ns: int | None) -> Iterator[Message]:
        """Messages of the chunks that may hold ``ids`` in [start_ns, end_ns), in log-time
        order (chunks are read as their time comes: overlapping chunks merge)."""
        queue: list[tuple] = []
        for n, index in enumerate(self.chunk_indexes):
            if (start_ns is not None and index.message_end_time < start_ns) or (
                    end_ns is not None and index.message_start_time >= end_ns):
                continue
            if ids is not None and index.message_index_offsets and not (
                    ids & index.message_index_offsets.keys()):
                continue
            queue.append((index.message_start_time, index.chunk_start_offset, -1, n))
        heapq.heapify(queue)
        while queue:
            _time, offset, k, item = heapq.heappop(queue)
            if k >= 0:
                yield item
                continue
            for k, record in enumerate(self._chunk(f, item, _records)):
                if isinstance(record, Message):
                    heapq.heappush(queue, (record.log_time, offset, k, record))

    def records(self, topics: set[str] | None, start_ns: int | None, end_ns: int | None
                ) -> Iterator[RecordedMessage]:
        ids = None if topics is None else {
            i for i, ch in self.channels.items() if ch.topic in topics}
        try:
            with open(self.path, "rb") as f:
                messages = (self._indexed(f, ids, start_ns, end_ns) if self.chunk_indexes
                            else self._stream(f))
                for m in messages:
                    channel = self.channels.get(m.channel_id)
                    if channel is None or (ids is not None and m.channel_id not in ids):
                        continue
                    if (start_ns is not None and m.log_time < start_ns) or (
                            end_ns is not None and m.log_time >= end_ns):
                        continue
                    yield RecordedMessage(channel.topic, m.log_time, m.publish_time, m.data)
        except OSError as e:
            raise RecordingError(f"{self.path}: cannot read ({e.strerror or e})") from None

    def verify(self) -> int:
        """Read every chunk (decompressed, CRC-checked); the number of messages."""
        if self.message_count is None:
            try:
                with open(self.path, "rb") as f:
                    self.message_count = sum(self._chunk(f, n, _message_count)
                                             for n in range(len(self.chunk_indexes)))
            except OSError as e:
                raise RecordingError(f"{self.path}: cannot read ({e.strerror or e})") from None
        return self.message_count

    def topics(self) -> Iterator[RecordedTopic]:
        for ch in self.channels.values():
            schema = self.schemas.get(ch.schema_id)
            try:
                qos = tuple(parse_qos_profiles(ch.metadata.get(QOS_KEY, "")))
            except (ValueError, TypeError, yaml.YAMLError):
                raise RecordingError(f"{self.path}: topic {ch.topic}: unreadable "
                                     f"{QOS_KEY}") from None
            yield RecordedTopic(ch.topic, schema.name if schema else "", qos,
                                ch.message_encoding, schema)


class RecordingReader:
    """A recording (a file, or a bag directory of split files): ``paths`` (its files),
    ``topics`` (name → :class:`RecordedTopic`, the first file's if they differ) and
    ``truncations`` (its unfinished files). Raises :class:`RecordingError`."""

    def __init__(self, path: str | Path):
        self.paths = recording_files(path)
        self._files = [_File(p) for p in self.paths]
        self.truncations = [f.truncation for f in self._files if f.truncation is not None]
        self.topics: dict[str, RecordedTopic] = {}
        for f in self._files:
            for t in f.topics():
                self.topics.setdefault(t.name, t)

    def records(self, topics: Iterable[str] | None = None, start_ns: int | None = None,
                end_ns: int | None = None) -> Iterator[RecordedMessage]:
        """The messages of ``topics`` (None: all) with log time in [start_ns, end_ns), merged
        across files by log time."""
        wanted = set(topics) if topics is not None else None
        return heapq.merge(*(f.records(wanted, start_ns, end_ns) for f in self._files),
                           key=lambda m: m.log_time_ns)

    def messages(self, topics: Iterable[str] | None = None, start_ns: int | None = None,
                 end_ns: int | None = None) -> Iterator[tuple[int, str, bytes]]:
        """(log time ns, topic, CDR bytes) of :meth:`records`: what a player publishes."""
        return ((m.log_time_ns, m.topic, m.data) for m in self.records(topics, start_ns, end_ns))

    def first_log_time(self) -> int | None:
        return next((m.log_time_ns for m in self.records()), None)

    def verify(self) -> int:
        """Read every chunk of every file once (decompressed, CRC-checked): the number of
        readable messages. Raises :class:`CorruptRecording` at the first damaged one."""
        return sum(f.verify() for f in self._files)
