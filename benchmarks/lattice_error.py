#!/usr/bin/env python3
"""The renderer's ray-lattice error: how far (in pixels) a ray interpolated bilinearly between
undistorted lattice nodes reprojects from the pixel it stands for, for square cells of a given
side, over a 640 x 480 plumb_bob camera with f = 320 px (the demo camera's intrinsics).

Usage: benchmarks/lattice_error.py [CELL_PX ...]   (default: 4 8)
Prints the worst error over cell centres on a grid of the image, for the demo lens
(k1 = -0.04, k2 = 0.008) and a strong one (k1 = -0.25, k2 = 0.06, p1 = 0.002, p2 = -0.001).
"""
import math
import sys

F, CX, CY, W, H = 320.0, 320.0, 240.0, 640, 480
LENSES = {"demo (k1 = -0.04)": (-0.04, 0.008, 0.0, 0.0),
          "strong (k1 = -0.25)": (-0.25, 0.06, 0.002, -0.001)}


def distort(lens, x, y):
    k1, k2, p1, p2 = lens
    r2 = x * x + y * y
    radial = 1 + r2 * (k1 + r2 * k2)
    return (x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
            y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y)


def undistort(lens, u, v):
    xd, yd = (u - CX) / F, (v - CY) / F
    x, y = xd, yd
    for _ in range(300):  # damped fixed point, to convergence
        dx, dy = distort(lens, x, y)
        x -= 0.5 * (dx - xd)
        y -= 0.5 * (dy - yd)
    return x, y


def worst_error(lens, cell):
    worst = 0.0
    for u0 in range(0, W - cell, 23):
        for v0 in range(0, H - cell, 19):
            a, b = undistort(lens, u0, v0), undistort(lens, u0 + cell, v0)
            c, d = undistort(lens, u0, v0 + cell), undistort(lens, u0 + cell, v0 + cell)
            x = (a[0] + b[0] + c[0] + d[0]) / 4  # the cell centre, bilinearly
            y = (a[1] + b[1] + c[1] + d[1]) / 4
            px, py = distort(lens, x, y)
            err = math.hypot(px * F + CX - (u0 + cell / 2), py * F + CY - (v0 + cell / 2))
            worst = max(worst, err)
    return worst


if __name__ == "__main__":
    cells = [int(a) for a in sys.argv[1:]] or [4, 8]
    for name, lens in LENSES.items():
        print(name, " ".join(f"{c} px cells: {worst_error(lens, c):.4f} px" for c in cells))
