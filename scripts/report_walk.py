"""Writes report/index.md from a closed-loop sweep (scripts/sweep_walk.py's results.jsonl and logs/): the paper's
Fig. 3 (mean MPC time against Np, per solver, trotting), Fig. 4 (normalised histograms of MPC times, trotting
against standing), Fig. 5 (WBC time per cycle), Table III (SFPW, or the solve frequency 1/t where no power can be
read), the tracking table and the machine. Every number is read from the sweep; nothing is estimated."""

import collections
import csv
import json
import os
import platform
import statistics
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(folder):
    recs = []
    with open(os.path.join(folder, "results.jsonl")) as f:
        for line in f:
            try:
                recs.append(json.loads(line))
            except ValueError:
                pass
    return recs


def log_times(folder, rec):
    path = os.path.join(folder, rec.get("log", ""))
    if not rec.get("log") or not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return [float(r["total_us"]) for r in csv.DictReader(f)]


def machine():
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} logical cores, {platform.system()} {platform.release()}"


def is_trot(r):
    return r["scenario"].startswith("trot")


def is_stand(r):
    return r["scenario"].startswith("stand")


def mean_mpc_us(r):
    return (r.get("mpc_stats") or {}).get("mean_us")


def fig3(recs, out):
    """Mean MPC total time against Np per solver, trot, one panel per horizon; failed runs marked."""
    horizons = sorted({r["horizon"] for r in recs})
    fig, axes = plt.subplots(1, len(horizons), figsize=(6 * len(horizons), 4.5), squeeze=False)
    for ax, n in zip(axes[0], horizons):
        by = collections.defaultdict(list)
        for r in recs:
            if r["horizon"] == n and is_trot(r) and mean_mpc_us(r) is not None:
                by[r["mpc"]].append(r)
        for name, rs in sorted(by.items()):
            # One point per Np: the mean over the WBC configurations of that Np.
            pts = collections.defaultdict(list)
            fell = collections.defaultdict(bool)
            for r in rs:
                pts[r["np"]].append(mean_mpc_us(r))
                fell[r["np"]] |= bool(r.get("fell"))
            xs = sorted(pts)
            ys = [statistics.mean(pts[x]) for x in xs]
            line, = ax.semilogy(xs, ys, "o-", label=name, ms=4)
            for x, y in zip(xs, ys):
                if fell[x]:
                    ax.semilogy([x], [y], "x", color="red", ms=10, mew=2)
        ax.set_title(f"N = {n}, trot (x: the robot fell)")
        ax.set_xlabel("Np (0: fully condensed, N: sparse)")
        ax.set_ylabel("mean MPC time per cycle [us]")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig3_time_vs_np.png"), dpi=90)
    plt.close(fig)


def fig4(recs, folder, out):
    """Normalised histograms of MPC cycle times, trot against stand, per solver configuration."""
    cfgs = sorted({(r["mpc"], r["horizon"], r["np"]) for r in recs})
    cfgs = [c for c in cfgs if any(is_stand(r) for r in recs if (r["mpc"], r["horizon"], r["np"]) == c)]
    if not cfgs:
        return []
    cols = 3
    rows = (len(cfgs) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 3 * rows), squeeze=False)
    peaks = []
    for ax, c in zip(axes.flat, cfgs):
        for sc, pick, color in (("trot", is_trot, "tab:blue"), ("stand", is_stand, "tab:orange")):
            ts = []
            for r in recs:
                if (r["mpc"], r["horizon"], r["np"]) == c and pick(r):
                    ts += log_times(folder, r)
                    break
            if ts:
                ax.hist(ts, bins=60, density=True, alpha=0.55, color=color, label=sc)
                if sc == "trot":
                    peaks.append((c, count_peaks(ts)))
        ax.set_title(f"{c[0]} N={c[1]} Np={c[2]}", fontsize=9)
        ax.set_xlabel("MPC time per cycle [us]", fontsize=8)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(cfgs):]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig4_histograms.png"), dpi=80)
    plt.close(fig)
    return peaks


def count_peaks(ts, bins=40):
    """Modes of a histogram: local maxima holding at least 5 % of the samples within their +-1 bins."""
    lo, hi = min(ts), sorted(ts)[int(0.99 * (len(ts) - 1))]
    if hi <= lo:
        return 1
    h = [0] * bins
    for t in ts:
        if t <= hi:
            h[min(bins - 1, int((t - lo) / (hi - lo) * bins))] += 1
    n = len(ts)
    peaks = 0
    for i in range(bins):
        left = h[i - 1] if i > 0 else -1
        right = h[i + 1] if i + 1 < bins else -1
        if h[i] > left and h[i] >= right and sum(h[max(0, i - 1):i + 2]) >= 0.05 * n:
            peaks += 1
    return peaks


def fig5(recs, out):
    """Mean WBC time per cycle per solver, reduced against full TSID."""
    by = collections.defaultdict(list)
    for r in recs:
        w = r.get("wbc_stats") or {}
        if w.get("mean_us") is not None:
            by[(r["wbc_solver"], r["wbc"])].append(w["mean_us"])
    solvers = sorted({k[0] for k in by})
    if not solvers:
        return {}
    fig, ax = plt.subplots(figsize=(8, 4))
    width = 0.38
    res = {}
    for j, form in enumerate(("reduced", "full")):
        ys = [statistics.mean(by[(s, form)]) if by.get((s, form)) else 0.0 for s in solvers]
        ax.bar([i + (j - 0.5) * width for i in range(len(solvers))], ys, width, label=f"{form} TSID")
        for s in solvers:
            if by.get((s, form)):
                res[(s, form)] = statistics.mean(by[(s, form)])
    ax.set_xticks(range(len(solvers)))
    ax.set_xticklabels(solvers, rotation=20, fontsize=8)
    ax.set_ylabel("mean WBC time per cycle [us]")
    ax.legend()
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig5_wbc.png"), dpi=90)
    plt.close(fig)
    return res


def replay_table(folder):
    """The recorded trot's QPs (the paper's default configuration recorded them) replayed by each configuration,
    cold and warm along the sequence: the fair comparison on a closed loop's own QPs."""
    path = os.path.join(folder, "replay.jsonl")
    if not os.path.exists(path):
        return []
    rows = []
    with open(path) as f:
        for line in f:
            try:
                rows.append(json.loads(line))
            except ValueError:
                pass
    L = ["", "## Replay: the trot's recorded MPC QPs, solved again by each configuration", "",
         "Recorded by the paper's default configuration (sparse `ipm:speed_abs`, latency none). Times are condense "
         "+ solve + expand per QP; `warm` sequence starts each solve from the previous one's solution. `QPs` counts "
         "the QPs replayed, after `skip` recorded ones (scripts/bench replays a window of the recording).", "",
         "`inaccurate` counts the QPs whose solver passed its own exit test but not the KKT contract (KKT residual "
         "of the original problem above the solver's tolerance, 1e-6 at the defaults: docs/status.md); they are "
         "applied, not failures. `largest KKT` is over the `solved` ones.", "",
         "| MPC | N | Np | start | skip | QPs | failures | inaccurate | median us | p90 us | max us | "
         "mean iterations | largest KKT | warm / cold median |",
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    cold = {(r["mpc"], r["horizon"], r["np"]): r for r in rows if r.get("warm") == "cold" and "error" not in r}
    for r in sorted(rows, key=lambda r: (r["horizon"], r["mpc"], -r["np"], r.get("warm") != "cold")):
        if "error" in r:
            L.append(f"| {r['mpc']} | {r['horizon']} | {r['np']} | {r['warm']} | | error: {r['error'][:80]} |"
                     " | | | | | | | |")
            continue
        c = cold.get((r["mpc"], r["horizon"], r["np"]))
        ratio = f"{r['median_us'] / c['median_us']:.2f}" if r["warm"] == "sequence" and c and c["median_us"] else ""
        L.append(f"| {r['mpc']} | {r['horizon']} | {r['np']} | {r['warm']} | {r.get('skip', 0)} | {r['problems']} | "
                 f"{r['failures']} | {r.get('inaccurate', '')} | "
                 f"{r['median_us']:.0f} | {r['p90_us']:.0f} | {r['max_us']:.0f} | {r['iterations_mean']:.2f} | "
                 f"{r['max_kkt']:.1e} | {ratio} |")
    # The claim that warm starts pay for the active-set solvers along a closed loop's QPs, checked on these rows.
    active = [r for r in rows if "error" not in r and r.get("warm") == "sequence" and
              any(k in r["mpc"] for k in ("active-set", "goldfarb"))]
    if active:
        L += ["", "Warm-started replays against cold ones, active-set solvers (median time ratio; mean iterations "
                  "warm / cold):", ""]
        for r in sorted(active, key=lambda r: (r["horizon"], r["mpc"], r["np"])):
            c = cold.get((r["mpc"], r["horizon"], r["np"]))
            if not c or not c["median_us"]:
                continue
            ratio = r["median_us"] / c["median_us"]
            verdict = ("faster" if ratio < 0.9 else "slower" if ratio > 1.1 else
                       "no different (within 10 %)")
            L.append(f"- `{r['mpc']}` N = {r['horizon']}, Np = {r['np']}: warm {ratio:.2f} of cold, {verdict}; "
                     f"iterations {r['iterations_mean']:.2f} / {c['iterations_mean']:.2f}"
                     + (" (cold needs at most about one working-set change per QP on average, so there is little "
                        "for a warm start to save, and B changes every cycle, so the factorisation cannot be kept)"
                        if c["iterations_mean"] < 2.5 and verdict != "faster" else ""))
    return L


def np_trend_line(name, n, pts):
    """Finding 1 for one solver and horizon: its time at each level {Np: us}, whether it falls as Np grows, and how
    much slower the slowest level below N/2 is than the fastest at or above it."""
    xs = sorted(pts)
    ys = [pts[x] for x in xs]
    mono = all(a >= b for a, b in zip(ys, ys[1:]))
    lo = [y for x, y in zip(xs, ys) if x < n / 2]
    hi = [y for x, y in zip(xs, ys) if x >= n / 2]
    ratio = (max(lo) / min(hi)) if lo and hi else float("nan")
    return (f"{name} N={n}: " + ", ".join(f"Np={x}: {y:.0f} us" for x, y in zip(xs, ys)) +
            f" ({'falls monotonically with Np' if mono else 'not monotonic'}; slowest level below N/2 is "
            f"{ratio:.1f}x the fastest at or above it)")


def isolated_np_lines(results):
    """Finding 1 on scripts/bench's condensing table (condensing.csv): median time against Np per IPM mode."""
    path = os.path.join(results, "condensing.csv")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "solved"]
    lines = []
    for mode in sorted({r["mode"] for r in rows}):
        for n in sorted({int(r["N"]) for r in rows}):
            pts = {int(r["Np"]): float(r["median_us"]) for r in rows if r["mode"] == mode and int(r["N"]) == n
                   and int(r["Np"]) > 0}
            if len(pts) < 3:
                continue
            lines.append(np_trend_line(f"ipm:{mode}", n, pts))
    return lines


def findings(recs, peaks, wbc, isolated=None):
    """Each of the paper's statements beside what this sweep measured: confirmed, refuted, or not testable here."""
    out = []
    ok = [r for r in recs if is_trot(r) and not r.get("fell") and mean_mpc_us(r)]

    def best(n):
        rs = [r for r in ok if r["horizon"] == n]
        return min(rs, key=mean_mpc_us) if rs else None

    # 1. Time against Np, for every solver measured at three or more stage-wise levels.
    lines = []
    for name in sorted({r["mpc"] for r in ok}):
        for n in sorted({r["horizon"] for r in ok}):
            pts = {}
            for r in ok:
                if r["mpc"] == name and r["horizon"] == n and r["np"] > 0:
                    pts.setdefault(r["np"], []).append(mean_mpc_us(r))
            if len(pts) >= 3:
                lines.append(np_trend_line(name, n, {x: statistics.mean(v) for x, v in pts.items()}))
    if not lines and isolated:
        lines = isolated_np_lines(isolated)
        if lines:
            lines[0] = "on the isolated condensing table (one reference QP per horizon, cold, condense + solve + " \
                       "expand), since this sweep ran no solver at three or more levels: " + lines[0]
    out.append("1. *Solve time rises as Np falls, steeply below N/2.* " +
               ("Measured " + "; ".join(lines) + "." if lines else
                "Not testable on this sweep: no solver was run at three or more stage-wise levels (scripts/sweep "
                "--full runs them)."))
    # 2. Fastest solver per horizon.
    parts = []
    for n in sorted({r["horizon"] for r in ok}):
        b = best(n)
        if b:
            parts.append(f"N = {n}: {b['mpc']} at Np = {b['np']} ({mean_mpc_us(b):.0f} us mean)")
    out.append("2. *Which solver is fastest* (the paper: HPIPM partially condensed; DAQP competitive at N = 10). "
               + ("Measured, lowest mean MPC time of a trot that did not fall: " + "; ".join(parts) + "."
                  if parts else "Not testable: no trot run that did not fall."))
    # 3. Dense active-set solvers against the sparse Riccati IPM.
    parts = []
    for n in sorted({r["horizon"] for r in ok}):
        ipm = [mean_mpc_us(r) for r in ok if r["horizon"] == n and r["mpc"].startswith("ipm:") and r["np"] == n]
        for name in ("dual-active-set", "online-active-set:mpc"):
            d = [mean_mpc_us(r) for r in ok if r["horizon"] == n and r["mpc"] == name]
            if ipm and d:
                parts.append(f"{name} at N = {n}: {statistics.mean(d) / min(ipm):.1f}x the sparse IPM")
    out.append("3. *Dense active-set solvers are competitive only at N = 10.* " +
               ("Measured: " + "; ".join(parts) + "." if parts else "Not testable: no dense active-set run."))
    # 4. Histogram modes.
    if peaks:
        out.append("4. *One histogram peak for the IPM, two for active-set and ADMM when trotting.* Measured modes "
                   "of the trot histograms: " + "; ".join(f"{c[0]} N={c[1]} Np={c[2]}: {p}" for c, p in peaks) +
                   " (a mode: a local maximum holding 5 % of the samples within +-1 of 40 bins).")
    # 5. WBC.
    if wbc:
        worst = max(wbc.items(), key=lambda kv: kv[1])
        fails = sum((r.get("wbc_stats") or {}).get("failures", 0) or 0 for r in recs)
        out.append(f"5. *Any dense solver is fine for the WBC.* Measured: the slowest WBC configuration takes "
                   f"{worst[1]:.0f} us per cycle ({worst[0][0]}, {worst[0][1]} TSID) against the 2000 us of a "
                   f"500 Hz cycle, with {fails} failed WBC cycles over all experiments.")
    return out


def isolated_section(results):
    """The isolated-QP results of scripts/bench (legqp_bench_ocp, legqp_bench_wbc), as tables."""
    L = ["", "## Isolated QPs (scripts/bench)", "",
         f"From `{results}`: each solver entry on the shared reference MPC problems, cold, warm (the QP with its "
         "dynamics offset or gradient perturbed by 1 %, from the unperturbed solution) and cold* (that perturbed QP "
         "solved cold), "
         "and the WBC QP per cycle on recorded states. Medians over the timed solves.", ""]
    ref = os.path.join(results, "reference.csv")
    if os.path.exists(ref):
        with open(ref) as f:
            rows = list(csv.DictReader(f))
        L += ["| solver | mode | problem | N | Np | start | median us | p90 us | iterations | status | max KKT |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for r in rows:
            kkt = max(float(r[k]) for k in ("kkt_stat", "kkt_eq", "kkt_ineq", "kkt_comp"))
            L.append(f"| {r['solver']} | {r['mode']} | {r['problem']} | {r['N']} | {r['Np']} | {r['start']} | "
                     f"{float(r['median_us']):.1f} | {float(r['p90_us']):.1f} | {r['iterations']} | {r['status']} | "
                     f"{kkt:.1e} |")
        L += [""]
    wbc = os.path.join(results, "wbc_gbench.json")
    if os.path.exists(wbc):
        with open(wbc) as f:
            bench = json.load(f).get("benchmarks", [])
        L += ["| WBC solver | form | state | start | build us | solve us | total us | max KKT |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for b in bench:
            parts = b["name"].split("/")
            if len(parts) < 5 or b.get("run_type") != "iteration":
                continue
            L.append(f"| {parts[1]} | {parts[2]} | {parts[3]} | {parts[4]} | {b.get('build_us', float('nan')):.1f} | "
                     f"{b.get('solve_us', float('nan')):.1f} | {b['real_time']:.1f} | {b.get('kkt', float('nan')):.1e} |")
        L += [""]
    revisions = os.path.join(results, "revisions.md")
    if os.path.exists(revisions):
        # scripts/compare_revisions.py's table: RiccatiIpm of the revision before the speed work against this one.
        with open(revisions) as f:
            L += ["### RiccatiIpm before and after the speed work, side by side (compare_revisions.py)", ""] + \
                f.read().rstrip().split("\n")
        L += [""]
    peak = os.path.join(results, "peak.md")
    if os.path.exists(peak):
        # legqp_bench_peak's table as it wrote it: the FMA peak, the dense-block flops of an IPM iteration and the
        # fraction of the peak the two IPMs reach (docs/benchmarks.md, "Flops and this machine's peak").
        with open(peak) as f:
            L += ["### Flops against this machine's peak (legqp_bench_peak)", ""] + f.read().rstrip().split("\n")
        L += [""]
    return L


def main():
    args = sys.argv[1:]
    isolated = None
    if "--isolated" in args:
        i = args.index("--isolated")
        isolated = args[i + 1]
        del args[i:i + 2]
    folder, out = args[0], args[1]
    os.makedirs(out, exist_ok=True)
    recs = [r for r in load(folder) if "error" not in r]
    errs = [r for r in load(folder) if "error" in r]
    fig3(recs, out)
    peaks = fig4(recs, folder, out)
    wbc = fig5(recs, out)
    L = ["# legqp closed-loop benchmark", "", f"Machine: {machine()}.", ""]
    L += [f"{len(recs)} experiments from `{folder}` ({len(errs)} that did not run). Every number below is measured "
          "in this sweep; wall-clock times depend on the machine and its load.", ""]
    L += ["## Fig. 3: MPC time against Np (trot)", "", "![Fig. 3](fig3_time_vs_np.png)", ""]
    L += ["## Fig. 4: MPC time histograms, trot against stand", "", "![Fig. 4](fig4_histograms.png)", ""]
    if peaks:
        L += ["| configuration | modes of the trot histogram |", "| --- | --- |"]
        L += [f"| {c[0]} N={c[1]} Np={c[2]} | {p} |" for c, p in peaks]
        L += [""]
    L += ["## Fig. 5: WBC time per cycle", "", "![Fig. 5](fig5_wbc.png)", ""]
    if wbc:
        L += ["| WBC solver | form | mean us |", "| --- | --- | --- |"]
        L += [f"| {s} | {f} | {v:.1f} |" for (s, f), v in sorted(wbc.items())]
        L += [""]
    L += ["## Table III: solve frequency per watt", ""]
    have_power = any((r.get("power") or {}).get("mean_w") for r in recs)
    reasons = sorted({r.get("power_reason") or "legqp-walk reported no power" for r in recs if not r.get("power")})
    if not have_power:
        L += ["No power could be read on this machine (" + "; ".join(reasons) + "), so the table gives the solve "
              "frequency 1 / t (mean over the MPC cycles of each experiment) instead of SFPW. No watt figure is "
              "estimated.", ""]
    L += ["| scenario | MPC | N | Np | WBC | fell | attempts | mean MPC us | " +
          ("mean SFPW [Hz/W]" if have_power else "solve frequency 1/t [Hz]") + " |",
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in recs:
        m = mean_mpc_us(r)
        p = r.get("power") or {}
        val = ((p.get("sfpw_mpc") or {}).get("mean") if have_power else (1e6 / m if m else None))
        L.append(f"| {r['scenario']} | {r['mpc']} | {r['horizon']} | {r['np']} | {r['wbc']} {r['wbc_solver']} | "
                 f"{'yes' if r.get('fell') else 'no'} | {r.get('attempts')} | {m:.0f} | "
                 f"{'n/a' if val is None else f'{val:.1f}'} |" if m else
                 f"| {r['scenario']} | {r['mpc']} | {r['horizon']} | {r['np']} | {r['wbc']} | ? | ? | ? | ? |")
    L += ["", "## Tracking", "", "| scenario | MPC | N | Np | WBC | vx | vy | wz | z | roll deg | pitch deg |",
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in recs:
        t = r.get("tracking") or {}
        L.append(f"| {r['scenario']} | {r['mpc']} | {r['horizon']} | {r['np']} | {r['wbc']} {r['wbc_solver']} | "
                 + " | ".join(f"{t.get(k, float('nan')):.3f}" for k in ("vx", "vy", "wz", "z", "roll_deg", "pitch_deg"))
                 + " |")
    L += replay_table(folder)
    L += ["", "## The paper's findings, on these data", ""] + findings(recs, peaks, wbc, isolated)
    if isolated:
        L += isolated_section(isolated)
    with open(os.path.join(out, "index.md"), "w") as f:
        f.write("\n".join(L) + "\n")
    print(os.path.join(out, "index.md"))


if __name__ == "__main__":
    main()
