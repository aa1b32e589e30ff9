#!/usr/bin/env python3
"""The time of a step of a distributed demlab run on R ranks, from the measured costs
(ARCHITECTURE.md, "Runs across machines"; docs/parallel.md). Prints the model's table.

Per step, on each rank owning n = N/R spheres:
  compute   n * c                                   c: the one-core particle-step cost
  ghosts    m * alpha + g * 72 B / beta             g = k * n^(2/3) spheres, m neighbours
  reduce    3 * ceil(log2 R) * alpha                the maxima, the counts, the wall sums
  sync      ((R - 1) * alpha + N * s / beta) / S    the whole world gathered every S steps
and the speed-up is N*c over that sum.
"""
import math

C = 1 / 5.3e6   # s per particle-step on one core at 10^6 spheres (docs/speed.md)
ALPHA = 2e-6    # s per message: a typical InfiniBand/Omni-Path latency with MPI
BETA = 10e9     # B/s per link: HDR InfiniBand is 12.5 GB/s a direction
K = 6.0         # ghosts = K * n^(2/3): six faces of a compact piece, one sphere deep (measured 1.0 per cut face)
M = 26          # neighbours of a piece in 3D
S_BYTES = 620   # bytes a sphere in a synchronisation: its state, 4.5 bonds of 15 values, contacts


def step_time(n_total, ranks, sample_every):
    n = n_total / ranks
    compute = n * C
    ghosts = 0.0 if ranks == 1 else min(M, ranks - 1) * ALPHA + K * n ** (2 / 3) * 72 / BETA
    reduce = 0.0 if ranks == 1 else 3 * math.ceil(math.log2(ranks)) * ALPHA
    sync = 0.0 if ranks == 1 else ((ranks - 1) * ALPHA + n_total * S_BYTES / BETA) / sample_every
    return compute, ghosts, reduce, sync


def main():
    print("| spheres | ranks | sample every | compute ms | ghosts ms | reductions ms | sync ms | speed-up | efficiency |")
    print("|---|---|---|---|---|---|---|---|---|")
    for n_total in (1e6, 1e8):
        for ranks in (16, 128, 1024):
            for every in (50, 1000):
                parts = step_time(n_total, ranks, every)
                total = sum(parts)
                speedup = n_total * C / total
                print(
                    f"| {n_total:.0e} | {ranks} | {every} | "
                    + " | ".join(f"{1e3 * p:.3f}" for p in parts)
                    + f" | {speedup:.0f} | {100 * speedup / ranks:.0f} % |"
                )


if __name__ == "__main__":
    main()
