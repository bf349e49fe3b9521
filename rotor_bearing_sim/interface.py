"""The twin's topic contract, written once: topic names, message types, column labels and the
``std_msgs/msg/Float64MultiArray`` layouts, with the functions that build and parse them.

Imported by the twin node, the recorder's defaults, the log reader, ``spindle_fft`` and the
tests. Importing it pulls in neither rclpy nor numba; building a message imports ``std_msgs``
then, and parsing works on any message object with ``layout`` and ``data`` (rclpy's or a CDR
decoder's).

- sample arrays: ``layout.dim[0]`` label ``sample``, size = rows, stride = rows·columns;
  ``layout.dim[1]`` label = the comma-joined column names, size = stride = columns; data
  row-major, one row per output sample; column ``t`` is simulation time in s.
- matrices: one matrix per message, both dims labelled with the DOF names.
"""
from __future__ import annotations

import array

import numpy as np

from .config import DOF_NAMES, LOAD_NAMES

# --- topics (relative names: namespaces and remapping apply) ---------------------------------
POSE = "mass_center/pose"
ACCELERATION = "mass_center/acceleration"
BEARING_LOADS = "bearing_loads"
STIFFNESS_SAMPLES = "stiffness/samples"
ACCELEROMETERS = "accelerometers"
STIFFNESS = "stiffness"
DAMPING = "damping"
POSE_STAMPED = "mass_center/pose_stamped"
CONFIG = "spindle_config"
CUTTING_FORCE = "cutting_force"
DIAGNOSTICS = "/diagnostics"
CLOCK = "/clock"

#: sample-array topics (every output sample, in order)
SAMPLE_TOPICS = (POSE, ACCELERATION, BEARING_LOADS, STIFFNESS_SAMPLES, ACCELEROMETERS)
#: matrix topics (the latest K^cg, D^cg)
MATRIX_TOPICS = (STIFFNESS, DAMPING)
#: everything the twin publishes or takes, as a recorder records it by default
TWIN_TOPICS = (POSE, ACCELERATION, POSE_STAMPED, BEARING_LOADS, STIFFNESS, STIFFNESS_SAMPLES,
               DAMPING, ACCELEROMETERS, CUTTING_FORCE, CONFIG, DIAGNOSTICS, CLOCK)
#: the suffix of a matrix topic's series in the sample layout (``stiffness/samples``)
SAMPLES_SUFFIX = "samples"

# --- message types ---------------------------------------------------------------------------
ARRAY_TYPE = "std_msgs/msg/Float64MultiArray"
STRING_TYPE = "std_msgs/msg/String"

# --- column labels ---------------------------------------------------------------------------
SAMPLE_LABEL = "sample"
MATRIX_LABELS = ",".join(DOF_NAMES)
POSE_COLUMNS = "t," + MATRIX_LABELS
ACCELERATION_COLUMNS = "t," + ",".join("dd" + n for n in DOF_NAMES)


def stiffness_column(row: str, col: str) -> str:
    """Column label of K^cg element (row, col) in ``stiffness/samples``: 'k35' for K_35 (1-based
    in q order)."""
    return f"k{DOF_NAMES.index(row) + 1}{DOF_NAMES.index(col) + 1}"


STIFFNESS_COLUMNS = "t," + ",".join(stiffness_column(r, c) for r in DOF_NAMES for c in DOF_NAMES)

# --- units (SI) ------------------------------------------------------------------------------
DOF_UNITS = {"x": "m", "y": "m", "z": "m", "theta_x": "rad", "theta_y": "rad"}
LOAD_UNITS = {"fx": "N", "fy": "N", "fz": "N", "mx": "N·m", "my": "N·m"}
#: unit of a matrix element by (row is a rotation, column is a rotation)
_MATRIX_UNITS = {
    STIFFNESS: {(False, False): "N/m", (False, True): "N/rad", (True, False): "N·m/m",
                (True, True): "N·m/rad"},
    DAMPING: {(False, False): "N·s/m", (False, True): "N·s/rad", (True, False): "N·m·s/m",
              (True, True): "N·m·s/rad"},
}


def matrix_unit(matrix: str, row: str, col: str) -> str:
    """Unit of element (row, col) (DOF names) of ``STIFFNESS`` or ``DAMPING``."""
    return _MATRIX_UNITS[matrix][(row.startswith("theta"), col.startswith("theta"))]


def column_unit(column: str) -> str:
    """Unit of a column of the sample arrays ('' if unknown): t s, the DOFs m or rad, their
    accelerations (dd…) per s², bearing loads N or N·m, K^cg elements (k35) as in
    :func:`matrix_unit`."""
    if column == "t":
        return "s"
    if column in DOF_UNITS:
        return DOF_UNITS[column]
    if column.startswith("dd") and column[2:] in DOF_UNITS:
        return DOF_UNITS[column[2:]] + "/s²"
    if len(column) == 3 and column[0] == "k" and all(c in "12345" for c in column[1:]):
        return matrix_unit(STIFFNESS, DOF_NAMES[int(column[1]) - 1], DOF_NAMES[int(column[2]) - 1])
    return LOAD_UNITS.get(column.rsplit(".", 1)[-1], "") if "." in column else ""


def accelerometer_columns(names) -> str:
    """``t,<sensor>,…`` for each housing accelerometer name, in order (readings in m/s²)."""
    return "t," + ",".join(names)


#: unit of every sensor column of ``ACCELEROMETERS``
ACCELEROMETER_UNIT = "m/s²"


def bearing_load_columns(names) -> str:
    """``t,<name>.fx,…,<name>.my`` for each bearing name, in order."""
    return "t," + ",".join(f"{b}.{f}" for b in names for f in LOAD_NAMES)


def labels(dim) -> tuple[str, ...]:
    """The comma-separated names of a ``MultiArrayDimension`` label."""
    return tuple(s.strip() for s in dim.label.split(","))


# --- building and parsing --------------------------------------------------------------------
def _message(dim_labels: tuple[str, str], block: np.ndarray):
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension

    rows, cols = block.shape
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=dim_labels[0], size=rows, stride=rows * cols),
                      MultiArrayDimension(label=dim_labels[1], size=cols, stride=cols)]
    msg.data = array.array("d", np.ascontiguousarray(block, dtype=np.float64).tobytes())
    return msg


def sample_array(columns: str, rows: np.ndarray):
    """``rows`` (n × columns) as a sample array; ``columns`` is the comma-joined label. The
    block is copied once into an ``array.array('d')`` (no per-element Python work)."""
    return _message((SAMPLE_LABEL, columns), rows)


def matrix_array(dim_labels: str, matrix: np.ndarray):
    """A square matrix with both dims labelled ``dim_labels`` (comma-joined)."""
    return _message((dim_labels, dim_labels), matrix)


class SampleArray:
    """One sample-array message of ``columns`` (comma-joined), refilled for every publication:
    no message objects per publication and one copy of the samples (rclpy copies a message
    when publishing it, so it can be refilled right after)."""

    def __init__(self, columns: str):
        self.columns = len(columns.split(","))
        self.message = _message((SAMPLE_LABEL, columns), np.empty((0, self.columns)))

    def fill(self, parts):
        """The message holding the rows of ``parts``, one after the other: pairs of times
        (n) and the other columns (anything reshaping to n × (columns − 1))."""
        rows = sum(t.size for t, _ in parts)
        size = rows * self.columns
        data = self.message.data
        if len(data) > size:
            del data[size:]
        elif len(data) < size:
            data.frombytes(bytes(8 * (size - len(data))))
        block = np.frombuffer(data, dtype=np.float64).reshape(rows, self.columns)
        start = 0
        for t, values in parts:
            end = start + t.size
            block[start:end, 0] = t
            block[start:end, 1:] = values.reshape(t.size, self.columns - 1)
            start = end
        del block  # releases the buffer, so the next fill can resize it
        dim = self.message.layout.dim[0]
        dim.size, dim.stride = rows, size
        return self.message


class MatrixArray:
    """One matrix message (both dims labelled ``dim_labels``, comma-joined), refilled for every
    publication as :class:`SampleArray`."""

    def __init__(self, dim_labels: str, size: int):
        self.message = matrix_array(dim_labels, np.zeros((size, size)))

    def fill(self, matrix: np.ndarray):
        """The message holding ``matrix`` (size × size)."""
        np.frombuffer(self.message.data, dtype=np.float64)[:] = np.ravel(matrix)
        return self.message


def unpack(msg) -> tuple[tuple[str, ...], tuple[str, ...], np.ndarray]:
    """(dim[0] labels, dim[1] labels, rows × columns view of the data) of either layout."""
    d0, d1 = msg.layout.dim
    data = np.asarray(msg.data, dtype=np.float64)[msg.layout.data_offset:]
    return labels(d0), labels(d1), data.reshape(d0.size, d1.size)
