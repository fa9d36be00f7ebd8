#!/usr/bin/python3
"""Figures of the experiment report (the paper's figures 6 to 9) from summary.csv, with matplotlib.

usage: plot_experiment.py SUMMARY_CSV OUT_DIR
Writes case<N>_errors.png (lateral and longitudinal min/max/mean/std per day), std_comparison.png and,
when a case has a mask (3: hand-drawn, 4: learned), mask_quality.png (its precision and recall per day).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

CASE_NAMES = {1: "case 1: no update", 2: "case 2: update, no mask", 3: "case 3: update with fixed mask",
              4: "case 4: update with learned mask"}
COLORS = {1: "tab:blue", 2: "tab:red", 3: "tab:green", 4: "tab:purple"}


def load(path):
    rows = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows.setdefault(int(r["case"]), []).append(r)
    for c in rows:
        rows[c].sort(key=lambda r: int(r["day"]))
    return rows


def case_figure(case, rows, out):
    days = [int(r["day"]) for r in rows]
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for ax, key, label in ((axes[0], "lat", "lateral"), (axes[1], "lon", "longitudinal")):
        mean = [float(r[f"{key}_mean_m"]) for r in rows]
        std = [float(r[f"{key}_std_m"]) for r in rows]
        lo = [float(r[f"{key}_min_m"]) for r in rows]
        hi = [float(r[f"{key}_max_m"]) for r in rows]
        ax.vlines(days, lo, hi, color="0.6", lw=1.2, label="min / max")
        ax.errorbar(days, mean, yerr=std, fmt="o", color=COLORS.get(case, "k"), ms=4, capsize=3,
                    label="mean ± std")
        for d, r in zip(days, rows):
            if r["diverged"] == "1":
                ax.annotate("diverged", (d, 0), textcoords="offset points", xytext=(0, 8), ha="center",
                            fontsize=7, color="crimson")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(f"{label} error [m]")
        lim = max(0.3, min(1.5, max(abs(v) for v in lo + hi) * 1.1)) if rows else 0.3
        ax.set_ylim(-lim, lim)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    axes[1].set_xlabel("dataset (day, chronological)")
    axes[0].set_title(f"{CASE_NAMES.get(case, case)}: error statistics per day")
    axes[1].set_xticks(days)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def std_figure(rows, out):
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for ax, key, label in ((axes[0], "lat", "lateral"), (axes[1], "lon", "longitudinal")):
        for case, rs in sorted(rows.items()):
            days = [int(r["day"]) for r in rs]
            std = [100.0 * float(r[f"{key}_std_m"]) for r in rs]
            ax.plot(days, std, "o-", color=COLORS.get(case, "k"), ms=4, label=CASE_NAMES.get(case, case))
        ax.set_ylabel(f"{label} std [cm]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_ylim(bottom=0)
    axes[1].set_xlabel("dataset (day, chronological)")
    axes[0].set_title("Standard deviation of the error, the cases side by side")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def mask_figure(rows, out):
    """Precision and recall of the mask each drive used; False when no case has a mask."""
    cases = {c: [r for r in rs if r.get("mask_cells")] for c, rs in rows.items()}
    cases = {c: rs for c, rs in cases.items() if rs}
    if not cases:
        return False
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for case, rs in sorted(cases.items()):
        days = [int(r["day"]) for r in rs]
        axes[0].plot(days, [float(r["mask_precision"]) for r in rs], "o-", color=COLORS.get(case, "k"), ms=4,
                     label=f"{CASE_NAMES.get(case, case)}: on fixed structures")
        axes[0].plot(days, [float(r["mask_static_precision"]) for r in rs], "x--", color=COLORS.get(case, "k"),
                     ms=4, alpha=0.6, label=f"case {case}: on any static structure")
        axes[1].plot(days, [float(r["mask_recall"]) for r in rs], "o-", color=COLORS.get(case, "k"), ms=4,
                     label=f"{CASE_NAMES.get(case, case)}: exact cell")
        axes[1].plot(days, [float(r["mask_recall_near"]) for r in rs], "x--", color=COLORS.get(case, "k"), ms=4,
                     alpha=0.6, label=f"case {case}: within one cell")
    axes[0].set_ylabel("precision")
    axes[1].set_ylabel("recall (observed outlines)")
    for ax in axes:
        ax.set_ylim(0, 1.02)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[1].set_xlabel("dataset (day, chronological): the mask used that day")
    axes[0].set_title("The fixed mask against the simulator's true fixed structures")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return True


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = load(sys.argv[1])
    out = sys.argv[2]
    for case, rs in rows.items():
        case_figure(case, rs, f"{out}/case{case}_errors.png")
    std_figure(rows, f"{out}/std_comparison.png")
    mask_figure(rows, f"{out}/mask_quality.png")


if __name__ == "__main__":
    main()
