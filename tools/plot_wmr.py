#!/usr/bin/env python3
"""Plot a three-wheeled robot run the way the paper does (Chakraborty & Ghosal 2005, figures 8-11).

Usage: python3 tools/plot_wmr.py OUTDIR [--terrain rig/terrains/hills.asc]

Reads OUTDIR/trajectory.csv (header row; the columns listed in REQUIRED, others are ignored) and
writes into OUTDIR:
  fig8_tilts.png        tilt angles delta_1, delta_2 of the passive joints vs t (paper figure 8)
  fig9_constraints.png  constraint satisfaction vs t:                         (paper figure 9)
                        holonomic (closure) and velocity residuals on a log axis, and the errors
                        of the three distances between wheel centres (paper eq. 23) relative to
                        their values at t = 0
  fig10_loci.png        loci of the three contact points, the three wheel centres and the
                        platform centre: 3-D view, top view (over terrain contours when --terrain
                        is given) and heights vs t                            (paper figure 10)
  fig11_slip.png        slip velocity components at each wheel's contact vs t, and the slip
                        speeds on a log axis                                  (paper figure 11)
The terrain is an ESRI ASCII grid (.asc). Any missing file or column: one-line error, exit 2.
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# The terrain reader and the figure helpers are the single-wheel plotter's, so both tools read
# .asc grids and frame the loci identically (importing it also selects the Agg backend).
import plot_wheel  # noqa: E402
from plot_wheel import InputError, _square_window, paper_title, read_esri_ascii  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after selecting the backend)

PROG = "plot_wmr.py"

WHEELS = (1, 2, 3)
WHEEL_COLOURS = {1: "tab:blue", 2: "tab:orange", 3: "tab:green"}
PAIRS = ((1, 2), (2, 3), (3, 1))

REQUIRED = (
    ["t", "delta_1", "delta_2", "x_c", "y_c", "z_c"]
    + [f"{c}{k}" for k in WHEELS
       for c in ("xw", "yw", "zw", "xc", "yc", "zc", "slip_x", "slip_y", "slip_z")]
    + ["residual_velocity", "residual_holonomic"]
)


def read_trajectory(path):
    """The robot's columns (REQUIRED) from the CSV, by plot_wheel's reader."""
    return plot_wheel.read_trajectory(path, REQUIRED)


def _semilogy_clipped(ax, t, y, **kw):
    """semilogy of y >= 0 with exact zeros (and anything below) clipped to half the smallest
    positive value, so they show at the bottom of the axis instead of vanishing. Returns the
    floor used, or None when nothing is positive (then a linear plot is drawn)."""
    pos = y[np.isfinite(y) & (y > 0)]
    if not pos.size:
        ax.plot(t, y, **kw)
        return None
    floor = pos.min() * 0.5
    ax.semilogy(t, np.maximum(y, floor), **kw)
    return floor


def plot_tilts(d, out):
    fig, ax = plt.subplots(figsize=(8, 5))
    t = d["t"]
    ax.plot(t, d["delta_1"], lw=1.4, color=WHEEL_COLOURS[1], label=r"$\delta_1$ (wheel 1 link)")
    ax.plot(t, d["delta_2"], lw=1.4, color=WHEEL_COLOURS[2], label=r"$\delta_2$ (wheel 2 link)")
    ax.axhline(0.0, color="k", lw=0.6, alpha=0.5)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"tilt angle $\delta$ [rad]")
    sec = ax.secondary_yaxis("right", functions=(np.degrees, np.radians))
    sec.set_ylabel(r"$\delta$ [deg]")
    ax.set_title(r"passive tilt joints of the rear wheels (wheel 3 has none)", fontsize=9)
    ax.legend(loc="best", fontsize=8)
    ax.grid(True, alpha=0.3)
    paper_title(fig, 8, r"variation of the tilt angles $\delta_1$, $\delta_2$, robot")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def centre_distances(d):
    """{(i, j): |wheel centre i - wheel centre j|(t)} for the three pairs."""
    return {(i, j): np.sqrt((d[f"xw{i}"] - d[f"xw{j}"]) ** 2 + (d[f"yw{i}"] - d[f"yw{j}"]) ** 2
                            + (d[f"zw{i}"] - d[f"zw{j}"]) ** 2)
            for i, j in PAIRS}


def plot_constraints(d, out):
    fig, (axh, axv, axd) = plt.subplots(3, 1, figsize=(8, 9.5), sharex=True)
    t = d["t"]

    for ax, col, colour, label, what in [
            (axh, "residual_holonomic", "tab:purple", r"$\max|\Phi(q)|$",
             "holonomic residual: closure equations (eq. 23 as wheel pose equality)"),
            (axv, "residual_velocity", "tab:brown", r"$\max|\Psi(q)\,\dot q|$",
             "velocity residual: no-slip and differentiated closure rows")]:
        y = d[col]
        floor = _semilogy_clipped(ax, t, y, color=colour, lw=1.0, label=label)
        note = f"max {np.nanmax(y):.3g}"
        if floor is not None and np.any(y < floor):
            note += f"; zeros drawn at {floor:.2g}"
        ax.set_title(f"{what}: {note}", fontsize=9)
        ax.set_ylabel(label + " (log)" if floor is not None else label)
        ax.legend(loc="upper left", fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
    axh.set_ylabel(r"$\max|\Phi(q)|$ [m, -] (log)")
    axv.set_ylabel(r"$\max|\Psi\dot q|$ [m/s, rad/s] (log)")

    worst = 0.0
    for (i, j), dist in centre_distances(d).items():
        err = dist - dist[0]
        worst = max(worst, float(np.nanmax(np.abs(err))))
        axd.plot(t, err, lw=1.0, label=rf"$d_{{{i}{j}}} - d_{{{i}{j}}}(0)$, "
                                       rf"$d_{{{i}{j}}}(0)$ = {dist[0]:.4f} m")
    axd.set_ylabel(r"$d_{ij}(t) - d_{ij}(0)$ [m]")
    axd.set_xlabel("t [s]")
    axd.set_title(f"errors of the distances between wheel centres, paper eq. 23 "
                  f"(max |error| {worst:.3g} m)", fontsize=9)
    axd.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    axd.legend(loc="best", fontsize=8)
    axd.grid(True, alpha=0.3)

    paper_title(fig, 9, "satisfaction of the constraints, robot")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def _draw_terrain(fig, ax3, axt, terrain, xlim, ylim):
    """The part of the terrain grid under the window: a surface in the 3-D view, filled contours
    (with a colour bar) in the top view; a note in red if the path lies outside the grid."""
    tx, ty, tz = terrain
    ix = np.where((tx >= xlim[0]) & (tx <= xlim[1]))[0]
    iy = np.where((ty >= ylim[0]) & (ty <= ylim[1]))[0]
    if ix.size >= 2 and iy.size >= 2:
        sx, sy = tx[ix[0]:ix[-1] + 1], ty[iy[0]:iy[-1] + 1]
        sz = tz[iy[0]:iy[-1] + 1, ix[0]:ix[-1] + 1]
        X, Y = np.meshgrid(sx, sy)
        step = max(1, int(max(sz.shape) / 60))
        ax3.plot_surface(X[::step, ::step], Y[::step, ::step], sz[::step, ::step],
                         cmap="terrain", alpha=0.3, linewidth=0, antialiased=True)
        cs = axt.contourf(X, Y, sz, levels=20, cmap="terrain", alpha=0.6)
        axt.contour(X, Y, sz, levels=20, colors="k", linewidths=0.3, alpha=0.5)
        fig.colorbar(cs, ax=axt, label="terrain height z [m]", shrink=0.85)
    else:
        axt.text(0.5, 0.02, "path lies outside the terrain grid", transform=axt.transAxes,
                 ha="center", color="red")


def plot_loci(d, terrain, out):
    fig = plt.figure(figsize=(14, 10))
    gs = fig.add_gridspec(2, 2, height_ratios=[1.5, 1])
    ax3 = fig.add_subplot(gs[0, 0], projection="3d")
    axt = fig.add_subplot(gs[0, 1])
    axz = fig.add_subplot(gs[1, :])
    t = d["t"]
    xs = [d[f"{c}{k}"] for k in WHEELS for c in ("xw", "xc")] + [d["x_c"]]
    ys = [d[f"{c}{k}"] for k in WHEELS for c in ("yw", "yc")] + [d["y_c"]]
    xlim, ylim = _square_window(xs, ys)

    if terrain is not None:
        _draw_terrain(fig, ax3, axt, terrain, xlim, ylim)

    for k in WHEELS:
        c = WHEEL_COLOURS[k]
        xw, yw, zw = d[f"xw{k}"], d[f"yw{k}"], d[f"zw{k}"]
        xc, yc, zc = d[f"xc{k}"], d[f"yc{k}"], d[f"zc{k}"]
        ax3.plot(xw, yw, zw, color=c, lw=1.6, label=f"wheel {k} centre")
        ax3.plot(xc, yc, zc, color=c, lw=1.2, ls="--", label=f"wheel {k} contact")
        axt.plot(xw, yw, color=c, lw=1.6, label=f"wheel {k} centre")
        axt.plot(xc, yc, color=c, lw=1.2, ls="--", label=f"wheel {k} contact")
        axz.plot(t, zw, color=c, lw=1.4, label=rf"wheel {k} centre $z_{{w{k}}}$")
        axz.plot(t, zc, color=c, lw=1.2, ls="--", label=rf"wheel {k} contact $z_{{c{k}}}$")
    ax3.plot(d["x_c"], d["y_c"], d["z_c"], color="k", lw=1.8, label="platform centre")
    axt.plot(d["x_c"], d["y_c"], color="k", lw=1.8, label="platform centre")
    axz.plot(t, d["z_c"], color="k", lw=1.8, label=r"platform centre $z_c$")

    # The triangle of wheel centres at the start and at the end, to show the robot's pose.
    for i, (row, mk, txt) in enumerate([(0, "o", "start"), (-1, "s", "end")]):
        px = [d[f"xw{k}"][row] for k in WHEELS + (1,)]
        py = [d[f"yw{k}"][row] for k in WHEELS + (1,)]
        pz = [d[f"zw{k}"][row] for k in WHEELS + (1,)]
        style = dict(color="0.25", lw=0.9, ls=":" if row == 0 else "-.")
        ax3.plot(px, py, pz, **style)
        axt.plot(px, py, **style, label=f"wheel-centre triangle at {txt}")
        ax3.scatter([d["x_c"][row]], [d["y_c"][row]], [d["z_c"][row]], color="k", s=18, marker=mk)
        axt.plot(d["x_c"][row], d["y_c"][row], "k" + mk, ms=5)

    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]", labelpad=8)
    ax3.set_xlim(*xlim)
    ax3.set_ylim(*ylim)
    ax3.set_box_aspect((1, 1, 0.6))
    ax3.set_title("3-D view (platform centre: o start, square end)", fontsize=10)

    axt.set_xlim(*xlim)
    axt.set_ylim(*ylim)
    axt.set_aspect("equal", adjustable="box")
    axt.set_xlabel("x [m]")
    axt.set_ylabel("y [m]")
    axt.set_title("top view" + (" over terrain contours" if terrain is not None else ""),
                  fontsize=10)
    axt.grid(True, alpha=0.3)

    axz.set_xlabel("t [s]")
    axz.set_ylabel("height z [m]")
    axz.set_title("heights vs time (contact heights are the terrain height under each wheel)",
                  fontsize=10)
    axz.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8)
    axz.grid(True, alpha=0.3)

    # One legend for the 3-D and top views, above them, so it hides none of the loci.
    handles, labels = axt.get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.96), ncol=5,
               fontsize=8, frameon=False)
    paper_title(fig, 10, "loci of the contact points, wheel centres and platform centre, robot")
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    fig.savefig(out, dpi=120)
    plt.close(fig)


def plot_slip(d, out):
    fig, axes = plt.subplots(4, 1, figsize=(8, 11), sharex=True,
                             gridspec_kw={"height_ratios": [1, 1, 1, 1.2]})
    t = d["t"]
    for ax, k in zip(axes, WHEELS):
        for comp, colour in [("x", "tab:blue"), ("y", "tab:orange"), ("z", "tab:green")]:
            ax.plot(t, d[f"slip_{comp}{k}"], lw=1.1, color=colour,
                    label=rf"$v_{{{comp},{k}}}$")
        ax.set_ylabel(f"wheel {k} slip [m/s]")
        ax.set_title(f"wheel {k}: velocity of its material point at the contact "
                     "(no slip: all zero)", fontsize=9)
        ax.legend(loc="upper right", fontsize=8, ncol=3)
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))

    axn = axes[-1]
    worst = []
    any_log = False
    norms = {k: np.sqrt(d[f"slip_x{k}"] ** 2 + d[f"slip_y{k}"] ** 2 + d[f"slip_z{k}"] ** 2)
             for k in WHEELS}
    pos = np.concatenate([n[np.isfinite(n) & (n > 0)] for n in norms.values()])
    floor = pos.min() * 0.5 if pos.size else None
    for k in WHEELS:
        n = norms[k]
        worst.append(f"{np.nanmax(n):.3g}")
        if floor is not None:
            axn.semilogy(t, np.maximum(n, floor), color=WHEEL_COLOURS[k], lw=0.7, alpha=0.85,
                         label=rf"$|v_{{slip,{k}}}|$")
            any_log = True
        else:
            axn.plot(t, n, color=WHEEL_COLOURS[k], lw=1.0, label=rf"$|v_{{slip,{k}}}|$")
    axn.set_ylabel(r"$|v_{slip}|$ [m/s]" + (" (log)" if any_log else ""))
    axn.set_xlabel("t [s]")
    note = f"max per wheel {', '.join(worst)} m/s"
    if floor is not None:
        note += f"; zeros drawn at {floor:.2g}"
    axn.set_title(f"slip speeds ({note})", fontsize=9)
    axn.legend(loc="upper right", fontsize=8, ncol=3)
    axn.grid(True, which="both", alpha=0.3)

    paper_title(fig, 11, "components of slip velocity at the three wheel-ground contacts")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    ap.add_argument("outdir", help="run directory holding trajectory.csv; PNGs are written here")
    ap.add_argument("--terrain", help="ESRI ASCII grid (.asc) to draw under the loci (fig. 10)")
    args = ap.parse_args(argv)
    try:
        data = read_trajectory(os.path.join(args.outdir, "trajectory.csv"))
        terrain = read_esri_ascii(args.terrain) if args.terrain else None
        outs = []
        for name, fn in [("fig8_tilts.png", lambda p: plot_tilts(data, p)),
                         ("fig9_constraints.png", lambda p: plot_constraints(data, p)),
                         ("fig10_loci.png", lambda p: plot_loci(data, terrain, p)),
                         ("fig11_slip.png", lambda p: plot_slip(data, p))]:
            path = os.path.join(args.outdir, name)
            try:
                fn(path)
            except OSError as e:
                raise InputError(f"cannot write '{path}': {e.strerror}")
            outs.append(path)
    except InputError as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 2
    print(f"{PROG}: wrote " + ", ".join(outs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
