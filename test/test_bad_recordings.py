"""Damaged recordings: a real recording of the twin's topics written by recording/writer.py,
with bytes flipped inside one chunk, or cut in half. The reader names the file, the chunk and
its offset (checked against the chunk index the mcap library reads from the intact file);
spindle_fft and mcap_player refuse a corrupt file with one line and exit 2, and read or play
the complete messages of a cut one (as many as the mcap library counts in the chunks before
the cut), saying that the file is truncated."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from rclpy.serialization import serialize_message
from std_msgs.msg import String

from rotor_bearing_sim import interface
from rotor_bearing_sim.cli import spindle_fft
from rotor_bearing_sim.config import load_config, to_yaml
from rotor_bearing_sim.recording.reader import CorruptRecording, RecordingReader
from rotor_bearing_sim.recording.ros2_mcap import Qos
from rotor_bearing_sim.recording.writer import Recording

BIN = Path(sys.executable).parent
RATE = 2000.0  # Hz, samples
ROWS = 20  # samples per message
MESSAGES = 400  # pose messages: 4 s
F_Y, A_Y = 50.0, 1e-6  # Hz, m: y = A_Y sin 2π F_Y t
TOPIC = "/" + interface.POSE
T0 = 1_700_000_000 * 10**9


def write_recording(path: Path, compression: str = "zstd") -> None:
    """The configuration, then MESSAGES pose arrays in the twin's layout, in small chunks."""
    rec = Recording(path, compression=compression, chunk_size=8192)
    latched = (Qos(durability="transient_local", depth=1),)
    rec.add_topic("/" + interface.CONFIG, interface.STRING_TYPE, latched, "")
    rec.add_topic(TOPIC, interface.ARRAY_TYPE, (Qos(),), "")
    rec.write("/" + interface.CONFIG, T0, T0, serialize_message(String(data=to_yaml(
        load_config()))))
    for k in range(MESSAGES):
        t = (k * ROWS + np.arange(ROWS)) / RATE
        rows = np.zeros((ROWS, 6))
        rows[:, 0], rows[:, 2] = t, A_Y * np.sin(2 * math.pi * F_Y * t)
        msg = interface.sample_array(interface.POSE_COLUMNS, rows)
        ns = T0 + int(round(t[-1] * 1e9))
        rec.write(TOPIC, ns, ns, serialize_message(msg))
    rec.close()


def chunk_indexes(path: Path) -> list:
    with open(path, "rb") as f:
        return list(make_reader(f).get_summary().chunk_indexes)


def corrupt(src: Path, dst: Path, number: int = 3) -> int:
    """``src`` with 16 bytes flipped in the middle of chunk ``number``; the chunk's offset."""
    index = chunk_indexes(src)[number]
    data = bytearray(src.read_bytes())
    middle = index.chunk_start_offset + index.chunk_length // 2
    data[middle:middle + 16] = bytes(b ^ 0xFF for b in data[middle:middle + 16])
    dst.write_bytes(bytes(data))
    return index.chunk_start_offset


def cut(src: Path, dst: Path) -> int:
    """The first half of ``src``; the messages (log times increase) of the chunks that end
    before the cut, as the mcap library reads them from ``src``."""
    data = src.read_bytes()
    size = len(data) // 2
    dst.write_bytes(data[:size])
    last = max(i.message_end_time for i in chunk_indexes(src)
               if i.chunk_start_offset + i.chunk_length <= size)
    with open(src, "rb") as f:
        return sum(m.log_time <= last for _s, _c, m in make_reader(f).iter_messages())


@pytest.fixture(scope="module", params=["zstd", "lz4", "none"])
def recording(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp(f"bad_{request.param}")
    path = folder / "run.mcap"
    write_recording(path, request.param)
    return path


# --- the reader ------------------------------------------------------------------------------
def test_intact_recording_reads_whole(recording):
    reader = RecordingReader(recording)
    assert reader.verify() == MESSAGES + 1 and reader.truncations == []
    assert len(chunk_indexes(recording)) > 5


def test_corrupt_chunk_is_named_with_its_offset(recording, tmp_path):
    bad = tmp_path / "bad.mcap"
    offset = corrupt(recording, bad)
    reader = RecordingReader(bad)  # the summary is intact: the damage shows when read
    with pytest.raises(CorruptRecording) as err:
        reader.verify()
    assert err.value.path == bad and err.value.offset == offset
    assert str(err.value).startswith(f"{bad}: corrupt chunk 3 at byte {offset}: ")
    with pytest.raises(CorruptRecording, match="chunk 3"):
        list(reader.messages())


def test_corrupt_chunk_of_an_unfinished_file_is_found_on_opening(recording, tmp_path):
    bad = tmp_path / "bad.mcap"
    offset = corrupt(recording, bad)
    unfinished = tmp_path / "unfinished.mcap"
    unfinished.write_bytes(bad.read_bytes()[:offset + 3 * 8192])
    with pytest.raises(CorruptRecording, match=f"corrupt chunk 3 at byte {offset}: "):
        RecordingReader(unfinished)


def test_file_cut_in_half_reads_its_complete_chunks(recording, tmp_path):
    half = tmp_path / "half.mcap"
    expected = cut(recording, half)
    reader = RecordingReader(half)
    (truncation,) = reader.truncations
    assert truncation.path == half and truncation.messages == expected
    assert 0 < truncation.offset < half.stat().st_size
    assert f"{half} is truncated: it is cut at byte {truncation.offset}" in str(truncation)
    assert reader.verify() == expected == len(list(reader.messages()))
    assert 0 < expected < MESSAGES


def test_bag_directory_with_its_last_split_file_cut(tmp_path):
    """A killed recorder's bag: every file but the last is whole, the last one is cut."""
    bag = tmp_path / "bag"
    rec = Recording(bag, chunk_size=4096, max_file_size=20000)
    rec.add_topic(TOPIC, interface.ARRAY_TYPE, (Qos(),), "")
    for k in range(MESSAGES):
        rows = np.full((ROWS, 6), float(k))
        rec.write(TOPIC, T0 + k * 10**7, T0, serialize_message(
            interface.sample_array(interface.POSE_COLUMNS, rows)))
    rec.close()
    *whole, last = rec.paths
    assert len(whole) >= 2
    expected = cut(last, tmp_path / "last.mcap")
    (tmp_path / "last.mcap").replace(last)
    reader = RecordingReader(bag)
    (truncation,) = reader.truncations
    assert truncation.path == last and truncation.messages == expected
    before = 0
    for path in whole:
        with open(path, "rb") as f:
            before += sum(1 for _ in make_reader(f).iter_messages())
    assert reader.verify() == before + expected == len(list(reader.messages()))


# --- spindle_fft -----------------------------------------------------------------------------
@pytest.mark.slow
def test_spindle_fft_refuses_a_corrupt_chunk_in_one_line(recording, tmp_path):
    bad = tmp_path / "bad.mcap"
    offset = corrupt(recording, bad)
    proc = subprocess.run([sys.executable, "-m", "rotor_bearing_sim.cli.spindle_fft", str(bad),
                           "--json"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and proc.stdout == ""
    (line,) = proc.stderr.strip().splitlines()
    assert line.startswith(f"spindle_fft: error: {bad}: corrupt chunk 3 at byte {offset}: ")


def test_spindle_fft_reads_a_cut_file_and_says_so(recording, tmp_path, capsys):
    half = tmp_path / "half.mcap"
    expected = cut(recording, half)
    assert spindle_fft.main([str(half), "--json"]) == 0
    captured = capsys.readouterr()
    assert f"{half} is truncated: it is cut at byte" in captured.err
    assert f"{expected} complete messages" in captured.err
    res = json.loads(captured.out)
    assert res["samples"] == (expected - 1) * ROWS  # every pose row before the cut
    assert res["peaks"][0]["frequency_hz"] == pytest.approx(F_Y, abs=res[
        "frequency_resolution_hz"])
    assert res["peaks"][0]["amplitude"] == pytest.approx(A_Y, rel=0.01)


# --- mcap_player -----------------------------------------------------------------------------
def player(path: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / "mcap_player"), "--ros-args", "-p", f"input:={path}",
                           "-p", "rate:=100.0"], capture_output=True, text=True,
                          env=os.environ.copy(), timeout=60)


@pytest.mark.ros
def test_mcap_player_refuses_a_corrupt_chunk_in_one_line(recording, tmp_path):
    bad = tmp_path / "bad.mcap"
    offset = corrupt(recording, bad)
    proc = player(bad)
    assert proc.returncode == 2, proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert line.startswith("mcap_player: error: parameter 'input'")
    assert f"{bad}: corrupt chunk 3 at byte {offset}: " in line


@pytest.mark.ros
def test_mcap_player_plays_a_cut_file_and_warns(recording, tmp_path):
    half = tmp_path / "half.mcap"
    expected = cut(recording, half)
    proc = player(half)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    warning = next(line for line in proc.stderr.splitlines() if "WARN" in line)
    assert f"{half} is truncated: it is cut at byte" in warning
    assert f"{expected} complete messages before: playing those" in warning
    assert f"published {expected} messages" in proc.stderr
