"""Makes samples/cat-grid.txt: the nodes of samples/astronaut-grid.txt carried towards the cat by
scipy's thin-plate RBF through the feature points (astronaut.txt -> cat.txt, plus the 8 border
points), border nodes kept on the border. The full carry folds cells (the astronaut's body is
squeezed into the cat's bottom rows), so the nodes go the largest fraction s of the way that
leaves every cell unfolded (bisection; `warpmorph warp --from-grid ... --to-grid ...` reports no
fold). Run from the repository root:
    python3 samples/make_cat_grid.py
"""
import numpy as np
from scipy.interpolate import RBFInterpolator


def points(path):
    rows = [l.split("#")[0].replace(",", " ").split() for l in open(path)]
    return np.array([[float(r[0]), float(r[1])] for r in rows if r])


W = H = 512
c = (W - 1) / 2
border = np.array([(0, 0), (c, 0), (W - 1, 0), (W - 1, c), (W - 1, H - 1), (c, H - 1), (0, H - 1), (0, c)])
a = np.vstack([points("samples/astronaut.txt"), border])
b = np.vstack([points("samples/cat.txt"), border])
lines = open("samples/astronaut-grid.txt").read().split("\n")
cols, rows = map(int, lines[0].split()[1:])
g = points_from = np.array([[float(v) for v in l.split()] for l in lines[1:] if l and not l.startswith("#")])
moved = RBFInterpolator(a, b, kernel="thin_plate_spline")(g)
G = g.reshape(rows, cols, 2)
T = moved.reshape(rows, cols, 2)
T[:, 0, 0], T[:, -1, 0] = G[:, 0, 0], G[:, -1, 0]  # left and right columns stay on the border
T[0, :, 1], T[-1, :, 1] = G[0, :, 1], G[-1, :, 1]  # top and bottom rows too
T = np.clip(T, 0, W - 1)


def area(a, b, c):
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def folds(P):
    """Cells where both diagonal splits have a flipped triangle (warpmorph's own rule)."""
    n = 0
    for j in range(rows - 1):
        for i in range(cols - 1):
            def splits(Q):
                p00, p10, p11, p01 = Q[j, i], Q[j, i + 1], Q[j + 1, i + 1], Q[j + 1, i]
                return [[area(p00, p10, p11), area(p00, p11, p01)], [area(p00, p10, p01), area(p10, p11, p01)]]
            s0, s1 = splits(G), splits(P)
            flips = [any(s1[k][t] == 0 or np.sign(s1[k][t]) != np.sign(s0[k][t]) for t in range(2)) for k in range(2)]
            n += all(flips)
    return n


lo, hi = 0.0, 1.0
for _ in range(30):
    mid = 0.5 * (lo + hi)
    lo, hi = (mid, hi) if folds(G + mid * (T - G)) == 0 else (lo, mid)
s_way = 0.98 * lo  # a margin, so rounding to 2 decimals cannot fold a cell
P = G + s_way * (T - G)
out = ["grid %d %d" % (cols, rows),
       "# cat.png: the astronaut grid carried %.3f of the way to the cat by a thin-plate RBF (scipy)" % s_way,
       "# through the feature points, border nodes on the border (samples/make_cat_grid.py)"]
for j in range(rows):
    out.append("# row %d" % j)
    for i in range(cols):
        out.append("%.2f %.2f" % tuple(P[j, i]))
open("samples/cat-grid.txt", "w").write("\n".join(out) + "\n")
print("carried", s_way)
