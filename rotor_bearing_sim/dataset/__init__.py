"""Labelled vibration datasets (no ROS): a study file (:mod:`.study`) expands into cases
(:mod:`.cases`: a grid × random draws of configuration parameters, each case seeded from the
study), each run by :mod:`.runner` (the twin's dynamics, the monitor library's indicators, the
fault labels) on a local process pool or a Dask cluster (:mod:`.schedulers`) into a directory
of per-case files and a manifest (:mod:`.store`, :mod:`.mcap_case`), by :func:`.build.build`.
Needs the ``dataset`` extra (h5py, pyarrow; dask[distributed] for a cluster)."""
