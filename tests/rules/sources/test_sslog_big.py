"""A 1 GB log is indexed in bounded memory: the index follows the match, not the file.

The log is a block of a synthetic match (four cameras, a tracker, the referee: realistic
records) repeated with fresh receive times until it passes 1 GiB, written in a few seconds.
The reader runs in a subprocess that reports its resident memory before opening the log
and its peak (``resource.getrusage``) after, for the file with its index record
and for the same file scanned record by record. Marked ``big`` (``-m "not big"`` skips it
locally); CI runs it. The file is deleted afterwards.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from rolecall.rules.sources.synth import Synth, records

from tests.conftest import ROOT

pytestmark = pytest.mark.big

GIB = 1 << 30
MEMORY_BOUND_MB = 64
"""Peak memory the indexing may add, whatever the file's size (1/16 of this file)."""

PROBE = """
import json, os, resource, sys, time
import rolecall.rules.sources as s
def peak(): return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
def now():  # resident memory at this moment (Linux); the peak elsewhere
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except OSError:
        return peak()
base = now()
t0, c0 = time.perf_counter(), time.process_time()
log = s.MatchLog.open(sys.argv[1])
elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
frames = sum(1 for _ in log.frames(start=log.duration / 2, end=log.duration / 2 + 10))
print(json.dumps({"base_mb": base, "peak_mb": peak(), "seconds": elapsed, "cpu": cpu,
                  "frames": frames,
                  "records": sum(log.index.counts.values()), "indexed": log.index.used_index_record,
                  "duration": log.duration, "problems": [str(p) for p in log.problems],
                  "referee_states": len(log.index.referee)}))
"""


def write_big_log(path: Path, *, size: int = GIB, index: bool = True) -> int:
    """A block of synthetic records repeated, times shifted, past ``size`` bytes."""
    block_s = 20.0
    recs = list(records(Synth(duration=block_s, tracker=True)))
    heads = bytearray()
    offsets_in_block = []
    for ts, mtype, payload in recs:
        offsets_in_block.append(len(heads))
        heads += np.array([ts], ">i8").tobytes() + np.array([mtype, len(payload)], ">i4").tobytes()
        heads += payload
    block = np.frombuffer(bytes(heads), dtype=np.uint8).copy()
    offs = np.array(offsets_in_block, dtype=np.int64)
    ts0 = np.array([r[0] for r in recs], dtype=np.int64)
    cols = np.arange(8)
    n_blocks = size // len(block) + 1
    all_offsets = []
    with open(path, "wb") as fh:
        fh.write(b"SSL_LOG_FILE" + (1).to_bytes(4, "big"))
        pos = 16
        for b in range(n_blocks):
            stamps = (ts0 + round(b * block_s * 1e9)).astype(">i8").view(np.uint8).reshape(-1, 8)
            block[offs[:, None] + cols] = stamps
            fh.write(block.tobytes())
            if index:
                all_offsets.append(offs + pos)
            pos += len(block)
        if index:
            offsets = np.concatenate(all_offsets)
            body = offsets.astype(">i8").tobytes()
            length = 16 + len(body) + 15
            head = np.array([0], ">i8").tobytes() + np.array([6, len(body) + 15], ">i4").tobytes()
            fh.write(head)
            fh.write(body + length.to_bytes(8, "big") + b"INDEXED")
    return len(recs) * n_blocks


@pytest.fixture(scope="module")
def big_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("big") / "big.log"
    try:
        write_big_log(path)
        yield path  # type: ignore[misc]
    finally:
        path.unlink(missing_ok=True)


def probe(path: Path) -> dict[str, object]:
    """Runs PROBE in a fresh interpreter and returns what it measured.

    Linux carries a process's peak memory (``ru_maxrss``) over ``exec`` from the process that
    started it, so a direct child of this (large) test process would start with this
    process's peak. A shell in between, which forks the interpreter rather than exec'ing it
    (the ``; exit`` sees to that), gives the probe a peak of its own.
    """
    if not Path("/bin/sh").exists():
        pytest.skip("needs /bin/sh to start the probe with a fresh peak-memory count")
    r = subprocess.run(
        ["/bin/sh", "-c", '"$0" -c "$1" "$2"; exit $?', sys.executable, PROBE, str(path)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)  # type: ignore[no-any-return]


def test_a_1gb_log_with_its_index_record_is_indexed_in_bounded_memory(big_log: Path) -> None:
    size = big_log.stat().st_size
    assert size > GIB
    out = probe(big_log)
    print(
        f"\n1 GiB log ({size / 1e9:.2f} GB, {out['records']} records), index record: "
        f"{out['seconds']:.1f} s ({out['cpu']:.1f} s cpu), "
        f"peak +{out['peak_mb'] - out['base_mb']:.0f} MB"  # type: ignore[operator]
    )
    assert out["indexed"] is True and out["problems"] == []
    assert out["peak_mb"] - out["base_mb"] < MEMORY_BOUND_MB  # type: ignore[operator]
    assert out["frames"] == 601
    assert out["duration"] > 3600  # hours of play: the block repeats with fresh times


def test_a_1gb_log_scanned_record_by_record_is_bounded_too(big_log: Path) -> None:
    # Cut the index record off (the same bytes, no index): the reader walks every record.
    with open(big_log, "rb") as fh:
        fh.seek(-15, os.SEEK_END)
        length = int.from_bytes(fh.read(8), "big")
    os.truncate(big_log, big_log.stat().st_size - length)
    out = probe(big_log)
    print(
        f"\n1 GiB log scanned: {out['seconds']:.1f} s ({out['cpu']:.1f} s cpu), "
        f"peak +{out['peak_mb'] - out['base_mb']:.0f} MB"  # type: ignore[operator]
    )
    assert out["indexed"] is False and out["problems"] == []
    assert out["peak_mb"] - out["base_mb"] < MEMORY_BOUND_MB  # type: ignore[operator]
    assert out["frames"] == 601
