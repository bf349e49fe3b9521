"""The ROS-free recording writer and reader: split files sized by what is on disk (compressed),
split names that never overwrite a file, and a split bag directory read back as one recording."""
from __future__ import annotations

import numpy as np
import pytest

from rotor_bearing_sim.interface import ARRAY_TYPE, POSE
from rotor_bearing_sim.recording.reader import RecordingReader, recording_files
from rotor_bearing_sim.recording.ros2_mcap import Qos
from rotor_bearing_sim.recording.writer import Recording

TOPIC, TYPE = "/" + POSE, ARRAY_TYPE
OFFERED = (Qos(),)
LIMIT = 65536  # max_file_size, bytes
SUMMARY = 8192  # allowance for the summary, the metadata record and the footer, bytes


def payloads(n: int, rows: int = 20) -> list[bytes]:
    """Twin-like rows (t and five smooth signals), quantised to 2^-40 so that they compress."""
    out = []
    for i in range(n):
        t = (i * rows + np.arange(rows)) / 25600.0
        block = np.column_stack([t] + [1e-6 * np.sin(2 * np.pi * f * t) for f in (16.7, 233, 466,
                                                                                   1010, 1557)])
        out.append((np.round(block * 2.0**40) / 2.0**40).tobytes())
    return out


def record(path, messages, **kw) -> Recording:
    rec = Recording(path, **kw)
    rec.add_topic(TOPIC, TYPE, OFFERED, "")
    for i, data in enumerate(messages):
        rec.write(TOPIC, 10**9 + i * 10**7, 10**9 + i * 10**7, data)
    rec.close()
    return rec


@pytest.mark.parametrize("compression", ["zstd", "lz4"])
@pytest.mark.parametrize("chunk_size", [8192, 262144])
def test_compressed_files_split_at_max_file_size_on_disk(tmp_path, compression, chunk_size):
    """Every file but the last reaches max_file_size on disk and passes it by less than one
    chunk: the chunk in progress counts at its compressed size, not its raw size."""
    messages = payloads(1500)
    rec = record(tmp_path / "run.mcap", messages, compression=compression,
                 chunk_size=chunk_size, max_file_size=LIMIT)
    sizes = [p.stat().st_size for p in rec.paths]
    assert len(sizes) >= 3
    assert sum(sizes) < 0.8 * sum(len(m) for m in messages)  # the data did compress
    for size in sizes[:-1]:
        assert 0.9 * LIMIT <= size <= LIMIT + chunk_size + SUMMARY, sizes


def test_split_skips_names_taken(tmp_path):
    out = tmp_path / "run.mcap"
    rec = Recording(out, compression="none", chunk_size=4096)
    rec.add_topic(TOPIC, TYPE, OFFERED, "")
    rec.write(TOPIC, 1, 1, b"first")
    (tmp_path / "run_1.mcap").write_bytes(b"someone else's file")
    assert rec.split(2) == tmp_path / "run_2.mcap"  # not an error in the middle of a recording
    rec.write(TOPIC, 3, 3, b"second")
    rec.close()
    assert (tmp_path / "run_1.mcap").read_bytes() == b"someone else's file"
    assert rec.paths == [out, tmp_path / "run_2.mcap"]
    with pytest.raises(FileExistsError, match="run.mcap exists"):
        Recording(out)


def test_a_split_series_reads_as_one_recording_from_its_bag_directory(tmp_path):
    messages = payloads(600)
    rec = record(tmp_path / "bag", messages, compression="zstd", chunk_size=8192,
                 max_file_size=LIMIT)
    assert len(rec.paths) >= 3
    assert recording_files(tmp_path / "bag") == rec.paths
    assert recording_files(rec.paths[0]) == [rec.paths[0]]  # a file is read alone
    read = [data for _t, _topic, data in RecordingReader(tmp_path / "bag").messages()]
    assert read == messages


def test_chunk_indexes_spill_to_disk_and_read_back(tmp_path):
    """With the pinned mcap, a recording's memory does not grow with its chunks (their indexes go
    to a temporary file), and an independent reader finds every chunk in the summary."""
    import tracemalloc

    from mcap.reader import make_reader

    rec = Recording(tmp_path / "run.mcap", compression="none", chunk_size=1)
    rec.add_topic(TOPIC, TYPE, OFFERED, "")
    assert rec._file.spills_chunk_indexes
    data = payloads(1, rows=2)[0]
    tracemalloc.start()
    for i in range(500):  # a chunk per message
        rec.write(TOPIC, i + 1, i + 1, data)
    before = tracemalloc.take_snapshot()
    for i in range(500, 3000):
        rec.write(TOPIC, i + 1, i + 1, data)
    grown = sum(s.size_diff for s in tracemalloc.take_snapshot().compare_to(before, "filename"))
    tracemalloc.stop()
    rec.close()
    assert grown < 50_000, grown  # in memory, 2500 chunk indexes take about 1 MB
    with open(rec.paths[0], "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and len(summary.chunk_indexes) == 3000
