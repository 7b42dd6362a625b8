#!/usr/bin/env python3
"""Adaptive sampling against the same renderer without it, at an equal spp cap and at equal time.

  PYTHONPATH=build/python /usr/bin/python3 bench/adaptive_equal_time.py [--scenes default,surfaces]
      [--size 160x120] [--spp 256] [--threshold 0.01] [--min-spp 0] [--ref-spp 4096] [--threads 2]
      [--cache bench/.cache/adaptive]

For each built-in demo it renders (relief's Python module, so one process and no file round trip)

  reference  --ref-spp samples, adaptive off, seed 1000 (cached: a converged image of the same
             renderer, seeded apart from the renders measured against it)
  off        --spp samples, adaptive off, seed 0
  on         --spp as the cap, --noise-threshold, seed 0: the samples it took (the `spp` AOV summed)
  off@time   adaptive off, seed 0, with the spp that takes as long as `on` did (off's CPU seconds
             per spp scaled to on's CPU time; the time it really took is printed beside it, and
             for the equal-time ratio its RMSE is moved to on's time with RMSE ∝ time^-1/2)

and prints per row: samples taken (and their share of the cap), CPU seconds of the render call (all
threads; on a shared machine CPU time is far less inflated by other load than wall time) less the
CPU seconds of a 1-spp render (the scene's preparation), and the RMSE of the linear radiance
against the reference. Quote ratios from one run only.
"""
import argparse
import os
import resource
import sys
from pathlib import Path

import numpy as np

import relief


def cpu_seconds():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def timed_render(**options):
    start = cpu_seconds()
    result = relief.render(**options)
    return result, cpu_seconds() - start


def rmse(a, b):
    return float(np.sqrt(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenes", default="default,surfaces")
    p.add_argument("--size", default="160x120")
    p.add_argument("--spp", type=int, default=256)
    p.add_argument("--threshold", type=float, default=0.01)
    p.add_argument("--min-spp", type=int, default=0)
    p.add_argument("--ref-spp", type=int, default=4096)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--cache", default=str(Path(__file__).resolve().parent / ".cache" / "adaptive"))
    a = p.parse_args()
    width, height = (int(v) for v in a.size.split("x"))
    os.makedirs(a.cache, exist_ok=True)
    base = dict(width=width, height=height, threads=a.threads)
    print(f"relief adaptive sampling: {width}x{height}, cap {a.spp} spp, threshold {a.threshold}, "
          f"min-spp {a.min_spp or 'automatic'}, reference {a.ref_spp} spp, {a.threads} threads")
    print(f"{'scene':10} {'mode':10} {'samples/px':>10} {'of cap':>7} {'CPU s':>8} {'RMSE':>10} {'RMSE/off':>9}")
    for scene in a.scenes.split(","):
        ref_file = Path(a.cache) / f"{scene}_{width}x{height}_{a.ref_spp}.npy"
        if ref_file.exists():
            reference = np.load(ref_file)
        else:
            reference = relief.render(demo=scene, spp=a.ref_spp, seed=1000, **base).radiance
            np.save(ref_file, reference)
        # The CPU time of preparing the scene (the surfaces demo tessellates its displacement), the
        # same for every mode: measured by a 1-spp render and taken off each render's time.
        _, overhead = timed_render(demo=scene, spp=1, seed=0, **base)
        off, off_cpu = timed_render(demo=scene, spp=a.spp, seed=0, **base)
        on, on_cpu = timed_render(demo=scene, spp=a.spp, seed=0, noise_threshold=a.threshold, min_spp=a.min_spp,
                                  aov="spp", **base)
        off_cpu, on_cpu = off_cpu - overhead, on_cpu - overhead
        on_samples = float(on.aovs["spp"].mean())
        equal_spp = max(1, round(a.spp * on_cpu / off_cpu))
        eq, eq_cpu = timed_render(demo=scene, spp=equal_spp, seed=0, **base)
        eq_cpu -= overhead
        off_rmse = rmse(off.radiance, reference)
        rows = [("off", a.spp, off_cpu, off_rmse), ("on", on_samples, on_cpu, rmse(on.radiance, reference)),
                ("off@time", equal_spp, eq_cpu, rmse(eq.radiance, reference))]
        for mode, samples, cpu, err in rows:
            print(f"{scene:10} {mode:10} {samples:10.1f} {100 * samples / a.spp:6.1f}% {cpu:8.2f} {err:10.6f} "
                  f"{err / off_rmse:9.3f}")
        # off@time's measured time misses on's (CPU time is noisy on a shared machine): its RMSE is
        # moved to on's time with RMSE ∝ time^-1/2 (its variance falls as 1/samples).
        on_err, eq_err = rows[1][3], rows[2][3] * (eq_cpu / on_cpu) ** 0.5
        print(f"{scene:10} at equal time ({on_cpu:.2f} CPU s): RMSE adaptive / non-adaptive = {on_err / eq_err:.3f}")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
