#!/usr/bin/env python3
"""RiccatiIpm of an older revision against this tree's, side by side in one run.

Builds benchmarks/bench_revisions.cpp twice with the same compiler and flags, once against the headers of OLD
(`git archive OLD include tools`) and once against the working tree, runs the two binaries alternately ROUNDS
times (this VM's clock drifts by a quarter within the hour, so a comparison of two separate runs says little),
keeps each case's fastest median, checks that the two builds' solutions agree, and writes a Markdown table
(OUT/revisions.md, OUT/revisions.csv). One iteration's cost is the difference between cold solves cut at
max_iter = k and at max_iter = 1, over the iterations between them.

Usage: scripts/compare_revisions.py OLD [--rounds 3] [--reps 2000] [--out DIR] [--shared DIR] [--cxx clang++]
"""
import argparse
import csv
import io
import os
import struct
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

LABELS = {
    "cold": "cold solve",
    "warm": "warm solve (b_0 perturbed by 1 %)",
    "warm_declared": "warm solve, `vectors_only()` declared",
    "cold_balance": "cold solve, balance",
    "warm_balance": "warm solve, balance",
    "iteration": "one iteration (cold solves cut at max_iter k and 1; median of the rounds)",
}


def build(cxx, include_root, out, has_change):
    cmd = [cxx, "-std=c++20", "-O2", "-DNDEBUG", "-march=native", "-Wall", "-Wextra",
           f"-DLEGQP_REV_HAS_PROBLEM_CHANGE={1 if has_change else 0}",
           "-isystem", "/usr/include/eigen3",
           "-I", os.path.join(include_root, "include"), "-I", os.path.join(include_root, "tools"),
           os.path.join(ROOT, "benchmarks", "bench_revisions.cpp"), "-o", out]
    subprocess.run(cmd, check=True)


CASES = ["cold", "warm", "warm_declared", "cold_balance", "warm_balance", "iteration"]


def run(binary, shared, reps, sol_dir, case):
    out = subprocess.run([binary, shared, str(reps), sol_dir, case], check=True, capture_output=True,
                         text=True).stdout
    return {(r["case"], int(r["N"])): r for r in csv.DictReader(io.StringIO(out))}


def read_doubles(path):
    with open(path, "rb") as f:
        data = f.read()
    return struct.unpack(f"{len(data) // 8}d", data)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("old")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--reps", type=int, default=2000)
    ap.add_argument("--out", default=os.path.join(ROOT, "build-bench", "results"))
    ap.add_argument("--shared", default=os.path.join(ROOT, "..", "shared"))
    ap.add_argument("--cxx", default="clang++")
    a = ap.parse_args()

    if not os.path.isfile(os.path.join(a.shared, "data", "ocp", "qp_N10.json")):
        sys.exit(f"compare_revisions: no reference problems under {a.shared}/data/ocp")
    rev = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", a.old], capture_output=True, text=True)
    if rev.returncode != 0:
        sys.exit(f"compare_revisions: {a.old} is not a revision of this checkout")
    old = rev.stdout.strip()
    head = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--", "include", "tools"],
                           capture_output=True, text=True).stdout.strip() != ""
    new_name = head + (" + working-tree changes" if dirty else "")
    os.makedirs(a.out, exist_ok=True)

    with tempfile.TemporaryDirectory() as tmp:
        old_tree = os.path.join(tmp, "old")
        os.makedirs(old_tree)
        archive = subprocess.run(["git", "-C", ROOT, "archive", old, "include", "tools"], check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", old_tree], input=archive, check=True)
        with open(os.path.join(old_tree, "include", "legqp", "core", "status.hpp")) as f:
            old_has_change = "struct ProblemChange" in f.read()
        bins = {"old": os.path.join(tmp, "bench_old"), "new": os.path.join(tmp, "bench_new")}
        with ThreadPoolExecutor(max_workers=2) as pool:
            jobs = [pool.submit(build, a.cxx, old_tree, bins["old"], old_has_change),
                    pool.submit(build, a.cxx, ROOT, bins["new"], True)]
            for j in jobs:
                j.result()
        sols = {k: os.path.join(tmp, "sol_" + k) for k in bins}
        for d in sols.values():
            os.makedirs(d)
        # Case by case, the builds alternated, so that a drift of the clock falls on both.
        best = {"old": {}, "new": {}}
        iter_rounds = {"old": {}, "new": {}}  # per round: one iteration's cost, from the same process's two cuts
        for _ in range(a.rounds):
            for case in CASES:
                for k in ("old", "new"):
                    rows_run = run(bins[k], a.shared, a.reps, sols[k], case)
                    if case == "iteration":
                        for n in (10, 20):
                            (t1, i1), (tk, ik) = [(float(rows_run[(c, n)]["median_us"]),
                                                   int(rows_run[(c, n)]["iterations"]))
                                                  for c in ("cold_iter1", "cold_iterk")]
                            iter_rounds[k].setdefault(n, []).append(((tk - t1) / max(ik - i1, 1), f"{i1}->{ik}"))
                        continue
                    for key, r in rows_run.items():
                        t = float(r["median_us"])
                        if key not in best[k] or t < best[k][key][0]:
                            best[k][key] = (t, int(r["iterations"]), int(r["status"]))
        # The two builds' answers: largest difference relative to the largest entry, per complete case.
        agree = {}
        for name in sorted(os.listdir(sols["old"])):
            other = os.path.join(sols["new"], name)
            if not os.path.exists(other):
                continue
            x, y = read_doubles(os.path.join(sols["old"], name)), read_doubles(other)
            if len(x) != len(y):
                agree[name] = float("inf")
                continue
            scale = max(1.0, max(abs(v) for v in x))
            agree[name] = max(abs(p - q) for p, q in zip(x, y)) / scale

    def per_iteration(k, n):
        # The median over the rounds of each round's difference (a difference of two fastest medians taken from
        # different rounds would mix two states of the clock).
        vals = sorted(iter_rounds[k][n])
        return vals[len(vals) // 2]

    rows, bad = [], []
    for n in (10, 20):
        for case in CASES:
            if case == "iteration":
                (to, io_), (tn, in_) = per_iteration("old", n), per_iteration("new", n)
                diff = None
            else:
                key = (case, n)
                if key not in best["new"]:
                    continue
                tn, in_, _ = best["new"][key]
                # The old tree without ProblemChange is measured on its plain warm solve: what a caller had.
                okey = key if key in best["old"] else (("warm", n) if case == "warm_declared" else None)
                if okey is None or okey not in best["old"]:
                    continue
                to, io_, _ = best["old"][okey]
                diff = agree.get(f"{case}_N{n}.bin")
            rows.append((n, case, to, io_, tn, in_, to / tn if tn > 0 else float("nan"), diff))
            # A warm solve starts from the cold solve of the unperturbed problem: the same path needs that one's
            # iterations to agree as well.
            cold = "cold_balance" if case.endswith("balance") else "cold"
            same_path = io_ == in_ and best["old"][(cold, n)][1] == best["new"][(cold, n)][1]
            if diff is not None and same_path and not diff <= 1e-9:
                bad.append(f"{case} N = {n}")

    lines = [f"RiccatiIpm, {old} (old) against {new_name} (new), the shared MPC problems qp_N10 and qp_N20, "
             f"speed_abs unless named; fastest median of {a.rounds} alternated runs of {a.reps} solves each, "
             f"in us; iterations in brackets. Built with `{a.cxx} -O2 -march=native` on this machine.", "",
             "| N | case | old | new | old / new | solutions differ by (relative) |",
             "| --- | --- | --- | --- | --- | --- |"]
    for n, case, to, io_, tn, in_, ratio, diff in rows:
        d = "" if diff is None else f"{diff:.1e}"
        lines.append(f"| {n} | {LABELS[case]} | {to:.1f} ({io_}) | {tn:.1f} ({in_}) | {ratio:.2f}x | {d} |")
    lines += ["", "Where both builds ran the same iterations (and, for a warm solve, the same cold solve to its "
              "starting point) their solutions must agree to 1e-9; where a stopping test changed an iteration "
              "count, the difference is the tolerances' and is only reported."]
    if not old_has_change:
        lines += ["", f"{old} has no ProblemChange: its column of the declared row is its plain warm solve."]
    text = "\n".join(lines) + "\n"
    with open(os.path.join(a.out, "revisions.md"), "w") as f:
        f.write(text)
    with open(os.path.join(a.out, "revisions.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["N", "case", "old_us", "old_iterations", "new_us", "new_iterations", "ratio", "solution_diff"])
        for r in rows:
            w.writerow(r)
    print(text, end="")
    # Where both builds took the same iterations their answers must agree; where the iteration counts differ
    # (a stopping test changed) the difference is the tolerance's and is only reported.
    if bad:
        sys.exit("compare_revisions: same iterations, solutions differ by more than 1e-9 in " + ", ".join(bad))


if __name__ == "__main__":
    main()
