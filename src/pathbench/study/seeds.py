"""Seeds of the runs of a study, independent of job order and worker count."""

from __future__ import annotations

import zlib

import numpy as np

__all__ = ["label_key", "job_seed"]


def label_key(label: str) -> int:
    """A stable 32-bit key of a label (CRC-32 of its UTF-8 bytes; never Python's ``hash``)."""
    return zlib.crc32(label.encode("utf-8"))


def job_seed(base_seed: int, problem: str, algorithm: str, run: int) -> int:
    """The seed of one run: a 63-bit integer drawn from a spawned ``SeedSequence``.

    The spawn key is (problem label, algorithm label, run), so a run keeps its
    seed when labels are added, removed or reordered, and when the number of
    runs grows. 63 bits keep the value inside SQLite's signed integers.
    """
    sequence = np.random.SeedSequence(
        int(base_seed), spawn_key=(label_key(problem), label_key(algorithm), int(run))
    )
    return int(sequence.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))
