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
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    k = [float(r["robot.k_1"]) for r in rows]
    fig, ax = plt.subplots(figsize=(6, 3.8))
    ax.plot(k, [float(r["max_delta"]) for r in rows], "o-", label=r"passive joints: max $|\delta_1|, |\delta_2|$")
    ax.plot(k, [float(r["max_tilt"]) for r in rows], "s--", label=r"wheels: max $|u - \pi/2|$")
    ax.set_xscale("log")
    ax.set_xlabel(r"coupling stiffness $k_1 = k_2$ [N m/rad]")
    ax.set_ylabel("largest tilt [rad]")
    ax.set_title("paper_wmr, 10 s: largest tilt against the coupling stiffness")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print(png)


if __name__ == "__main__":
    main()
