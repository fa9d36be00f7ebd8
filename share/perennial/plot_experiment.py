#!/usr/bin/python3
"""Figures of the experiment report (the paper's figures 6 to 9) from summary.csv, with matplotlib.

usage: plot_experiment.py SUMMARY_CSV OUT_DIR [DIVERGENCE_M]
Writes case<N>_errors.png (lateral and longitudinal min/max/mean/std per day, and the day's occupancy),
std_comparison.png (the std per day of every case, and the occupancy) and, when a case has a mask (3:
hand-drawn, 4: learned), mask_quality.png (its precision and recall per day). DIVERGENCE_M (default 1.0) is
the line over which a day counts as diverged.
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


def occupancy_panel(ax, rows):
    """The share of parking spaces taken each day, as bars (full days are where case 1 failed)."""
    days = [int(r["day"]) for r in rows]
    occ = [100.0 * float(r["occupancy"]) for r in rows]
    ax.bar(days, occ, color="0.75", width=0.7)
    ax.axhline(85.0, color="0.4", lw=0.6, ls="--")
    ax.set_ylim(0, 100)
    ax.set_ylabel("occupancy [%]")
    ax.grid(alpha=0.3, axis="y")


def error_scale(rows):
    """Half-height of an error panel [m]: the case's extremes, at least 0.3 m, at most 1.5 m."""
    vals = [abs(float(r[f"{k}_{e}_m"])) for r in rows for k in ("lat", "lon") for e in ("min", "max")]
    return max(0.3, min(1.5, max(vals) * 1.1)) if vals else 0.3


def case_figure(case, rows, out, scale, common_scale):
    days = [int(r["day"]) for r in rows]
    fig, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True, gridspec_kw={"height_ratios": [3, 3, 1.2]})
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
        if scale > common_scale * 1.2:
            # The scale of the other cases, so a glance does not take this case for one of them.
            for y in (-common_scale, common_scale):
                ax.axhline(y, color="crimson", lw=0.6, ls=":")
        ax.set_ylabel(f"{label} error [m]")
        ax.set_ylim(-scale, scale)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    occupancy_panel(axes[2], rows)
    axes[2].set_xlabel("dataset (day, chronological)")
    title = f"{CASE_NAMES.get(case, case)}: error statistics per day (scale ±{scale:.2f} m)"
    if scale > common_scale * 1.2:
        title += f"\nnote: {scale / common_scale:.1f}x the scale of the other cases (±{common_scale:.2f} m, dotted)"
    axes[0].set_title(title, color="crimson" if scale > common_scale * 1.2 else "k", fontsize=11)
    axes[2].set_xticks(days)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def std_figure(rows, out, divergence_m):
    fig, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True, gridspec_kw={"height_ratios": [3, 3, 1.2]})
    for ax, key, label in ((axes[0], "lat", "lateral"), (axes[1], "lon", "longitudinal")):
        top = 0.0
        for case, rs in sorted(rows.items()):
            kept = [r for r in rs if r["diverged"] != "1"]
            std = [100.0 * float(r[f"{key}_std_m"]) for r in kept]
            top = max([top] + std)
            ax.plot([int(r["day"]) for r in kept], std, "o-", color=COLORS.get(case, "k"), ms=4,
                    label=CASE_NAMES.get(case, case))
        top = max(top * 1.15, 1.0)
        for case, rs in sorted(rows.items()):
            bad = [int(r["day"]) for r in rs if r["diverged"] == "1"]
            if bad:
                ax.plot(bad, [top * 0.97] * len(bad), "x", color=COLORS.get(case, "k"), ms=8, mew=2,
                        label=f"case {case}: diverged (error > {divergence_m:.1f} m)")
        ax.set_ylabel(f"{label} std [cm]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax.set_ylim(0, top)
    first = next(iter(sorted(rows.items())))[1] if rows else []
    occupancy_panel(axes[2], first)
    axes[2].set_xticks([int(r["day"]) for r in first])
    axes[2].set_xlabel("dataset (day, chronological)")
    axes[0].set_title("Standard deviation of the error per day, the cases side by side")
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
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    rows = load(sys.argv[1])
    out = sys.argv[2]
    divergence_m = float(sys.argv[3]) if len(sys.argv) == 4 else 1.0
    scales = {case: error_scale(rs) for case, rs in rows.items()}
    # The common scale: the one most cases share (the smallest), so a case far beyond it is flagged.
    common = min(scales.values()) if scales else 0.3
    for case, rs in rows.items():
        case_figure(case, rs, f"{out}/case{case}_errors.png", scales[case], common)
    std_figure(rows, f"{out}/std_comparison.png", divergence_m)
    mask_figure(rows, f"{out}/mask_quality.png")


if __name__ == "__main__":
    main()
