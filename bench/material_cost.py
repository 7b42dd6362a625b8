#!/usr/bin/env python3
"""What the material layers cost scenes that use none of them: samples/s of two relief binaries,
alternated in one run, on the built-in demo and on the texture bench's five-texture asset.

  /usr/bin/python3 bench/material_cost.py --baseline OLD/relief --relief build/relief
      [--relief-bench build/relief_bench] [--reps 5] [--spp 32] [--size 320x240] [--threads 1]

Each render is timed by the CPU seconds of its process (all threads; on a shared machine CPU time
is far less inflated by other load than wall time) less those of the same command at 1 spp (the
scene's loading and preparation), so samples/s = (spp - 1) × pixels / (cpu(spp) - cpu(1)). The
binaries are alternated rep by rep (A B B A ...) so that drifting load falls on both; the printed
ratio is the median over reps of new ÷ baseline. Quote ratios from one run only.
"""
import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def cpu_of(cmd):
    start = children_cpu()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return children_cpu() - start


def render_cmd(binary, scene, out, spp, size, threads):
    w, h = size
    cmd = [binary, "render"]
    if scene:
        cmd.append(scene)
    return cmd + ["--spp", str(spp), "--width", str(w), "--height", str(h), "--threads", str(threads), "--seed", "0",
                  "-o", out]


def samples_per_second(binary, scene, out, spp, size, threads):
    full = cpu_of(render_cmd(binary, scene, out, spp, size, threads))
    setup = cpu_of(render_cmd(binary, scene, out, 1, size, threads))
    return (spp - 1) * size[0] * size[1] / max(full - setup, 1e-6)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--baseline", required=True, help="relief binary without the material layers")
    p.add_argument("--relief", required=True, help="relief binary with them")
    p.add_argument("--relief-bench", help="relief_bench that writes the textured asset (default: beside --relief)")
    p.add_argument("--reps", type=int, default=5)
    p.add_argument("--spp", type=int, default=32)
    p.add_argument("--size", default="320x240")
    p.add_argument("--threads", type=int, default=1)
    a = p.parse_args()
    size = tuple(int(v) for v in a.size.split("x"))
    bench = a.relief_bench or os.path.join(os.path.dirname(os.path.abspath(a.relief)), "relief_bench")
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([bench, "--part", "texture", "--tex-write-gltf", tmp, "--tex-size", "1024"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        scenes = [("demo", None), ("textured", os.path.join(tmp, "h.gltf"))]
        out = os.path.join(tmp, "out.png")
        print("material_cost: %dx%d, %d spp, %d thread(s), %d reps alternated; samples/s from CPU time less a 1-spp run"
              % (size[0], size[1], a.spp, a.threads, a.reps))
        print("%-9s %14s %14s %9s %s" % ("scene", "baseline M/s", "new M/s", "new/base", "(ratio per rep)"))
        for name, scene in scenes:
            base, new, ratios = [], [], []
            for rep in range(a.reps):
                order = [(a.baseline, base), (a.relief, new)]
                if rep % 2:
                    order.reverse()
                for binary, into in order:
                    into.append(samples_per_second(binary, scene, out, a.spp, size, a.threads))
                ratios.append(new[-1] / base[-1])
            print("%-9s %14.3f %14.3f %9.3f (%s)" % (name, statistics.median(base) / 1e6, statistics.median(new) / 1e6,
                                                    statistics.median(ratios), ", ".join("%.3f" % r for r in ratios)))
            sys.stdout.flush()


if __name__ == "__main__":
    main()
