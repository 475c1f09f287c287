"""The largest tilt of the paper's robot against the coupling stiffness, from the table of
docs/examples/sweep_k.toml:  python3 docs/examples/plot_sweep_k.py out/sweep_k.csv [OUT.png]"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    table = sys.argv[1] if len(sys.argv) > 1 else "out/sweep_k.csv"
    png = sys.argv[2] if len(sys.argv) > 2 else table.rsplit(".", 1)[0] + ".png"
    with open(table, newline="") as f:
        rows = list(csv.DictReader(f))
    k = [float(r["robot.k_1"]) for r in rows]
    fig, ax = plt.subplots(figsize=(6.4, 4))
    for col, style, label in (("max_delta", "o-", r"passive joints: max $|\delta_1|, |\delta_2|$"),
                              ("max_tilt", "s--", r"wheels: max $|u - \pi/2|$")):
        ax.plot(k, [float(r[col]) for r in rows], style, label=label)
    # a run that stopped (a wheel fell): its largest tilt up to the stop, marked
    bad = [(x, float(r["max_tilt"]), r) for x, r in zip(k, rows) if r["status"] != "ok"]
    if bad:
        ax.plot([b[0] for b in bad], [b[1] for b in bad], "rx", ms=10, mew=2,
                label="stopped: " + ", ".join(sorted({b[2]["status"] for b in bad})))
        for x, y, r in bad:
            ax.annotate(f"t = {float(r['t_end']):.1f} s", (x, y), textcoords="offset points", xytext=(-14, -14), fontsize=7)
    ax.set_xscale("log")
    ax.set_xticks(k, [f"{x:g}" for x in k], fontsize=8)
    ax.minorticks_off()
    ax.set_xlabel(r"coupling stiffness $k_1 = k_2$ [N m/rad]")
    ax.set_ylabel("largest tilt [rad]")
    ax.set_title("paper_wmr, 10 s: largest tilt against the coupling stiffness", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print(png)


if __name__ == "__main__":
    main()
