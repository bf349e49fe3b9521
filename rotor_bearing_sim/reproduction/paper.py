"""The paper's numbers, typed once: tables, values read off or quoted with the figures, the cases
of its studies (Section 3), and the tolerances within which the reproduction counts as agreeing.

Paper: :data:`CITATION` (cited in full in ``docs/conventions.md``). SI units, Hz.
"""
from __future__ import annotations

from dataclasses import dataclass

CITATION = ("F. M. A. El-Saeidy, \"Time-varying total stiffness matrix of a rigid machine "
            "spindle-angular contact ball bearings assembly: Theory and analytical/experimental "
            "verifications\", Shock and Vibration 18 (2011) 641–670")


# --- Tables 8-10: natural frequencies of the grinding spindle (Table 6, 100 N preload) ---------
@dataclass(frozen=True)
class TableColumn:
    """One Damro-1 column of Tables 8-10: ``frequencies_hz`` ascending (axial, bounce ×2,
    rock ×2; at speed each pair backward then forward)."""

    table: str
    coupling: str  # 'full' (K^cg) or 'diagonal' (K_inc)
    speed_rpm: float
    frequencies_hz: tuple[float, float, float, float, float]


TABLES = (
    TableColumn("8", "full", 0.0, (431.719, 1012.767, 1012.767, 1561.536, 1561.536)),
    TableColumn("9", "full", 1000.0, (431.719, 1012.693, 1012.841, 1560.902, 1562.171)),
    TableColumn("10", "diagonal", 0.0, (431.719, 1083.251, 1083.251, 1513.493, 1513.493)),
    TableColumn("10", "diagonal", 1000.0, (431.719, 1083.251, 1083.251, 1512.785, 1514.201)),
)


def table_column(coupling: str, speed_rpm: float) -> TableColumn:
    """The column of Tables 8-10 for a coupling ('full', 'diagonal') and speed (0, 1000 rpm)."""
    for column in TABLES:
        if column.coupling == coupling and column.speed_rpm == speed_rpm:
            return column
    raise KeyError(f"no paper table for coupling {coupling!r} at {speed_rpm:g} rpm")


#: Table 8, *Exact* column (Eq 68, zero speed): axial, bounce, rock (Hz)
TABLE_8_EXACT = (431.719, 1012.767, 1561.536)
#: the experiment of Refs [16, 51] at 1000 rpm, 100 N preload (Table 9), Hz
EXPERIMENT_1000_RPM = {"bounce": 1050.0, "rock": 1590.0}
#: the paper's errors against that experiment, (experimental − model)/experimental (%):
#: Table 9 (full K^cg) and Table 10 (K_inc), lower mode of each pair
PAPER_EXPERIMENT_ERRORS = {("9", "bounce"): 3.553, ("9", "rock"): 1.830,
                           ("10", "bounce"): -3.167, ("10", "rock"): 4.856}
#: tolerance on every frequency of Tables 8-10 (%): with Eq 23 as printed ('paper') and with
#: the consistent preload equation (Nb·P·sin α_p, the default)
TABLE_TOLERANCE_PCT = {"paper": 0.5, "consistent": 1.5}
#: tolerance on the gyroscopic splits f^F − f^B at 1000 rpm (%)
SPLIT_TOLERANCE_PCT = 10.0

# --- Fig 6 (Section 3.2): the Table 3 bearing held at e_y = −0.061 mm --------------------------
FIG6_DISPLACEMENT = (0.0, -0.061e-3, 0.0, 0.0, 0.0)  # q^b (m, rad)
FIG6_PERIOD = 0.00433  # s, read off the figure
FIG6_FREQUENCY = 230.947  # Hz, as the paper quotes 1/period
FIG6_F_O = 230.625  # Hz, f_o = Nb f_c
FIG6_F_C = 25.625  # Hz
FIG6_PERIOD_TOLERANCE_PCT = 3.0

# --- Fig 7 / Table 5 (Section 3.3.1): unbalanced rotor on SKF 6002 bearings (Table 4) ----------
FIG7_F_S = 33.333  # Hz (Table 5)
FIG7_F_O = 119.617  # Hz (Table 5)
FIG7_AMPLITUDE = 0.035e-6  # m, the dominant f_s line of Fig 7
FIG7_TIWARI_AMPLITUDE = 0.0325e-6  # m, Tiwari [50] Fig 19
FIG7_AMPLITUDE_TOLERANCE_PCT = 20.0
#: Table 5: line → (seen in the paper's Fig 7, seen in Tiwari's Fig 19); None = not listed
TABLE_5 = {"f_o-3f_s": (True, False), "f_s": (True, True), "f_o-2f_s": (True, True),
           "2f_s": (True, None), "f_o-f_s": (True, True), "3f_s": (True, True),
           "f_o": (True, True), "f_o+f_s": (True, True), "f_o+2f_s": (True, True)}

# --- Figs 9-13 (Section 3.4.2): the grinding spindle's responses -------------------------------
RESPONSE_RPM = 300.0
RESPONSE_PRELOAD = 70.0  # N
RESPONSE_DAMPING = 40.0  # N·s/m per ball contact, C_v
ECCENTRICITY = 18e-6  # m, μa = μb
ROTOR_WEIGHT = 54.0  # N, "gravity load of its own weight"
BELT_FORCE = 203.0  # N at the mass centre (Figs 9-11) ...
BELT_ANGLE_DEG = 9.87  # ... at this angle to +X_s, towards +Y_s
RESPONSE_BALL_COUNTS = (5, 16)
CUTTING_FORCE = (50.0, 0.0, 0.0, 0.0, 0.0)  # N at the cutting nose, +X_s (Figs 12-13)
CUTTING_FIGURES = {5: 12, 16: 13}  # ball count → figure
FIG11_RATIO = 0.132  # f_o amplitude of K35 with K_inc dynamics / with K^cg
FIG11_RATIO_TOLERANCE = 0.25  # relative
FIG12_AXIAL = 279.84  # Hz, f^a of Fig 12(b)
FIG12_AXIAL_TOLERANCE_PCT = 2.0
