"""A steady stenosis sweep on a Dask cluster: one task per chunk of cases,
results gathered to a CSV file, with a progress bar.

    python python/examples/dask_sweep.py [--cases N] [--chunk C] [--workers W]
        [--scheduler ADDRESS] [--out DIR] [--no-check]

Without --scheduler it starts a LocalCluster of W workers (default 2, one
thread each) on this machine; with --scheduler tcp://host:8786 the same
script runs on a real cluster (bloodflow1d installed on its workers). Tasks
carry the cases' parameters (plain tuples); each worker builds its chunk's
solvers and solves them with bloodflow1d.sweep_steady on one thread (warm
starts and the kept sparsity analysis within the chunk).

Unless --no-check, the same cases are solved by one serial sweep in this
process (one thread, the same chunks) and compared. Prints key=value lines: cases, chunks,
workers, failures, wall_s (from submitting the tasks to the gathered
results), serial_wall_s (building and solving the cases in this process),
max_rel_difference, equal_to_serial.
"""

import argparse
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from dask.distributed import Client, LocalCluster, progress  # noqa: E402

import bloodflow1d as bf  # noqa: E402
from stenosis_cases import grid, spec  # noqa: E402

COLUMNS = ["severity", "stretch", "velocity", "p_inlet", "p_outlet", "iterations", "error"]


def solve_chunk(params):
    """One task: the rows (parameters, p(0), p(L), iterations, error) of a
    chunk of cases. Runs on a worker."""
    result = bf.sweep_steady([spec(*p) for p in params], fractions=[0.0, 1.0], threads=1,
                             chunk=len(params))
    rows = []
    for i, p in enumerate(params):
        e = result.errors[i]
        rows.append((*p, float(result.pressure[i, 0]), float(result.pressure[i, 1]),
                     int(result.iterations[i]), None if e is None else str(e)))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=400, help="number of cases (default 400)")
    ap.add_argument("--chunk", type=int, default=50, help="cases per task (default 50)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster)")
    ap.add_argument("--out", default="out/dask_sweep", help="output folder")
    ap.add_argument("--no-check", action="store_true", help="skip the serial comparison")
    o = ap.parse_args()
    if o.cases < 1 or o.chunk < 1 or o.workers < 1:
        ap.error("--cases, --chunk and --workers must be at least 1")

    params = grid(o.cases)
    chunks = bf.chunks(params, o.chunk)
    here = str(pathlib.Path(__file__).resolve().parent)
    if o.scheduler:
        client, cluster = Client(o.scheduler), None
    else:
        cluster = LocalCluster(n_workers=o.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        # the workers import the case set-up from this folder
        client.run(lambda: sys.path.insert(0, here) if here not in sys.path else None)
        start = time.perf_counter()
        futures = client.map(solve_chunk, chunks, pure=False)
        progress(futures)
        rows = [r for f in client.gather(futures) for r in f]
        wall = time.perf_counter() - start
        workers = len(client.scheduler_info()["workers"])
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    print(file=sys.stderr)
    table = pd.DataFrame(rows, columns=COLUMNS)
    out = pathlib.Path(o.out)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "dask_sweep.csv", index=False, float_format="%.17g")
    print(f"cases={len(table)}")
    print(f"chunks={len(chunks)}")
    print(f"workers={workers}")
    print(f"failures={int(table['error'].notna().sum())}")
    print(f"wall_s={wall:.3f}")
    if not o.no_check:
        # the serial sweep: every case in this process on one thread, in
        # the same chunks (a warm start carries over within a chunk)
        # (timed with building the cases, as the tasks are)
        start = time.perf_counter()
        serial = bf.sweep_steady([spec(*p) for p in params], fractions=[0.0, 1.0], threads=1,
                                 chunk=o.chunk)
        print(f"serial_wall_s={time.perf_counter() - start:.3f}")
        a = table[["p_inlet", "p_outlet"]].to_numpy()
        b = serial.pressure
        scale = np.abs(b).max(axis=0)
        diff = float((np.abs(a - b) / scale).max())
        print(f"max_rel_difference={diff:.3e}")
        print(f"equal_to_serial={'true' if diff <= 1e-12 else 'false'}")
    print(f"csv={out / 'dask_sweep.csv'}")


if __name__ == "__main__":
    main()
