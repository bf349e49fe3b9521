"""rotor_bearing_sim.monitoring on three real records of the CWRU bearing data set (drive-end
SKF 6205, 0 hp): the analysis, with the same settings for every file and the band chosen by the
Fast Kurtogram, finds BPFO in the outer-race record 130, BPFI in the inner-race record 105
(≥ 10 dB above the floor, within 1 % of CWRU's multiples of f_s), and nothing in the normal
record 97 (sampled at 48 kHz); in each whole record and in each of its halves."""
import pytest
from real_data import CWRU, CWRU_ORDERS, needs_cwru
from scipy.io import loadmat

from rotor_bearing_sim.frequencies import CharacteristicFrequencies
from rotor_bearing_sim.monitoring import Thresholds, analyse

pytestmark = needs_cwru


def record(number: int):
    """Drive-end signal (g), sampling rate (Hz, from CWRU's README) and fault frequencies."""
    data = loadmat(CWRU / f"{number}.mat")
    key = f"X{number:03d}"
    f_s = float(data[f"{key}RPM"].item()) / 60.0
    freqs = CharacteristicFrequencies(f_s, CWRU_ORDERS["ftf"] * f_s,
                                      CWRU_ORDERS["bpfo"] * f_s, CWRU_ORDERS["bpfi"] * f_s,
                                      CWRU_ORDERS["bsf"] * f_s)
    return data[f"{key}_DE_time"][:, 0], 48000.0 if number == 97 else 12000.0, freqs


PARTS = {"whole": (0.0, 1.0), "first half": (0.0, 0.5), "second half": (0.5, 1.0)}


def part_of(x, part):
    lo, hi = PARTS[part]
    return x[int(lo * x.size):int(hi * x.size)]


@pytest.mark.parametrize("part", PARTS)
@pytest.mark.parametrize("number, fault", [(130, "bpfo"), (105, "bpfi")])
def test_fault_found(number, fault, part):
    x, fs, freqs = record(number)
    result = analyse(part_of(x, part), fs, freqs)
    level = result.levels[fault]
    assert level.level_db >= 10.0
    assert level.peak_hz == pytest.approx(getattr(freqs, fault), rel=0.01)
    assert result.assessment.fault == fault and result.assessment.status != "OK"
    lo, hi = result.band_hz
    assert hi - lo >= 3 * freqs.bpfi + freqs.f_s  # the envelope holds every fault band


@pytest.mark.parametrize("part", PARTS)
def test_normal_record_raises_no_alarm(part):
    x, fs, freqs = record(97)
    result = analyse(part_of(x, part), fs, freqs)
    warn = Thresholds().warn_db
    assert all(level.level_db < warn for level in result.levels.values()), result.levels
    assert result.assessment.status == "OK"
