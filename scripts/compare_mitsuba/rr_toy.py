#!/usr/bin/env python3
"""Russian-roulette rules on a toy furnace (issue 14): a closed room of
uniform albedo ρ and emission Le = 1 − ρ, so that every surface reads
L = 1. A path collects Le · β_k at every vertex k ≥ 1 (as if next-event
estimation were exact), scattering multiplies β by ρ, and only the roulette
is random. This isolates the variance the roulette itself adds, and its
cost (vertices per path).

Rules (survival q at vertex k, after the BSDF sample; β relative to the
start):
  albedo-1    radsense: q = min(1, ρ) from k = 1
  albedo-K    no roulette before k = K, then q = min(1, ρ)
  mitsuba-K   Mitsuba 3: no roulette before k = K, then q = min(β ρ, 0.95)
  thr-K       q = min(1, β ρ) from k = K (Mitsuba's rule without the cap)

For ρ > 0.95 Mitsuba's cap lets β grow by ρ/0.95 per surviving bounce:
E[X²] ~ Σ 0.95^k (ρ/0.95)^(2k) diverges for ρ² > 0.95 (ρ > 0.975).
"""

import argparse

import numpy as np


def simulate(rho: float, rule: str, start: int, n: int, rng, max_vertices: int = 100_000):
    """Per-path estimates X and vertex counts for n paths (vectorised)."""
    x = np.zeros(n)
    beta = np.ones(n)
    alive = np.ones(n, bool)
    verts = np.zeros(n)
    le = 1.0 - rho
    k = 0
    while alive.any() and k < max_vertices:
        k += 1
        idx = np.nonzero(alive)[0]
        verts[idx] += 1
        x[idx] += le * beta[idx]
        beta[idx] *= rho
        if k < start:
            continue
        if rule == "albedo":
            q = np.full(idx.size, min(1.0, rho))
        elif rule == "mitsuba":
            q = np.minimum(beta[idx], 0.95)
        elif rule == "thr":
            q = np.minimum(beta[idx], 1.0)
        else:
            raise ValueError(rule)
        survive = rng.random(idx.size) < q
        beta[idx] /= q
        alive[idx[~survive]] = False
    return x, verts


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rho", type=float, nargs="+", default=[0.75, 0.9, 0.99])
    p.add_argument("--paths", type=int, default=1_000_000)
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    rules = [("albedo", 1), ("albedo", 3), ("albedo", 5), ("mitsuba", 5), ("thr", 5), ("thr", 1)]
    print("| ρ | rule | mean (exact 1) | variance per path | vertices per path | efficiency 1/(var·vertices) | max X |")
    print("|---|---|---|---|---|---|---|")
    for rho in a.rho:
        for rule, start in rules:
            rng = np.random.default_rng(a.seed)
            x, v = simulate(rho, rule, start, a.paths, rng)
            var = x.var()
            print(
                f"| {rho} | {rule}-{start} | {x.mean():.4f} ± {x.std() / np.sqrt(x.size):.4f} | {var:.4f} | "
                f"{v.mean():.2f} | {1 / (var * v.mean()) if var > 0 else float('inf'):.3g} | {x.max():.3g} |"
            )


if __name__ == "__main__":
    main()
