#!/usr/bin/env python3
"""Accuracy sweep of `boresight calibrate` on simulated flights.

For every scenario and seed: `boresight simulate`, then `boresight calibrate` under
/usr/bin/time -v, then a table of the error against truth.yaml and the reported 1 sigma per
parameter, with wall time and peak memory. Not run by CTest (minutes per flight).

  benchmarks/calibration_accuracy.py --boresight BUILD/app/boresight --work /tmp/sweep \
      --scenarios recommended thesis --seeds 1 2 3 --scale 0.3 [--set key=value ...]
"""
import argparse
import os
import re
import subprocess
import sys

import yaml

KEYS = ["roll_deg", "pitch_deg", "yaw_deg", "x_m", "y_m", "z_m"]


def run(cmd, log):
    with open(log, "w") as f:
        return subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--boresight", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--scenarios", nargs="+", default=["recommended", "thesis"])
    p.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    p.add_argument("--scale", type=float, default=0.3)
    p.add_argument("--set", nargs="*", default=[], help="calibrate options key=value")
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    print("| scenario | seed | param | error | sigma | error/sigma | determined |")
    print("|---|---|---|---|---|---|---|")
    failures = 0
    for scenario in a.scenarios:
        for seed in a.seeds:
            d = os.path.join(a.work, f"{scenario}-{seed}")
            if run([a.boresight, "simulate", "--scenario", scenario, "--out", d, "--seed",
                    str(seed), "--scale", str(a.scale)], d + ".sim.log") != 0:
                print(f"| {scenario} | {seed} | simulate failed | | | | |")
                failures += 1
                continue
            cmd = ["/usr/bin/time", "-v", a.boresight, "calibrate", os.path.join(d, "flight.yaml"),
                   "--out", os.path.join(d, "calibration.yaml"), "--report",
                   os.path.join(d, "report.json")]
            for kv in a.set:
                cmd += ["--set", kv]
            rc = run(cmd, d + ".calibrate.log")
            log = open(d + ".calibrate.log").read()
            wall = re.search(r"Elapsed \(wall clock\) time.*: (\S+)", log)
            rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", log)
            info = f"wall {wall.group(1) if wall else '?'}, peak {int(rss.group(1)) // 1024 if rss else '?'} MB"
            if rc != 0:
                print(f"| {scenario} | {seed} | no calibration (exit {rc}; {info}) | | | | |")
                failures += 1
                continue
            truth = yaml.safe_load(open(os.path.join(d, "truth.yaml")))["body_from_lidar"]
            cal = yaml.safe_load(open(os.path.join(d, "calibration.yaml")))["body_from_lidar"]
            for k in KEYS:
                err = cal[k] - truth[k]
                sig = cal["sigma"][k]
                ratio = abs(err) / sig if sig and sig != float("inf") else float("nan")
                print(f"| {scenario} | {seed} | {k} | {err:+.5f} | {sig:.5f} | {ratio:.2f} | "
                      f"{cal['determined'][k]} |")
            print(f"| {scenario} | {seed} | ({info}) | | | | |")
            sys.stdout.flush()
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
