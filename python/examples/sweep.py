"""10^4 steady stenosis cases from Python on all cores (the Rust example
`sweep` from Python): severity x lesion stretch x inflow, extended model,
P1 on 100 elements.

    python python/examples/sweep.py [--cases N] [--threads T] [--compare]
        [--no-warm-start] [--no-reuse] [--out DIR]

Prints key=value lines: cases, failures, threads, build_s (making the case
list in Python), wall_s (the sweep), per_case_ms, iterations_mean, and with
--compare the same sweep on one thread (wall_1_thread_s,
parallel_efficiency). Writes DIR/sweep.csv.
"""

import argparse
import os
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import bloodflow1d as bf  # noqa: E402
from stenosis_cases import chunk_size, grid, spec  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=10_000, help="number of cases (default 10000)")
    ap.add_argument("--threads", type=int, default=os.cpu_count(), help="threads (default: all cores)")
    ap.add_argument("--compare", action="store_true", help="also run on one thread: parallel efficiency")
    ap.add_argument("--no-warm-start", action="store_true", help="start every case cold")
    ap.add_argument("--no-reuse", action="store_true", help="analyse the Jacobian's pattern per case")
    ap.add_argument("--out", default="out/python_sweep", help="output folder")
    o = ap.parse_args()
    if o.cases < 1 or o.threads < 1:
        ap.error("--cases and --threads must be at least 1")

    start = time.perf_counter()
    params = grid(o.cases)
    specs = [spec(*p) for p in params]
    build_s = time.perf_counter() - start

    def run(threads):
        return bf.sweep_steady(specs, fractions=[0.0, 1.0], threads=threads,
                               chunk=chunk_size(len(specs), threads), progress=True,
                               warm_start=not o.no_warm_start, reuse_pattern=not o.no_reuse)

    result = run(o.threads)
    print(f"cases={len(specs)}")
    print(f"failures={result.failures}")
    print(f"threads={o.threads}")
    print(f"build_s={build_s:.3f}")
    print(f"wall_s={result.wall_s:.3f}")
    print(f"per_case_ms={1e3 * result.wall_s / len(specs):.4f}")
    print(f"iterations_mean={result.iterations[result.ok].mean():.3f}")
    if o.compare:
        single = run(1)
        print(f"wall_1_thread_s={single.wall_s:.3f}")
        print(f"parallel_efficiency={single.wall_s / (o.threads * result.wall_s):.3f}")
    out = pathlib.Path(o.out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "sweep.csv", "w") as f:
        f.write("severity,stretch,velocity,p_inlet,p_outlet,iterations\n")
        for i, (s, st, u) in enumerate(params):
            if result.ok[i]:
                f.write(f"{s:.6f},{st:.6f},{u:.6f},{float(result.pressure[i, 0])!r},"
                        f"{float(result.pressure[i, 1])!r},{result.iterations[i]}\n")
            else:
                f.write(f"{s:.6f},{st:.6f},{u:.6f},,,\n")
    print(f"csv={out / 'sweep.csv'}")


if __name__ == "__main__":
    main()
