"""The twin's ``std_msgs/msg/Float64MultiArray`` layouts (see the README's topic table;
:mod:`rotor_bearing_sim.logs` reads them back from a recording).

- sample arrays: ``layout.dim[0]`` label ``sample``, size = rows, stride = rows·columns;
  ``layout.dim[1]`` label = the comma-joined column names, size = stride = columns; data
  row-major, one row per output sample.
- matrices: one matrix per message, both dims labelled with the DOF names.

Packing copies the numpy block once into an ``array.array('d')`` (no per-element Python work);
:func:`unpack` is a zero-copy view for subscribers.
"""
from __future__ import annotations

import array
import numpy as np
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

SAMPLE_LABEL = "sample"


def _message(labels: tuple[str, str], block: np.ndarray) -> Float64MultiArray:
    rows, cols = block.shape
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=labels[0], size=rows, stride=rows * cols),
                      MultiArrayDimension(label=labels[1], size=cols, stride=cols)]
    msg.data = array.array("d", np.ascontiguousarray(block, dtype=np.float64).tobytes())
    return msg


def sample_array(columns: str, rows: np.ndarray) -> Float64MultiArray:
    """``rows`` (n × columns) as a sample array; ``columns`` is the comma-joined label."""
    return _message((SAMPLE_LABEL, columns), rows)


def matrix_array(labels: str, matrix: np.ndarray) -> Float64MultiArray:
    """A square matrix with both dims labelled ``labels`` (comma-joined)."""
    return _message((labels, labels), matrix)


def unpack(msg: Float64MultiArray) -> tuple[tuple[str, ...], tuple[str, ...], np.ndarray]:
    """(dim[0] labels, dim[1] labels, rows × columns view of the data) of either layout."""
    d0, d1 = msg.layout.dim
    data = np.frombuffer(msg.data, dtype=np.float64)[msg.layout.data_offset:]
    return (tuple(d0.label.split(",")), tuple(d1.label.split(",")),
            data.reshape(d0.size, d1.size))
