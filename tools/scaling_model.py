#!/usr/bin/env python3
"""The time of a step of a distributed demlab run on R ranks, from the measured costs
(ARCHITECTURE.md, "Runs across machines"; docs/parallel.md). Prints the model's table.

Per step, on each rank owning n = N/R spheres:
  compute   n * c                                   c: the one-core particle-step cost
  ghosts    m * alpha + g * 72 B / beta             g = k * n^(2/3) spheres, m neighbours
  reduce    3 * ceil(log2 R) * alpha                the maxima, the counts, the wall sums
  sample    (5 * ceil(log2 R) * alpha + G * 8 B / beta) / S
                                                    a sample's ordered reductions every S steps:
                                                    the counts and a gauge's G = 2 N^(2/3) terms
  refresh   ((log2 R + log2 R + m) * alpha + h * 80 B / beta + (n + h) * c_s) / F
                                                    a contact search every F steps over the rank's
                                                    spheres and a halo of h = 1.5 k n^(2/3) of the
                                                    others' (their boxes gathered, the counts and the
                                                    halo exchanged)
and the speed-up is N*c over that sum. Before issue 38 a sample gathered the whole world:
  ((R - 1) * alpha + N * 620 B / beta) / S          (old_sample, printed beside for comparison)
and a refresh gathered every sphere to every rank, which searched them all:
  ((R - 1) * alpha + N * 72 B / beta + N * c_s) / F (old_refresh, likewise)

And the arrays a rank holds while it steps (fitted to `demlab bench` at 300,000 and 10^6 spheres on 2 and 4
ranks, docs/parallel.md):
  now       N * 100 B + N * 834 B / R               every sphere's state, radius and mass and the adjacencies'
                                                    starts on every rank; the bonds it evaluates and its own
                                                    spheres' reference positions and fixed data alone
  rank 0    now + N * (4 + (20 + 24) (R - 1) / R    every other rank's bond's second sphere and the offsets
                   + 5) B                           by first sphere (the pairs compressed), every other
                                                    sphere's initial position, the AE's cell list once a
                                                    bond broke
  cut       N * 950 B / R + 5 * k * n^(2/3) * 153 B the spheres cut to the owned ones and ghosts too (what
                                                    one process holds, shared out, and the extras' bonds)
"""
import math

C = 1 / 5.3e6   # s per particle-step on one core at 10^6 spheres (docs/speed.md)
ALPHA = 2e-6    # s per message: a typical InfiniBand/Omni-Path latency with MPI
BETA = 10e9     # B/s per link: HDR InfiniBand is 12.5 GB/s a direction
K = 6.0         # ghosts = K * n^(2/3): six faces of a compact piece, one sphere deep (measured 1.0 per cut face)
M = 26          # neighbours of a piece in 3D
S_BYTES = 620   # bytes a sphere in a whole-world synchronisation: its state, 4.5 bonds of 15 values, contacts
F = 364         # steps between contact refreshes: the 8,000-sphere cement UCS to its end, 91 in 33,100
C_S = 0.63e-6   # s a sphere searched in a refresh: 0.25 s over 91 refreshes of 4,000 + 388 spheres on rank 0 of the
                # 8,000-sphere cement UCS on 2 ranks (its halo exchange included; this 2-vCPU machine)
HALO = 1.5 * 6  # halo = HALO * n^(2/3): 1.5 a cut face (388 at n = 4,000 on 2 ranks, one cut), six faces
REPLICATED = 100  # B a sphere every rank holds: x, u, w, r, m (88), the adjacencies' starts, walls (docs/parallel.md:
                  # 308.9 MB at 10^6 on 4 ranks)
ROOT_OFFSETS = 4  # B a sphere rank 0 holds more: the pairs' offsets by first sphere (pair_list.rs)
ROOT_SECONDS = 20  # B a sphere: the other ranks' bonds' second spheres (5 bonds of 4 B), a share (R - 1) / R
ROOT_X0 = 24      # B a sphere: the other ranks' spheres' initial positions, a share (R - 1) / R
ROOT_CELLS = 5    # B a sphere: the acoustic emission's cell list over the initial positions, once a bond broke
BONDS = 834       # B a sphere shared out over the ranks: stored bonds (5 of 153 B), the contact refresh's reference
                  # position (24 B) and the fixed data (x0, I, skin, area, hold: 41 B) of the rank's own spheres (fit)
WHOLE = 950       # B a sphere in one process (bench, 300,000 spheres)


def step_time(n_total, ranks, sample_every):
    n = n_total / ranks
    log_r = math.ceil(math.log2(ranks))
    compute = n * C
    ghosts = 0.0 if ranks == 1 else min(M, ranks - 1) * ALPHA + K * n ** (2 / 3) * 72 / BETA
    reduce = 0.0 if ranks == 1 else 3 * log_r * ALPHA
    gauge = 2 * n_total ** (2 / 3)
    sample = 0.0 if ranks == 1 else (5 * log_r * ALPHA + gauge * 8 / BETA) / sample_every
    halo = HALO * n ** (2 / 3)
    refresh = (
        n * C_S / F
        if ranks == 1
        else ((2 * log_r + min(M, ranks - 1)) * ALPHA + halo * 80 / BETA + (n + halo) * C_S) / F
    )
    return compute, ghosts, reduce, sample, refresh


def old_refresh(n_total, ranks):
    return n_total * C_S / F if ranks == 1 else ((ranks - 1) * ALPHA + n_total * 72 / BETA + n_total * C_S) / F


def old_sample(n_total, ranks, sample_every):
    return 0.0 if ranks == 1 else ((ranks - 1) * ALPHA + n_total * S_BYTES / BETA) / sample_every


def main():
    print("| spheres | ranks | sample every | compute ms | ghosts ms | reductions ms | sample ms | refresh ms "
          "| speed-up | efficiency | refresh searching every sphere: ms, efficiency | and a sample gathering "
          "the world: efficiency |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n_total in (1e6, 1e8):
        serial = n_total * C + n_total * C_S / F
        for ranks in (16, 128, 1024):
            for every in (50, 1000):
                parts = step_time(n_total, ranks, every)
                total = sum(parts)
                speedup = serial / total
                old_r = old_refresh(n_total, ranks)
                before_halo = sum(parts[:4]) + old_r
                before_38 = sum(parts[:3]) + old_r + old_sample(n_total, ranks, every)
                print(
                    f"| {n_total:.0e} | {ranks} | {every} | "
                    + " | ".join(f"{1e3 * p:.3f}" for p in parts)
                    + f" | {speedup:.0f} | {100 * speedup / ranks:.0f} % | {1e3 * old_r:.3f}, "
                    f"{100 * serial / before_halo / ranks:.0f} % | {100 * serial / before_38 / ranks:.0f} % |"
                )


def rank_bytes(n_total, ranks):
    """(now, rank 0 now, with the spheres cut too) bytes a rank but rank 0, and rank 0, holds while
    it steps."""
    n = n_total / ranks
    now = n_total * REPLICATED + n_total * BONDS / ranks if ranks > 1 else n_total * WHOLE
    others = (ranks - 1) / ranks
    root_extra = ROOT_OFFSETS + (ROOT_SECONDS + ROOT_X0) * others + ROOT_CELLS
    root = now + (n_total * root_extra if ranks > 1 else 0.0)
    extras = 0.0 if ranks == 1 else 5 * K * n ** (2 / 3) * 153
    cut = n_total * WHOLE / ranks + extras
    return now, root, cut


def memory():
    print()
    print(
        "| spheres | ranks | a rank now GB | fraction of one process | rank 0 now GB | fraction "
        "| with the spheres cut GB | fraction |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for n_total in (1e6, 1e8):
        for ranks in (1, 4, 16, 128, 1024):
            now, root, cut = rank_bytes(n_total, ranks)
            whole = n_total * WHOLE
            print(
                f"| {n_total:.0e} | {ranks} | {now / 1e9:.3f} | {now / whole:.2f} | {root / 1e9:.3f} | "
                f"{root / whole:.2f} | {cut / 1e9:.3f} | {cut / whole:.3f} |"
            )


if __name__ == "__main__":
    main()
    memory()
