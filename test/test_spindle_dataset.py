"""``spindle_dataset`` and :mod:`rotor_bearing_sim.dataset`: a study's cases (grid × seeded
draws, labels from the faults), identical arrays on the local pool and on a Dask cluster, the
manifest read back with pyarrow, resume after the driver or a worker is killed, a SIGINT that
keeps the finished cases, failures recorded, MCAP cases that the twin's log reader and
``mcap_player`` take, and bad study files refused before any case runs."""
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import psutil
import pyarrow.parquet as pq
import pytest
import yaml

from rotor_bearing_sim.cli import spindle_dataset
from rotor_bearing_sim.config import config_from_yaml, frequencies_from_yaml
from rotor_bearing_sim.dataset import store
from rotor_bearing_sim.dataset.build import build
from rotor_bearing_sim.dataset.cases import case_seed, expand
from rotor_bearing_sim.dataset.study import StudyError, parse_study, read_study, study_file
from rotor_bearing_sim.model.dynamics import Simulator

BIN = Path(sys.executable).parent
DEADLINE_S = 120.0
DEPTHS = [0.0, 2.0e-5]
SPEEDS = [1000.0, 3000.0]
#: 2 depths × 2 speeds × 2 draws = 8 cases of 0.5 s
STUDY = {
    "duration": 0.5,
    "signals": ["accelerometers", "bearing_loads", "stiffness"],
    "analysis": "envelope",
    "seed": 5,
    "fixed": {"bearings.left.faults.outer_race.width": 1.0e-3},
    "vary": {"bearings.left.faults.outer_race.depth": DEPTHS, "speed_rpm": SPEEDS},
    "random": {"count": 2, "seed": 3, "ranges": {"bearings.left.preload": [80.0, 120.0]}},
}


def write_study(folder: Path, doc=None, name="study.yaml") -> Path:
    path = folder / name
    path.write_text(yaml.safe_dump(STUDY if doc is None else doc))
    return path


def wait_until(condition, what: str, timeout: float = DEADLINE_S):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return
        time.sleep(0.02)
    pytest.fail(f"timed out waiting for {what}")


def alive(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def arrays(out: Path) -> dict[str, dict[str, np.ndarray]]:
    """case id -> dataset name -> array, of every HDF5 case file in ``out``."""
    found = {}
    for p in sorted((out / store.CASES).glob("*.h5")):
        with h5py.File(p) as f:
            found[p.stem] = {name: f[name][...] for name in f}
    return found


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    """The study on the local pool with 2 workers (the CLI in this process)."""
    folder = tmp_path_factory.mktemp("local")
    out = folder / "out"
    assert spindle_dataset.main([str(write_study(folder)), "--out", str(out),
                                 "--workers", "2"]) == 0
    return out


def test_cases_are_the_grid_times_the_draws_seeded_by_the_study(tmp_path):
    study = read_study(write_study(tmp_path))
    cases = expand(study)
    assert len(cases) == 8 and [c.index for c in cases] == list(range(8))
    points = [(c.varied["bearings.left.faults.outer_race.depth"], c.varied["speed_rpm"])
              for c in cases]
    assert points == [(d, s) for d in DEPTHS for s in SPEEDS for _ in range(2)]
    preloads = [c.varied["bearings.left.preload"] for c in cases]
    assert all(80.0 <= p <= 120.0 for p in preloads)
    assert preloads[0] != preloads[1] and preloads[:2] * 4 == preloads  # draws × every point
    assert [c.config.bearing("left").preload for c in cases] == preloads
    seeds = [c.config.faults.seed for c in cases]
    assert len(set(seeds)) == 8 and seeds == [case_seed(5, i) for i in range(8)]
    assert expand(read_study(write_study(tmp_path))) == cases  # deterministic
    reseeded = expand(parse_study({**STUDY, "seed": 6}, "study"))
    assert [c.config.faults.seed for c in reseeded] != seeds
    fixed_seed = expand(parse_study({**STUDY, "fixed": {"faults.seed": 9}}, "study"))
    assert {c.config.faults.seed for c in fixed_seed} == {9}


def test_the_shipped_example_study_is_found_by_name():
    path = study_file("example_study")
    assert Path(path) == Path(__file__).resolve().parent.parent / "config" / "studies" / \
        "example_study.yaml"
    assert study_file("example_study.yaml") == path
    assert len(expand(read_study(path))) == 4 * 2 * 3
    with pytest.raises(StudyError, match="nor a shipped study .*example_study"):
        study_file("no_such_study")


@pytest.mark.slow
def test_local_pool_and_dask_cluster_give_identical_arrays(local_run, tmp_path):
    from distributed import LocalCluster

    out = tmp_path / "out"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        assert spindle_dataset.main([str(write_study(tmp_path)), "--out", str(out),
                                     "--scheduler", cluster.scheduler_address]) == 0
    a, b = arrays(local_run), arrays(out)
    assert len(a) == 8 and a.keys() == b.keys()
    for case in a:
        assert a[case].keys() == b[case].keys() == {
            "t", "accelerometers", "bearing_loads", "stiffness", "stiffness_t",
            "accelerometers_column", "bearing_loads_column", "stiffness_column"}
        for name in a[case]:
            assert np.array_equal(a[case][name], b[case][name]), (case, name)


@pytest.mark.slow
def test_case_files_hold_the_simulation_with_units_and_configuration(local_run):
    """Each file is what the case's simulator gives (run here, in this process), compressed
    to at most 1.2 × the raw bytes, with column names, units and the whole configuration."""
    cases = expand(read_study(local_run.parent / "study.yaml"))
    case = cases[5]
    sim = Simulator(case.config)
    s = sim.run(round(0.5 * sim.sample_rate), case.config.twin.stiffness_decimation)
    path = local_run / store.CASES / f"{case.id}.h5"
    with h5py.File(path) as f:
        assert np.array_equal(f["t"][...], s.t)
        assert np.array_equal(f["accelerometers"][...], s.accelerometers)
        assert np.array_equal(f["bearing_loads"][...], s.bearing_loads.reshape(len(s.t), 10))
        assert np.array_equal(f["stiffness"][...], s.stiffness.reshape(-1, 25))
        assert np.array_equal(f["stiffness_t"][...], s.t[s.matrix_rows])
        assert list(f["accelerometers"].attrs["columns"]) == list(sim.accelerometer_names)
        assert list(f["accelerometers"].attrs["columns"]) == ["left_x", "left_y", "right_x",
                                                              "right_y"]
        assert set(f["accelerometers"].attrs["units"]) == {"m/s²"}
        assert list(f["bearing_loads"].attrs["columns"])[:3] == ["left.fx", "left.fy",
                                                                "left.fz"]
        assert list(f["bearing_loads"].attrs["units"])[:4] == ["N", "N", "N", "N·m"]
        assert list(f["stiffness"].attrs["units"])[:4] == ["N/m"] * 3 + ["N/rad"]
        assert f["accelerometers"].compression == "lzf" and f["accelerometers"].chunks
        assert list(f["accelerometers_column"].asstr()[...]) == list(sim.accelerometer_names)
        raw = sum(f[name].size * 8 for name in ("t", "stiffness_t", "accelerometers",
                                                "bearing_loads", "stiffness"))
        assert config_from_yaml(f.attrs["config_yaml"]) == case.config
        assert frequencies_from_yaml(f.attrs["config_yaml"]) == \
            sim.rotor.operating_frequencies(case.config.speed_rpm)
    assert os.path.getsize(path) <= 1.2 * raw


@pytest.mark.slow
def test_manifest_has_labels_parameters_and_indicators(local_run):
    table = pq.read_table(local_run / store.MANIFEST)
    assert table.num_rows == 8
    rows = table.to_pylist()
    cases = expand(read_study(local_run.parent / "study.yaml"))
    assert [r["id"] for r in rows] == [c.id for c in cases]
    for r, c in zip(rows, cases):
        assert r["status"] == "ok" and r["reason"] == "" and r["wall_time_s"] > 0.0
        for name, value in c.varied.items():
            assert r[name] == value
        spall = r["bearings.left.faults.outer_race.depth"] > 0.0
        assert r["fault"] == ("outer_race" if spall else "healthy")
        assert r["fault_bearing"] == ("left" if spall else "")
        if spall:
            # a ball of D_b = 7.94 mm drops D_b/2 − √(D_b²/4 − w²/4) = 31.6 µm into a 1 mm
            # spall: more than the 20 µm depth
            assert r["fault_width"] == 1.0e-3 and r["fault_depth"] == 2.0e-5
            assert r["fault_effective_depth"] == 2.0e-5
        else:
            assert r["fault_width"] is None or math.isnan(r["fault_width"])
        # the monitor's indicators of the faulty bearing's load-direction sensor: a spall
        # makes the band-passed signal impulsive (kurtosis > 5), a healthy bearing's is
        # Gaussian-like (3 ± 0.5)
        kurtosis = r["left_y.band_kurtosis"]
        assert kurtosis > 5.0 if spall else abs(kurtosis - 3.0) < 0.5, (r["id"], kurtosis)
        for sensor in ("left_x", "left_y", "right_x", "right_y"):
            for key in ("rms", "peak", "crest", "kurtosis", "bpfo_db", "bpfi_db", "bsf_db",
                        "ftf_db"):
                assert math.isfinite(r[f"{sensor}.{key}"]), (sensor, key)
            assert r[f"{sensor}.status"] in ("OK", "WARN", "ERROR")


def _case_mtimes(out: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in (out / store.CASES).iterdir()}


@pytest.mark.slow
def test_resume_after_the_driver_is_killed_computes_only_the_missing(local_run, tmp_path):
    out = tmp_path / "out"
    proc = subprocess.Popen([str(BIN / "spindle_dataset"), str(write_study(tmp_path)), "--out",
                             str(out), "--workers", "1"], stderr=subprocess.PIPE)
    workers = []
    try:
        def one_done():
            workers.extend(p.pid for p in psutil.Process(proc.pid).children(recursive=True)
                           if p.pid not in workers)
            return bool(list((out / store.CASES).glob("*.json"))) if out.exists() else False

        wait_until(one_done, "the first finished case")
        proc.kill()
    finally:
        proc.kill()
        proc.wait()
    wait_until(lambda: not any(alive(p) for p in workers), "the pool's workers to end", 30.0)
    done = _case_mtimes(out)
    finished = [n for n in done if n.endswith(".json")]
    assert 1 <= len(finished) < 8
    assert spindle_dataset.main([str(tmp_path / "study.yaml"), "--out", str(out), "--resume",
                                 "--workers", "2"]) == 0
    after = _case_mtimes(out)
    assert all(after[n] == done[n] for n in done if not n.startswith("."))  # not recomputed
    assert not [n for n in after if n.endswith(store.PARTIAL)]
    assert len([n for n in after if n.endswith(".json")]) == 8
    assert pq.read_table(out / store.MANIFEST).num_rows == 8
    a, b = arrays(local_run), arrays(out)
    assert a.keys() == b.keys()
    assert all(np.array_equal(a[c]["accelerometers"], b[c]["accelerometers"]) for c in a)


#: starts a command with SIGINT's disposition given: ``default``, or ``ignored`` as a
#: non-interactive shell starts a background job (``cmd &`` in a script, CI runners)
_WITH_SIGINT = ("import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_IGN if "
                "sys.argv[1] == 'ignored' else signal.SIG_DFL); "
                "os.execv(sys.argv[2], sys.argv[2:])")


def _driver(tmp_path: Path, out: Path, sigint: str = "default") -> subprocess.Popen:
    """spindle_dataset on the small study, one worker, stderr piped (text), started with
    SIGINT ``default`` or ``ignored``."""
    return subprocess.Popen([sys.executable, "-c", _WITH_SIGINT, sigint,
                             str(BIN / "spindle_dataset"), str(write_study(tmp_path)), "--out",
                             str(out), "--workers", "1"], stderr=subprocess.PIPE, text=True)


def _first_case_done(out: Path) -> None:
    wait_until(lambda: out.exists() and bool(list((out / store.CASES).glob("*.json"))),
               "the first finished case")


@pytest.mark.slow
def test_a_killed_worker_stops_the_study_and_resume_finishes_it(tmp_path):
    out = tmp_path / "out"
    proc = _driver(tmp_path, out)
    try:
        _first_case_done(out)
        pool = [p for p in psutil.Process(proc.pid).children()
                if "resource_tracker" not in " ".join(p.cmdline())]
        assert len(pool) == 1
        pool[0].kill()
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 1, err
    assert err.strip().splitlines()[-1].startswith("spindle_dataset: error: a worker process "
                                                   "died"), err
    assert "Traceback" not in err
    assert spindle_dataset.main([str(tmp_path / "study.yaml"), "--out", str(out), "--resume",
                                 "--workers", "2"]) == 0
    assert pq.read_table(out / store.MANIFEST).num_rows == 8


@pytest.mark.slow
def test_resume_reports_what_was_done_before(local_run, capsys):
    folder = local_run.parent
    assert spindle_dataset.main([str(folder / "study.yaml"), "--out", str(local_run),
                                 "--resume"]) == 0
    assert "0 computed (0 ok, 0 failed), 8 done before, 0 missing" in capsys.readouterr().out


@pytest.mark.parametrize("sigint", ["default", "ignored"])
@pytest.mark.slow
def test_sigint_stops_keeping_the_finished_cases(tmp_path, sigint):
    """Ctrl-C after the first case: exit 130, the finished cases in the manifest, nothing half
    written, the workers gone; also when the study was started with SIGINT ignored."""
    out = tmp_path / "out"
    proc = _driver(tmp_path, out, sigint)
    try:
        _first_case_done(out)
        workers = [p.pid for p in psutil.Process(proc.pid).children(recursive=True)]
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "Traceback" not in err, err
    wait_until(lambda: not any(alive(p) for p in workers), "the pool's workers to end", 30.0)
    records = store.read_records(out)
    rows = pq.read_table(out / store.MANIFEST).to_pylist()
    assert 1 <= len(rows) < 8 and {r["id"] for r in rows} == set(records)
    assert not list((out / store.CASES).glob(f".*{store.PARTIAL}"))


@pytest.mark.ros
@pytest.mark.slow
def test_a_diverging_case_is_recorded_and_mcap_cases_replay(tmp_path):
    """Two cases, MCAP files: the one with a tiny divergence bound fails with its reason, the
    other is a recording that the log reader takes (the simulator's arrays, the
    configuration) and that mcap_player replays to the end. The default analysis records each
    accelerometer's RMS, peak, crest factor and kurtosis (their definitions, computed here
    from the recording) and nothing of the envelope analysis."""
    from rotor_bearing_sim.logs import McapLog

    doc = {"duration": 0.3, "signals": ["accelerometers", "pose"],
           "fixed": {"simulation.initial_state": "zero"},
           "vary": {"simulation.max_ball_deformation": [1e-4, 1e-12]}}
    study = parse_study(doc, "study")
    cases = expand(study)
    summary = build(study, cases, str(tmp_path / "out"), "mcap", workers=1)
    assert (summary.ok, summary.failed) == (1, 1)
    records = store.read_records(tmp_path / "out")
    failed = records[cases[1].id]
    assert failed["status"] == "failed" and "diverged" in failed["reason"]
    assert failed["file"] == ""
    path = tmp_path / "out" / records[cases[0].id]["file"]
    sim = Simulator(cases[0].config)
    s = sim.run(round(0.3 * sim.sample_rate))
    log = McapLog(path)
    acc = log.array("accelerometers")
    assert acc.columns == ("t", *sim.accelerometer_names)
    assert np.array_equal(acc.data, np.column_stack([s.t, s.accelerometers]))
    assert np.array_equal(log.array("mass_center/pose").data, np.column_stack([s.t, s.q]))
    assert log.configs()[0][1] == cases[0].config
    ok = records[cases[0].id]
    for i, name in enumerate(sim.accelerometer_names):
        x = acc.data[:, 1 + i]
        rms, peak = np.sqrt(np.mean(x ** 2)), np.max(np.abs(x))
        d = x - x.mean()
        assert ok[f"{name}.rms"] == pytest.approx(rms, rel=1e-12)
        assert ok[f"{name}.peak"] == pytest.approx(peak, rel=1e-12)
        assert ok[f"{name}.crest"] == pytest.approx(peak / rms, rel=1e-12)
        assert ok[f"{name}.kurtosis"] == pytest.approx(np.mean(d ** 4) / np.mean(d ** 2) ** 2,
                                                       rel=1e-9)
        assert f"{name}.status" not in ok and f"{name}.bpfo_db" not in ok
    play = subprocess.run([str(BIN / "mcap_player"), "--ros-args", "-p", f"input:={path}",
                           "-p", "rate:=10.0"], capture_output=True, text=True, timeout=120)
    assert play.returncode == 0, play.stderr


def test_cdr_encoding_is_what_rclpy_reads():
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import Float64MultiArray, String

    from rotor_bearing_sim.dataset.mcap_case import sample_array_cdr, string_cdr

    rows = np.random.default_rng(1).normal(size=(7, 3))
    for columns in ("t,a,b", "t,left_x,right_y"):
        msg = deserialize_message(sample_array_cdr(columns, rows), Float64MultiArray)
        assert [(d.label, d.size, d.stride) for d in msg.layout.dim] == [
            ("sample", 7, 21), (columns, 3, 3)]
        assert msg.layout.data_offset == 0 and np.array_equal(msg.data, rows.ravel())
    for text in ("", "a", "spindle_sim:\n  ros__parameters: {}\n", "é"):
        assert deserialize_message(string_cdr(text), String).data == text


BAD_STUDIES = [
    ({"signals": ["accelerometers"]}, "duration: missing"),
    ({"duration": -1.0}, "duration = -1.0"),
    ({"duration": 0.5, "colour": "red"}, "colour: unknown key"),
    ({"duration": 0.5, "signals": ["accelerometers", "sound"]}, "signals[1] = 'sound'"),
    ({"duration": 0.5, "analysis": "kurtogram"}, "analysis = 'kurtogram'"),
    ({"duration": 0.5, "fixed": {"speed_rmp": 3.0}}, "fixed.speed_rmp: unknown parameter"),
    ({"duration": 0.5, "vary": {"speed_rpm": [1000.0, -5.0]}}, "vary.speed_rpm[1]"),
    ({"duration": 0.5, "vary": {"speed_rpm": 1000.0}}, "vary.speed_rpm = 1000.0"),
    ({"duration": 0.5, "vary": {"bearings.middle.preload": [1.0]}},
     "vary.bearings.middle.preload[0]: unknown parameter"),
    ({"duration": 0.5, "random": {"count": 2, "ranges": {"speed_rpm": [5.0]}}},
     "random.ranges.speed_rpm = [5.0]"),
    ({"duration": 0.5, "random": {"count": 0, "ranges": {"speed_rpm": [1.0, 5.0]}}},
     "random.count = 0"),
    ({"duration": 0.5, "random": {"count": 2, "ranges": {"model.contact_model": ["a", "b"]}}},
     "random.ranges.model.contact_model"),
    ({"duration": 0.5, "sample_rate": 0.0}, "sample_rate: parameter 'simulation.sample_rate'"),
    ({"duration": 0.5, "base": "no_such_spindle"}, "base: no shipped configuration"),
    ({"duration": 0.5, "sample_rate": 1e4, "fixed": {"simulation.sample_rate": 2e4}},
     "sample_rate: also given as fixed.simulation.sample_rate"),
    ({"duration": 0.5, "vary": {"speed_rpm": [1.0]}, "random": {
        "ranges": {"speed_rpm": [1.0, 2.0]}}}, "random.ranges.speed_rpm: also in vary"),
    ({"duration": 0.5, "vary": {"bearings.left.faults.ball.index": [1, 17]}},
     "case 1 (bearings.left.faults.ball.index=17)"),
    ({"duration": 0.5, "fixed": {"stiffness_decimation": 0}, "signals": ["stiffness"]},
     "signals: stiffness needs stiffness_decimation"),
]


@pytest.mark.parametrize("doc, field", BAD_STUDIES, ids=[b[1][:40] for b in BAD_STUDIES])
def test_a_bad_study_is_one_line_naming_the_field(doc, field):
    with pytest.raises(StudyError) as err:
        expand(parse_study(doc, "study file 'x.yaml'"), "study file 'x.yaml'")
    message = str(err.value)
    assert "\n" not in message and field in message and message.startswith("study file"), \
        message


@pytest.mark.slow
def test_a_bad_study_file_exits_2_before_any_case_runs(tmp_path):
    bad = write_study(tmp_path, {**STUDY, "vary": {"speed_rpm": [1000.0, "fast"]}})
    res = subprocess.run([str(BIN / "spindle_dataset"), str(bad), "--out",
                          str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and res.stderr.count("\n") == 1, res.stderr
    assert "vary.speed_rpm[1]" in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_study_json_of_another_study_refuses_resume(local_run, tmp_path):
    other = write_study(tmp_path, {**STUDY, "duration": 0.25})
    assert spindle_dataset.main([str(other), "--out", str(local_run), "--resume"]) == 2
    assert spindle_dataset.main([str(other), "--out", str(local_run)]) == 2
    assert json.loads((local_run / store.STUDY).read_text())["study"]["duration"] == 0.5
