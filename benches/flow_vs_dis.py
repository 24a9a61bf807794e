#!/usr/bin/env python3
"""Optical flow of warpmorph against OpenCV's DISOpticalFlow (PRESET_MEDIUM) on synthetic pairs
with known motion (a photo and the same photo rotated 5 degrees, scaled 1.05, bent by a smooth
12 px bump, moved 7 px): mean end-point error against the truth, and the time of the flow both
ways, one thread each. With --morph it also checks `morph --auto` at t = 0.5 against the true
half-way warp (PSNR).

    python3 benches/flow_vs_dis.py [--size 1024] [--bin target/release/warpmorph] [--morph]

Needs numpy and opencv-python-headless; says so and exits 0 when they are missing.
"""
import argparse, os, subprocess, sys, tempfile, time

try:
    import numpy as np
    import cv2
except ImportError as e:
    print(f"skipped: {e} (pip install opencv-python-headless)")
    sys.exit(0)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def motions(n):
    c = (n - 1) / 2.0
    def affine(m):
        return lambda x, y: (m[0, 0] * x + m[0, 1] * y + m[0, 2] - x, m[1, 0] * x + m[1, 1] * y + m[1, 2] - y)
    def rot(deg):
        return affine(cv2.getRotationMatrix2D((c, c), deg, 1.0))
    def scale(k):
        return affine(cv2.getRotationMatrix2D((c, c), 0.0, k))
    def bump(amp):
        s = n / 6.0
        def f(x, y):
            g = amp * np.exp(-((x - c * 0.9) ** 2 + (y - c * 1.1) ** 2) / (2 * s * s))
            return g * 0.8, g * 0.6
        return f
    def shift(dx, dy):
        return lambda x, y: (np.full_like(x, dx), np.full_like(y, dy))
    return {
        "rotation 5°": (rot(5.0), rot(2.5)),
        "scale 1.05": (scale(1.05), scale(1.025)),
        "bump 12 px": (bump(12.0), bump(6.0)),
        "shift 7 px": (shift(7.0, 0.0), shift(3.5, 0.0)),
    }


def warp_forward(img, disp):
    """img moved by the forward displacement disp (x -> x + disp(x)): each output pixel y reads
    A at the x with x + disp(x) = y (fixed-point inversion)."""
    h, w = img.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    x, y = xx.copy(), yy.copy()
    for _ in range(60):
        dx, dy = disp(x, y)
        x, y = xx - dx, yy - dy
    return cv2.remap(img, x.astype(np.float32), y.astype(np.float32), cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT)


def read_flo(path):
    with open(path, "rb") as f:
        assert f.read(4) == b"PIEH"
        w, h = np.frombuffer(f.read(8), "<i4")
        return np.frombuffer(f.read(), "<f4").reshape(h, w, 2)


def epe(flow, truth, mask):
    d = np.sqrt(((flow - truth) ** 2).sum(-1))
    return float(d[mask].mean())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--bin", default=os.path.join(ROOT, "target/release/warpmorph"))
    ap.add_argument("--morph", action="store_true")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    n = args.size
    a = cv2.imread(os.path.join(ROOT, "samples/astronaut.png"))
    a = cv2.resize(a, (n, n), interpolation=cv2.INTER_CUBIC)
    tmp = tempfile.mkdtemp()
    pa = os.path.join(tmp, "a.png")
    cv2.imwrite(pa, a)
    ga = cv2.cvtColor(a, cv2.COLOR_BGR2GRAY)
    yy, xx = np.mgrid[0:n, 0:n].astype(np.float64)
    dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
    worse = 0
    print(f"{n}x{n}, one thread; EPE in px over pixels whose truth stays in the frame (10 px margin)")
    for name, (disp, half) in motions(n).items():
        b = warp_forward(a, disp)
        pb = os.path.join(tmp, "b.png")
        cv2.imwrite(pb, b)
        gb = cv2.cvtColor(b, cv2.COLOR_BGR2GRAY)
        tu, tv = disp(xx, yy)
        truth = np.dstack([tu, tv])
        tx, ty = xx + tu, yy + tv
        mask = (tx >= 10) & (tx <= n - 11) & (ty >= 10) & (ty <= n - 11) & (xx >= 10) & (xx <= n - 11) & (yy >= 10) & (yy <= n - 11)
        t0 = time.perf_counter()
        fd = dis.calc(ga, gb, None)
        dis.calc(gb, ga, None)
        t_dis = time.perf_counter() - t0
        flo = os.path.join(tmp, "f.flo")
        flo_back = os.path.join(tmp, "g.flo")
        t0 = time.perf_counter()
        subprocess.run([args.bin, "flow", pa, pb, "--raw", flo, "--threads", "1", "-q"], check=True)
        subprocess.run([args.bin, "flow", pb, pa, "--raw", flo_back, "--threads", "1", "-q"], check=True)
        t_wm = time.perf_counter() - t0
        fw = read_flo(flo)
        e_wm, e_dis = epe(fw, truth, mask), epe(fd, truth, mask)
        worse += e_wm > e_dis
        line = (f"{name:12s} EPE warpmorph {e_wm:.3f}  DIS medium {e_dis:.3f}   both ways: warpmorph {t_wm * 1000:.0f} ms "
                f"(two processes, PNG decoding included), DIS {t_dis * 1000:.0f} ms, ratio {t_wm / t_dis:.2f}")
        if args.morph and name in ("rotation 5°", "bump 12 px"):
            mid = os.path.join(tmp, "mid.png")
            subprocess.run([args.bin, "morph", pa, pb, "--auto", "--at", "0.5", "-o", mid, "-q"], check=True)
            got = cv2.imread(mid).astype(np.float64)
            want = warp_forward(a, half).astype(np.float64)
            m = 24
            mse = ((got[m:-m, m:-m] - want[m:-m, m:-m]) ** 2).mean()
            line += f"   morph --auto t=0.5 PSNR {10 * np.log10(255 ** 2 / mse):.1f} dB"
        print(line, flush=True)
    print("no worse than DIS on every pair" if worse == 0 else f"worse than DIS on {worse} pairs")


if __name__ == "__main__":
    main()
