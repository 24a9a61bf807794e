"""libigl's ARAP (energy SPOKES, iterated to convergence) on a mesh written by the physics
test: reads 'V x y', 'F a b c', 'B i x y' (handle vertex and its target) lines, prints 'x y'
per vertex. Exits 3 with a message when libigl is not installed (pip install libigl)."""
import sys

try:
    import igl
    import numpy as np
except ImportError:
    print("libigl is not installed (pip install libigl)", file=sys.stderr)
    sys.exit(3)

V, F, B, T = [], [], [], []
for line in open(sys.argv[1]):
    p = line.split()
    if p[0] == "V":
        V.append([float(p[1]), float(p[2])])
    elif p[0] == "F":
        F.append([int(p[1]), int(p[2]), int(p[3])])
    elif p[0] == "B":
        B.append(int(p[1]))
        T.append([float(p[2]), float(p[3])])
V = np.array(V, dtype=np.float64)
F = np.array(F, dtype=np.int64)
b = np.array(B, dtype=np.int32)
bc = np.array(T, dtype=np.float64)
data = igl.ARAPData()
data.energy = igl.ARAP_ENERGY_TYPE_SPOKES
data.max_iter = int(sys.argv[2]) if len(sys.argv) > 2 else 2000
igl.arap_precomputation(V, F, 2, b, data)
U0 = V.copy()
U0[b] = bc
U = igl.arap_solve(bc, data, U0)
for x, y in U:
    print(f"{float(x)!r} {float(y)!r}")
