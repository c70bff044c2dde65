"""The paper's closed-loop sweep: runs legqp-walk over MPC solvers x horizons x condensing levels x WBC forms x WBC
solvers x scenarios, with the paper's rule of up to three attempts (an attempt that falls is tried again; with
latency `measured` attempts can differ). Results are appended per experiment to results.jsonl and results.csv in
the output folder, so an interrupted sweep resumes where it stopped; every attempt's per-cycle log is kept in
logs/. Method and fields: docs/walking.md ("The sweep")."""

import argparse
import csv
import json
import os
import subprocess
import sys
import time

def compiled(walk):
    """(mpc: {(name, N): [np...]}, wbc: [(form, solver)]) from `legqp-walk --list`."""
    out = subprocess.run([walk, "--list"], check=True, capture_output=True, text=True).stdout
    mpc, wbc = {}, []
    for line in out.splitlines():
        f = line.split()
        if f and f[0] == "mpc":  # mpc  N = 10 np = 3  ipm:speed_abs
            n, np_, name = int(f[3]), int(f[6]), f[7]
            mpc.setdefault((name, n), []).append(np_)
        elif f and f[0] == "wbc":
            wbc.append((f[1], f[2]))
    return mpc, wbc


def experiments(args, mpc, wbc):
    """The experiment list, in a stable order (so that resuming skips the same ids)."""
    names = args.mpc.split(",") if args.mpc else sorted({k[0] for k in mpc})
    out = []
    for n in [int(h) for h in args.horizons.split(",")]:
        for name in names:
            levels = mpc.get((name, n))
            if not levels:
                continue
            if args.np != "all":
                wanted = set()
                for tok in args.np.split(","):
                    wanted.add(n if tok == "N" else int(tok))
                levels = [k for k in levels if k in wanted]
            for k in sorted(levels, reverse=True):
                for form in args.wbc.split(","):
                    for ws in (args.wbc_solvers.split(",") if args.wbc_solvers else sorted({s for f, s in wbc})):
                        if (form, ws) not in wbc:
                            continue
                        for sc in args.scenarios.split(","):
                            eid = f"{sc}-{name}-N{n}-np{k}-{form}-{ws}"
                            out.append(dict(id=eid, scenario=sc, mpc=name, horizon=n, np=k, wbc=form, wbc_solver=ws))
    return out


def done_ids(path):
    ids = set()
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                try:
                    ids.add(json.loads(line)["id"])
                except (ValueError, KeyError):
                    pass  # a line cut by an interruption: that experiment runs again
    return ids


def bar(i, total, t0, label):
    done = i / total if total else 1.0
    el = time.time() - t0
    eta = el / i * (total - i) if i else 0.0
    w = 30
    sys.stderr.write(f"\r[{'#' * int(w * done):<{w}}] {i}/{total}  elapsed {el:5.0f} s  ETA {eta:5.0f} s  {label[:50]:<50}")
    sys.stderr.flush()


CSV_FIELDS = ["id", "scenario", "mpc", "horizon", "np", "wbc", "wbc_solver", "latency", "attempts", "fell",
              "fall_time", "fall_reason", "sim_s", "wall_s", "rtf", "mpc_solves", "mpc_failures", "mpc_mean_us",
              "mpc_median_us", "mpc_p90_us", "mpc_max_us", "mpc_over_10ms", "wbc_mean_us", "wbc_median_us",
              "wbc_failures", "track_vx", "track_vy", "track_wz", "track_z", "track_roll_deg", "track_pitch_deg",
              "power_w", "sfpw_mean", "power_reason", "log", "mpc_inaccurate", "wbc_inaccurate"]


def flat(rec):
    m, w, t = rec.get("mpc_stats", {}), rec.get("wbc_stats", {}), rec.get("tracking", {})
    p = rec.get("power") or {}
    s = p.get("sfpw_mpc") or {}
    return {
        "id": rec["id"], "scenario": rec["scenario"], "mpc": rec["mpc"], "horizon": rec["horizon"], "np": rec["np"],
        "wbc": rec["wbc"], "wbc_solver": rec["wbc_solver"], "latency": rec.get("latency"),
        "attempts": rec["attempts"], "fell": rec.get("fell"), "fall_time": rec.get("fall_time"),
        "fall_reason": rec.get("fall_reason"), "sim_s": rec.get("sim_s"), "wall_s": rec.get("wall_s"),
        "rtf": rec.get("rtf"), "mpc_solves": m.get("solves"), "mpc_failures": m.get("failures"),
        "mpc_inaccurate": m.get("inaccurate"),
        "mpc_mean_us": m.get("mean_us"), "mpc_median_us": m.get("median_us"), "mpc_p90_us": m.get("p90_us"),
        "mpc_max_us": m.get("max_us"), "mpc_over_10ms": m.get("over_10ms"), "wbc_mean_us": w.get("mean_us"),
        "wbc_median_us": w.get("median_us"), "wbc_failures": w.get("failures"),
        "wbc_inaccurate": w.get("inaccurate"), "track_vx": t.get("vx"),
        "track_vy": t.get("vy"), "track_wz": t.get("wz"), "track_z": t.get("z"),
        "track_roll_deg": t.get("roll_deg"), "track_pitch_deg": t.get("pitch_deg"),
        "power_w": p.get("mean_w"), "sfpw_mean": s.get("mean"), "power_reason": rec.get("power_reason"),
        "log": rec.get("log"),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--walk", required=True, help="the legqp-walk binary")
    ap.add_argument("--scenario-dir", required=True)
    ap.add_argument("--out", required=True, help="results folder (resumed when it has results)")
    ap.add_argument("--mpc", default="", help="comma-separated MPC solver names (default: every compiled one)")
    ap.add_argument("--horizons", default="10,20")
    ap.add_argument("--np", default="all", help="'all', or levels: N (sparse), 0 (dense), numbers")
    ap.add_argument("--wbc", default="reduced,full")
    ap.add_argument("--wbc-solvers", default="", help="comma-separated (default: every compiled one)")
    ap.add_argument("--scenarios", default="trot,stand")
    ap.add_argument("--latency", default="measured")
    ap.add_argument("--attempts", type=int, default=3, help="attempts per experiment while it falls (paper: 3)")
    ap.add_argument("--replay", default="", help="the legqp-replay binary: also record one trot per horizon with "
                    "the paper's default and replay it with every selected MPC configuration, cold and warm")
    ap.add_argument("--replay-window", default="", help="SKIP:COUNT: replay only COUNT recorded QPs after the "
                    "first SKIP (default: all of them)")
    ap.add_argument("--list", action="store_true", help="print the experiment list and exit")
    a = ap.parse_args()
    mpc, wbc = compiled(a.walk)
    exps = experiments(a, mpc, wbc)
    if a.list:
        for e in exps:
            print(e["id"])
        return 0
    if not exps:
        sys.exit("sweep: no experiment matches (see --list, and legqp-walk --list for what is compiled)")
    os.makedirs(os.path.join(a.out, "logs"), exist_ok=True)
    jsonl, csvp = os.path.join(a.out, "results.jsonl"), os.path.join(a.out, "results.csv")
    done = done_ids(jsonl)
    todo = [e for e in exps if e["id"] not in done]
    sys.stderr.write(f"sweep: {len(exps)} experiments, {len(exps) - len(todo)} already done, {len(todo)} to run\n")
    new_csv = not os.path.exists(csvp)
    t0 = time.time()
    with open(jsonl, "a") as fj, open(csvp, "a", newline="") as fc:
        wc = csv.DictWriter(fc, fieldnames=CSV_FIELDS)
        if new_csv:
            wc.writeheader()
        for i, e in enumerate(todo):
            bar(i, len(todo), t0, e["id"])
            rec = None
            for attempt in range(1, a.attempts + 1):
                log = os.path.join("logs", f"{e['id']}-{attempt}.csv")
                cmd = [a.walk, "--scenario", os.path.join(a.scenario_dir, e["scenario"] + ".json"), "--mpc", e["mpc"],
                       "--horizon", str(e["horizon"]), "--np", str(e["np"]), "--wbc", e["wbc"], "--wbc-solver",
                       e["wbc_solver"], "--latency", a.latency, "--log", os.path.join(a.out, log), "--quiet"]
                r = subprocess.run(cmd, capture_output=True, text=True)
                if r.returncode != 0:
                    rec = dict(error=r.stderr.strip()[-500:], fell=True)
                else:
                    rec = json.loads(r.stdout.strip().splitlines()[-1])
                rec.update(e)
                rec["attempts"] = attempt
                rec["log"] = log
                if not rec.get("fell"):
                    break
            fj.write(json.dumps(rec) + "\n")
            fj.flush()
            wc.writerow(flat(rec))
            fc.flush()
        bar(len(todo), len(todo), t0, "done")
        sys.stderr.write("\n")
    if a.replay:
        replays(a, exps)
    return 0


def replays(a, exps):
    """Records the trot once per horizon (the paper's default configuration, latency none) and replays the
    recorded QPs with every MPC configuration of the experiment list, cold and warm along the sequence; rows are
    appended to replay.jsonl, resumable like the sweep."""
    path = os.path.join(a.out, "replay.jsonl")
    done = done_ids(path)
    cfgs = sorted({(e["mpc"], e["horizon"], e["np"]) for e in exps})
    todo = [(m, n, k, w) for (m, n, k) in cfgs for w in ("cold", "sequence") if f"{m}-N{n}-np{k}-{w}" not in done]
    sys.stderr.write(f"replay: {2 * len(cfgs)} replays, {2 * len(cfgs) - len(todo)} already done\n")
    t0 = time.time()
    with open(path, "a") as f:
        for i, (m, n, k, w) in enumerate(todo):
            rec = os.path.join(a.out, f"record-trot-N{n}.jsonl")
            if not os.path.exists(rec):
                subprocess.run([a.walk, "--scenario", os.path.join(a.scenario_dir, "trot.json"), "--horizon", str(n),
                                "--latency", "none", "--record", rec, "--quiet"], check=True, capture_output=True)
            bar(i, len(todo), t0, f"replay {m} N={n} np={k} {w}")
            window = []
            if a.replay_window:
                skip, count = a.replay_window.split(":")
                window = ["--skip", skip, "--count", count]
            r = subprocess.run([a.replay, "--qps", rec, "--solver", m, "--np", str(k), "--warm", w] + window,
                               capture_output=True, text=True)
            row = json.loads(r.stdout) if r.returncode == 0 else dict(error=r.stderr.strip()[-300:])
            row.update(id=f"{m}-N{n}-np{k}-{w}", mpc=m, horizon=n, np=k, warm=w)
            f.write(json.dumps(row) + "\n")
            f.flush()
        bar(len(todo), len(todo), t0, "done")
        sys.stderr.write("\n")


if __name__ == "__main__":
    sys.exit(main())
