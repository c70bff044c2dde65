#!/usr/bin/env python3
"""The solvers of an older revision against this tree's, side by side in one run.

Builds benchmarks/bench_revisions.cpp twice with the same compiler and flags, once against the headers of OLD
(`git archive OLD include tools`) and once against the working tree, runs the two binaries alternately ROUNDS
times (this VM's clock drifts by a quarter within the hour, so a comparison of two separate runs says little),
keeps each case's fastest median, checks that the two builds' solutions agree, and writes a Markdown table
(OUT/revisions.md, OUT/revisions.csv). One iteration's cost is the difference between cold solves cut at
max_iter = k and at max_iter = 1, over the iterations between them.

--cases chooses what is timed: `ipm` (the default: RiccatiIpm's cases, what scripts/bench runs), `ocp_admm`
(OcpAdmm on the OCP files), `dense` (every dense solver on the condensed files QUADMPC_N10/N20), `all`, or a
comma-separated list of these and single case names; a warm case brings its cold case, whose iterations tell
whether the two builds started from the same point. Only `ipm` builds the driver without the other solvers,
which keeps scripts/bench's build as short as it was.

--solution-tol TOL adds the check a refactor that must not change any answer needs: per case, the iterations and
status of the two builds (any difference fails) and the largest difference of their solutions, primal and every
multiplier, relative to the largest entry of the old one (max |new - old| / max(1, max |old|); above TOL fails),
as a second table (OUT/revisions_check.csv beside it).

--max-case-seconds S caps one run of a case at about S seconds: a short calibration (3 solves of each case by the
new build) sizes the slow cases' solve counts (at least 20, the same for both builds), so that `--cases all` takes
minutes although a cold OnlineActiveSet solve at N = 20 takes a tenth of a second. Without it every case runs
--reps solves, as before.

Usage: scripts/compare_revisions.py OLD [--cases ipm|ocp_admm|dense|all|NAME,...] [--rounds 3] [--reps 2000]
                                    [--max-case-seconds S] [--solution-tol TOL] [--out DIR] [--shared DIR]
                                    [--cxx clang++]
"""
import argparse
import csv
import io
import math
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
    "ocp_admm_cold": "OcpAdmm cold solve",
    "ocp_admm_warm": "OcpAdmm warm solve (b_0 perturbed by 1 %)",
}
# The dense solvers' configurations in the driver's order (its case names are NAME_cold and NAME_warm), each run on
# QUADMPC_N10/N20 (column N: the horizon the file condenses).
DENSE = {
    "dual_active_set": "DualActiveSet",
    "goldfarb_idnani": "GoldfarbIdnani",
    "online_active_set": "OnlineActiveSet",
    "online_active_set_mpc": "OnlineActiveSet, mpc()",
    "prox_alm": "ProxAlm",
    "dense_ipm": "DenseIpm",
    "dense_ipm_balance": "DenseIpm, balance",
    "dense_admm": "DenseAdmm",
}
for _name, _label in DENSE.items():
    LABELS[_name + "_cold"] = f"{_label} cold solve (dense)"
    LABELS[_name + "_warm"] = f"{_label} warm solve (dense, g perturbed by 1 %)"


def build(cxx, include_root, out, has_change, all_solvers):
    cmd = [cxx, "-std=c++20", "-O2", "-DNDEBUG", "-march=native", "-Wall", "-Wextra",
           f"-DLEGQP_REV_HAS_PROBLEM_CHANGE={1 if has_change else 0}",
           f"-DLEGQP_REV_ALL_SOLVERS={1 if all_solvers else 0}",
           "-isystem", "/usr/include/eigen3",
           "-I", os.path.join(include_root, "include"), "-I", os.path.join(include_root, "tools"),
           os.path.join(ROOT, "benchmarks", "bench_revisions.cpp"), "-o", out]
    subprocess.run(cmd, check=True)


IPM_CASES = ["cold", "warm", "warm_declared", "cold_balance", "warm_balance", "iteration"]
GROUPS = {
    "ipm": IPM_CASES,
    "ocp_admm": ["ocp_admm_cold", "ocp_admm_warm"],
    "dense": [n + s for n in DENSE for s in ("_cold", "_warm")],
}
GROUPS["all"] = GROUPS["ipm"] + GROUPS["ocp_admm"] + GROUPS["dense"]


def cold_of(case):
    """The cold case whose solution is a warm case's starting point (None for a cold case)."""
    if case in ("warm", "warm_declared"):
        return "cold"
    if case == "warm_balance":
        return "cold_balance"
    if case.endswith("_warm"):
        return case[:-len("_warm")] + "_cold"
    return None


def select_cases(spec):
    """--cases: groups and names, in the driver's order, each warm case with its cold one."""
    chosen = set()
    for item in filter(None, (t.strip() for t in spec.split(","))):
        if item in GROUPS:
            chosen.update(GROUPS[item])
        elif item in GROUPS["all"]:
            chosen.add(item)
        else:
            sys.exit(f"compare_revisions: unknown case '{item}' (groups: {', '.join(GROUPS)}; cases: "
                     f"{', '.join(GROUPS['all'])})")
    chosen.update([cold_of(c) for c in chosen if cold_of(c)])
    if not chosen:
        sys.exit("compare_revisions: --cases names no case")
    return [c for c in GROUPS["all"] if c in chosen]


def run(binary, shared, reps, sol_dir, case):
    out = subprocess.run([binary, shared, str(reps), sol_dir, case], check=True, capture_output=True,
                         text=True).stdout
    return {(r["case"], int(r["N"])): r for r in csv.DictReader(io.StringIO(out))}


def read_doubles(path):
    with open(path, "rb") as f:
        data = f.read()
    return struct.unpack(f"{len(data) // 8}d", data)


def relative_difference(x, y):
    """max |y - x| / max(1, max |x|) over entries; equal entries (infinities, NaNs in the same place) count 0, a
    NaN or infinity against anything else counts inf, so a broken answer cannot pass as a small difference."""
    if len(x) != len(y):
        return float("inf")
    worst = 0.0
    for p, q in zip(x, y):
        if p == q or (math.isnan(p) and math.isnan(q)):
            continue
        d = abs(p - q)
        worst = max(worst, d if math.isfinite(d) else float("inf"))
    scale = max([1.0] + [abs(v) for v in x if math.isfinite(v)])
    return worst / scale


def check_rows(cases, seen, agree, tol):
    """--solution-tol's table: one row per case and horizon, and the failures as 'case N = n: why'."""
    rows, failed = [], []

    def one(build, key):
        vals = seen[build].get(key, set())
        return next(iter(vals)) if len(vals) == 1 else (None if not vals else "varies")

    for n in (10, 20):
        for case in cases:
            why = []
            if case == "iteration":
                # The cuts stop at max_iter: their counts must match; they have no complete solution to compare.
                pairs = [(one("old", (c, n)), one("new", (c, n))) for c in ("cold_iter1", "cold_iterk")]
                fmt = {b: "->".join("?" if p[i] in (None, "varies") else str(p[i][0]) for p in pairs)
                       for i, b in enumerate(("old", "new"))}
                st = {b: "->".join("?" if p[i] in (None, "varies") else str(p[i][1]) for p in pairs)
                      for i, b in enumerate(("old", "new"))}
                flat = [v for p in pairs for v in p]
                if None in flat:
                    why.append("not run by both builds")
                elif "varies" in flat:
                    why.append("iterations or status vary between rounds")
                else:
                    if fmt["old"] != fmt["new"]:
                        why.append("iterations differ")
                    if st["old"] != st["new"]:
                        why.append("status differs")
                rows.append((n, case, fmt["old"], fmt["new"], st["old"], st["new"], None,
                             "ok" if not why else "**" + ", ".join(why) + "**"))
                failed += [f"{case} N = {n}: {w}" for w in why]
                continue
            o, w_ = one("old", (case, n)), one("new", (case, n))
            diff = agree.get(f"{case}_N{n}.bin")
            if o is None or w_ is None:
                why.append("not run by " + ("the old build" if o is None else "the new build"))
            elif "varies" in (o, w_):
                why.append("iterations or status vary between rounds")
            else:
                if o[0] != w_[0]:
                    why.append("iterations differ")
                if o[1] != w_[1]:
                    why.append("status differs")
            if diff is None:
                why.append("no solutions to compare")
            elif not diff <= tol:
                why.append("solutions differ by more than the tolerance")

            def show(v, i):
                return "-" if v is None else ("varies" if v == "varies" else str(v[i]))

            rows.append((n, case, show(o, 0), show(w_, 0), show(o, 1), show(w_, 1), diff,
                         "ok" if not why else "**" + ", ".join(why) + "**"))
            failed += [f"{case} N = {n}: {w}" for w in why]
    return rows, failed


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("old")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--reps", type=int, default=2000)
    ap.add_argument("--out", default=os.path.join(ROOT, "build-bench", "results"))
    ap.add_argument("--shared", default=os.path.join(ROOT, "..", "shared"))
    ap.add_argument("--cxx", default="clang++")
    ap.add_argument("--cases", default="ipm",
                    help="ipm (default), ocp_admm, dense, all, or a comma-separated list of these and case names")
    ap.add_argument("--solution-tol", type=float, default=None,
                    help="also fail where iterations or status differ or solutions differ by more than this")
    ap.add_argument("--max-case-seconds", type=float, default=None,
                    help="fewer solves (at least 20) for a case whose run would take longer than this")
    a = ap.parse_args()
    cases = select_cases(a.cases)
    only_ipm = all(c in IPM_CASES for c in cases)
    if not only_ipm and not os.path.isfile(os.path.join(a.shared, "data", "dense", "QUADMPC_N10.txt")):
        sys.exit(f"compare_revisions: no dense reference problems under {a.shared}/data/dense")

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
            jobs = [pool.submit(build, a.cxx, old_tree, bins["old"], old_has_change, not only_ipm),
                    pool.submit(build, a.cxx, ROOT, bins["new"], True, not only_ipm)]
            for j in jobs:
                j.result()
        sols = {k: os.path.join(tmp, "sol_" + k) for k in bins}
        for d in sols.values():
            os.makedirs(d)
        # Solves per case: --reps, or fewer where one run would exceed --max-case-seconds (the one-iteration case
        # times blocks of 50 and is fast: never cut).
        reps = {case: a.reps for case in cases}
        if a.max_case_seconds is not None:
            for case in cases:
                if case == "iteration":
                    continue
                probe = run(bins["new"], a.shared, 3, "-", case)
                per_solve = sum(float(r["median_us"]) for r in probe.values()) * 1e-6
                if per_solve > 0:
                    fit = int(a.max_case_seconds / per_solve)
                    reps[case] = max(min(20, a.reps), min(a.reps, fit))
        # Case by case, the builds alternated, so that a drift of the clock falls on both.
        best = {"old": {}, "new": {}}
        iter_rounds = {"old": {}, "new": {}}  # per round: one iteration's cost, from the same process's two cuts
        seen = {"old": {}, "new": {}}  # every round's (iterations, status): a solve that varies run to run shows
        for _ in range(a.rounds):
            for case in cases:
                for k in ("old", "new"):
                    rows_run = run(bins[k], a.shared, reps[case], sols[k], case)
                    if case == "iteration":
                        for n in (10, 20):
                            (t1, i1), (tk, ik) = [(float(rows_run[(c, n)]["median_us"]),
                                                   int(rows_run[(c, n)]["iterations"]))
                                                  for c in ("cold_iter1", "cold_iterk")]
                            iter_rounds[k].setdefault(n, []).append(((tk - t1) / max(ik - i1, 1), f"{i1}->{ik}"))
                        for key, r in rows_run.items():
                            seen[k].setdefault(key, set()).add((int(r["iterations"]), int(r["status"])))
                        continue
                    for key, r in rows_run.items():
                        seen[k].setdefault(key, set()).add((int(r["iterations"]), int(r["status"])))
                        t = float(r["median_us"])
                        if key not in best[k] or t < best[k][key][0]:
                            best[k][key] = (t, int(r["iterations"]), int(r["status"]))
        # The two builds' answers: largest difference relative to the largest entry, per complete case.
        agree = {}
        for name in sorted(os.listdir(sols["old"])):
            other = os.path.join(sols["new"], name)
            if not os.path.exists(other):
                continue
            agree[name] = relative_difference(read_doubles(os.path.join(sols["old"], name)), read_doubles(other))

    def per_iteration(k, n):
        # The median over the rounds of each round's difference (a difference of two fastest medians taken from
        # different rounds would mix two states of the clock).
        vals = sorted(iter_rounds[k][n])
        return vals[len(vals) // 2]

    rows, bad = [], []
    for n in (10, 20):
        for case in cases:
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
            if diff is None:
                continue
            cold = cold_of(case) or case
            same_path = io_ == in_ and best["old"][(cold, n)][1] == best["new"][(cold, n)][1]
            if same_path and not diff <= 1e-9:
                bad.append(f"{case} N = {n}")

    if only_ipm:
        what = (f"RiccatiIpm, {old} (old) against {new_name} (new), the shared MPC problems qp_N10 and qp_N20, "
                f"speed_abs unless named")
    else:
        what = (f"{old} (old) against {new_name} (new): RiccatiIpm (speed_abs unless named) and OcpAdmm on the "
                f"shared MPC problems qp_N10 and qp_N20, the dense solvers on the same problems fully condensed "
                f"(QUADMPC_N10, QUADMPC_N20), each with its default settings unless named")
    lines = [f"{what}; fastest median of {a.rounds} alternated runs of {a.reps} solves each, "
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
    cut = [f"{LABELS[c]}: {reps[c]}" for c in cases if reps[c] != a.reps]
    if cut:
        lines += ["", f"Fewer solves per run where one run would take over {a.max_case_seconds:g} s "
                  "(--max-case-seconds): " + "; ".join(cut) + "."]
    checks, failed = [], []
    if a.solution_tol is not None:
        checks, failed = check_rows(cases, seen, agree, a.solution_tol)
        lines += ["", f"Old against new, case by case (--solution-tol {a.solution_tol:g}): iterations and status of "
                  "every round (any difference fails), and the largest difference of the solutions, primal and "
                  "every multiplier, relative to the largest entry of the old one (above the tolerance fails).", "",
                  "| N | case | iterations old / new | status old / new | solutions differ by (relative) | check |",
                  "| --- | --- | --- | --- | --- | --- |"]
        for n, case, it_o, it_n, st_o, st_n, diff, verdict in checks:
            d = "" if diff is None else f"{diff:.1e}"
            lines.append(f"| {n} | {LABELS.get(case, case)} | {it_o} / {it_n} | {st_o} / {st_n} | {d} | {verdict} |")
    text = "\n".join(lines) + "\n"
    with open(os.path.join(a.out, "revisions.md"), "w") as f:
        f.write(text)
    with open(os.path.join(a.out, "revisions.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["N", "case", "old_us", "old_iterations", "new_us", "new_iterations", "ratio", "solution_diff"])
        for r in rows:
            w.writerow(r)
    if checks:
        with open(os.path.join(a.out, "revisions_check.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["N", "case", "old_iterations", "new_iterations", "old_status", "new_status",
                        "solution_diff", "check"])
            for r in checks:
                w.writerow(r)
    print(text, end="")
    # Where both builds took the same iterations their answers must agree; where the iteration counts differ
    # (a stopping test changed) the difference is the tolerance's and is only reported.
    msgs = []
    if bad:
        msgs.append("same iterations, solutions differ by more than 1e-9 in " + ", ".join(bad))
    if failed:
        msgs.append(f"old and new differ (--solution-tol {a.solution_tol:g}) in " + "; ".join(failed))
    if msgs:
        sys.exit("compare_revisions: " + "\ncompare_revisions: ".join(msgs))


if __name__ == "__main__":
    main()
