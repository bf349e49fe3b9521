"""Reading recordings (no ROS here): the messages of one MCAP file or of a rosbag2 bag directory
(its split files), in log-time order. Files without a summary (a recorder that was killed)
are read as a stream up to the last complete record."""
from __future__ import annotations

import heapq
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Iterator

import yaml
from mcap.writer import MCAP0_MAGIC
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader

from .ros2_mcap import QOS_KEY, Qos, parse_qos_profiles


@dataclass(frozen=True)
class RecordedTopic:
    name: str
    type: str
    offered_qos: tuple[Qos, ...]


def recording_files(path: str | Path) -> list[Path]:
    """The MCAP files of a recording: the file itself, or a bag directory's files (from its
    ``metadata.yaml``, else every ``*.mcap`` by split number). A series of split files is read
    as one through its bag directory (the recorder's directory output)."""
    path = Path(path)
    if not path.is_dir():
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no such file or directory")
        return [path]
    meta = path / "metadata.yaml"
    if meta.is_file():
        info = (yaml.safe_load(meta.read_text()) or {}).get("rosbag2_bagfile_information", {})
        files = [path / Path(p).name for p in info.get("relative_file_paths", ())]
        if files and all(f.is_file() for f in files):
            return files
    files = sorted(path.glob("*.mcap"), key=_split_number)
    if not files:
        raise FileNotFoundError(f"{path}: no .mcap files")
    return files


def _split_number(p: Path) -> tuple[int, str]:
    m = re.search(r"_(\d+)$", p.stem)
    return (int(m.group(1)) if m else -1, p.name)


class _File:
    def __init__(self, path: Path):
        self.path = path
        self.channels: dict[int, Channel] = {}
        self.schemas: dict[int, Schema] = {}
        with open(path, "rb") as f:
            if f.read(len(MCAP0_MAGIC)) != MCAP0_MAGIC:
                raise ValueError(f"{path}: not an MCAP file")
            try:
                summary = make_reader(f).get_summary()
            except (McapError, ValueError, EOFError):
                summary = None
            self.indexed = summary is not None and bool(summary.chunk_indexes)
            if summary is not None:
                self.channels, self.schemas = dict(summary.channels), dict(summary.schemas)
            else:
                for record in _records(f):
                    if isinstance(record, Channel):
                        self.channels[record.id] = record
                    elif isinstance(record, Schema):
                        self.schemas[record.id] = record

    def topics(self) -> Iterator[RecordedTopic]:
        for ch in self.channels.values():
            schema = self.schemas.get(ch.schema_id)
            yield RecordedTopic(ch.topic, schema.name if schema else "",
                                tuple(parse_qos_profiles(ch.metadata.get(QOS_KEY, ""))))

    def messages(self, topics: set[str] | None, start_ns: int | None,
                 end_ns: int | None) -> Iterator[tuple[int, str, bytes]]:
        with open(self.path, "rb") as f:
            if self.indexed:
                it = ((m.log_time, ch.topic, m.data) for _s, ch, m in make_reader(f).iter_messages(
                    topics=topics, start_time=start_ns, end_time=end_ns, log_time_order=True))
            else:
                it = self._stream_messages(f)
            for log_time, topic, data in it:
                if topics is not None and topic not in topics:
                    continue
                if (start_ns is not None and log_time < start_ns) or (
                        end_ns is not None and log_time >= end_ns):
                    continue
                yield log_time, topic, bytes(data)

    def _stream_messages(self, f) -> Iterator[tuple[int, str, bytes]]:
        channels: dict[int, Channel] = {}
        for record in _records(f):
            if isinstance(record, Channel):
                channels[record.id] = record
            elif isinstance(record, Message) and record.channel_id in channels:
                yield record.log_time, channels[record.channel_id].topic, record.data


def _records(f) -> Iterator:
    """Every complete record of a stream; stops quietly where a killed writer left off."""
    f.seek(0)
    try:
        yield from StreamReader(f, skip_magic=False).records
    except (McapError, ValueError, EOFError):
        return


class RecordingReader:
    """The messages of a recording (a file, or a bag directory of split files) in log-time
    order."""

    def __init__(self, path: str | Path):
        self.files = [_File(p) for p in recording_files(path)]
        self.topics: dict[str, RecordedTopic] = {}
        for f in self.files:
            for t in f.topics():
                self.topics.setdefault(t.name, t)

    def messages(self, topics: Iterable[str] | None = None, start_ns: int | None = None,
                 end_ns: int | None = None) -> Iterator[tuple[int, str, bytes]]:
        """(log time ns, topic, CDR bytes), merged across files by log time; ``end_ns``
        exclusive."""
        wanted = set(topics) if topics is not None else None
        return heapq.merge(*(f.messages(wanted, start_ns, end_ns) for f in self.files),
                           key=lambda m: m[0])

    def first_log_time(self) -> int | None:
        return next((m[0] for m in self.messages()), None)
