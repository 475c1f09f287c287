#!/usr/bin/env python3
"""Write rig/terrains/hills.asc: smooth rolling hills on a 10 m x 10 m square.

Closed formula (x, y in metres, heights in metres):

    z(x, y) = 2
              + 0.16 sin(2 pi x / 6 + 0.5) cos(2 pi y / 7 - 0.3)
              + 0.04 sin(2 pi (x + 0.6 y) / 6 + 1.1)
              + 0.14 exp(-((x - 6.5)^2 + (y - 4)^2) / (2 * 1.2^2))

sampled at the nodes x = -1, -0.9, ..., 9 and y = -5, ..., 5 (101 x 101; xllcenter = -1,
yllcenter = -5, cellsize = 0.1). The square is centred near the paper's start point (4, 0.5):
in this project's frames the paper's initial rates roll the wheel toward -y. The output is an
ESRI ASCII grid, rows north (y = 5) to south (y = -5), values printed with %.17g (full precision: see below). No randomness: running the script
again rewrites the same bytes.

Usage: python3 tools/make_dem.py [--out PATH]   (default: rig/terrains/hills.asc in the repo)
"""
import argparse
import math
import os

N = 101          # nodes per side
H = 0.1          # node spacing, m
I0, J0 = -10, -50  # index of the south-west node: x from -1 to 9 m, y from -5 to 5 m
NODATA = -9999


def height(x, y):
    """The closed formula of the module docstring."""
    return (2.0
            + 0.16 * math.sin(2 * math.pi * x / 6 + 0.5) * math.cos(2 * math.pi * y / 7 - 0.3)
            + 0.04 * math.sin(2 * math.pi * (x + 0.6 * y) / 6.0 + 1.1)
            + 0.14 * math.exp(-((x - 6.5) ** 2 + (y - 4.0) ** 2) / (2 * 1.2 ** 2)))


def render():
    lines = [f"ncols {N}", f"nrows {N}", "xllcenter %g" % (I0 / 10.0), "yllcenter %g" % (J0 / 10.0), f"cellsize {H}",
             f"NODATA_value {NODATA}"]
    for r in range(N):              # north to south
        j = J0 + N - 1 - r
        y = j / 10.0                # exact decimal node coordinates, no accumulated rounding
        lines.append(" ".join("%.17g" % height(i / 10.0, y) for i in range(I0, I0 + N)))
    return "\n".join(lines) + "\n"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default = os.path.join(here, os.pardir, "rig", "terrains", "hills.asc")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.normpath(default))
    args = ap.parse_args()
    text = render()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w", newline="\n") as f:
        f.write(text)
    zs = [height(i / 10.0, j / 10.0) for j in range(J0, J0 + N) for i in range(I0, I0 + N)]
    print(f"wrote {args.out}: {N} x {N}, z in [{min(zs):.4f}, {max(zs):.4f}] m")


if __name__ == "__main__":
    main()
