"""M, Christoffel C and G of one arm in SymPy, two ways, against `armcheck derive`.

naive: sin/cos expressions, world-frame Jacobians, Lagrange, sympy.expand (run in
       a child process under a timeout);
ring:  the same algorithm in SymPy's sparse polynomial ring QQ[s_i, c_i, (m_i)],
       every product reduced modulo s_i^2 + c_i^2 - 1;
derive: `armcheck derive --terms M,C,G` (wall time of the process, and the
       derivation time it reports).

The arm is read from `armcheck info --json`, so all three see the same numbers.
"""

import argparse
import json
import math
import subprocess
import sys
import time

import sympy as sp
from sympy.polys.rings import ring
from sympy.polys.domains import QQ


def load(armcheck, urdf):
    return json.loads(subprocess.check_output([armcheck, "info", urdf, "--json"]))


def rpy_matrix(r, p, y):
    cr, sr, cp, sp_, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [
        [cy * cp, cy * sp_ * sr - sy * cr, cy * sp_ * cr + sy * sr],
        [sy * cp, sy * sp_ * sr + cy * cr, sy * sp_ * cr - cy * sr],
        [-sp_, cp * sr, cp * cr],
    ]


def exact(x, direction=False):
    """0/±1 within a few ulps for rotation entries; else the decimal's exact value."""
    if direction and abs(x - round(x)) <= 8 * sys.float_info.epsilon:
        return sp.Integer(round(x))
    return sp.Rational(repr(float(x)))


class Naive:
    def __init__(self, n, symbolic_masses):
        self.q = sp.symbols(f"q1:{n + 1}")
        self.m = sp.symbols(f"m1:{n + 1}") if symbolic_masses else None

    def num(self, x):
        return x

    def cos(self, j):
        return sp.cos(self.q[j])

    def sin(self, j):
        return sp.sin(self.q[j])

    def mul(self, a, b):
        return a * b

    def diff(self, p, j):
        return sp.diff(p, self.q[j])

    def finish(self, p):
        return sp.expand(p)


class Ring:
    def __init__(self, n, symbolic_masses):
        names = [f"s{j}" for j in range(n)] + [f"c{j}" for j in range(n)]
        if symbolic_masses:
            names += [f"m{j + 1}" for j in range(n)]
        self.R, *gens = ring(",".join(names), QQ)
        self.s, self.c = gens[:n], gens[n : 2 * n]
        self.m = gens[2 * n :] if symbolic_masses else None
        self.ideal = [self.s[j] ** 2 + self.c[j] ** 2 - 1 for j in range(n)]

    def num(self, x):
        return self.R(QQ(int(x.p), int(x.q)))

    def cos(self, j):
        return self.c[j]

    def sin(self, j):
        return self.s[j]

    def mul(self, a, b):
        return (a * b).rem(self.ideal)

    def diff(self, p, j):
        return (p.diff(self.c[j]) * (-self.s[j]) + p.diff(self.s[j]) * self.c[j]).rem(self.ideal)

    def finish(self, p):
        return p


def derive(arm, alg):
    """Lagrange with world-frame Jacobians: M, C (Christoffel) and G."""
    n = arm["dof"]
    mul, num = alg.mul, alg.num
    zero = num(sp.Integer(0))

    def add(*xs):
        out = zero
        for x in xs:
            out = out + x
        return out

    def matmul(a, b):
        return [[add(*(mul(a[i][k], b[k][j]) for k in range(3))) for j in range(3)] for i in range(3)]

    def matvec(a, v):
        return [add(*(mul(a[i][k], v[k]) for k in range(3))) for i in range(3)]

    R = [[num(sp.Integer(int(i == j))) for j in range(3)] for i in range(3)]
    p = [zero, zero, zero]
    coms, rots, axes = [], [], []
    for j, joint in enumerate(arm["joints"]):
        o = joint["origin"]
        R0 = [[num(exact(x, True)) for x in row] for row in rpy_matrix(*o["rpy"])]
        p = [a + b for a, b in zip(p, matvec(R, [num(exact(x)) for x in o["xyz"]]))]
        u = [exact(x, True) for x in joint["axis"]]
        c, s = alg.cos(j), alg.sin(j)
        one = num(sp.Integer(1))
        K = [[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]]
        rot = [
            [num(u[a] * u[b]) * (one - c) + (c if a == b else zero) + num(sp.Integer(K[a][b])) * s for b in range(3)]
            for a in range(3)
        ]
        R = matmul(matmul(R, R0), rot)
        link = arm["links"][j + 1]
        com = [a + b for a, b in zip(p, matvec(R, [num(exact(x)) for x in link["com"]]))]
        coms.append(com)
        rots.append(R)
        axes.append(matvec(R, [num(x) for x in u]))
    g = [num(exact(x)) for x in arm["gravity"]]
    M = [[zero] * n for _ in range(n)]
    V = zero
    for k in range(n):
        link = arm["links"][k + 1]
        mass = alg.m[k] if alg.m is not None else num(exact(link["mass"]))
        Jv = [[alg.diff(coms[k][a], j) if j <= k else zero for j in range(n)] for a in range(3)]
        Jw = [[axes[j][a] if j <= k else zero for j in range(n)] for a in range(3)]
        I = [[num(exact(x)) for x in row] for row in link["inertia"]]
        Rk = rots[k]
        Iw = matmul(matmul(Rk, I), [[Rk[b][a] for b in range(3)] for a in range(3)])
        for i in range(k + 1):
            for j in range(i, k + 1):
                lin = add(*(mul(Jv[a][i], Jv[a][j]) for a in range(3)))
                ang = add(*(mul(Jw[a][i], add(*(mul(Iw[a][b], Jw[b][j]) for b in range(3)))) for a in range(3)))
                M[i][j] = M[i][j] + mul(mass, lin) + ang
        V = V - mul(mass, add(*(mul(g[a], coms[k][a]) for a in range(3))))
    for i in range(n):
        for j in range(i):
            M[i][j] = M[j][i]
    M = [[alg.finish(x) for x in row] for row in M]
    D = [[[alg.diff(M[i][j], k) for j in range(n)] for i in range(n)] for k in range(n)]
    C = [
        [
            [alg.finish((D[k][i][j] + D[j][i][k] - D[i][j][k]) * num(sp.Rational(1, 2))) for k in range(n)]
            for j in range(n)
        ]
        for i in range(n)
    ]
    G = [alg.finish(alg.diff(V, i)) for i in range(n)]
    return M, C, G


def timed(arm, kind, symbolic_masses):
    alg = (Naive if kind == "naive" else Ring)(arm["dof"], symbolic_masses)
    t = time.perf_counter()
    derive(arm, alg)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("urdf")
    ap.add_argument("--armcheck", default="target/release/armcheck")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds for the naive way")
    ap.add_argument("--symbolic-masses", action="store_true")
    ap.add_argument("--only", choices=["naive", "ring"], help=argparse.SUPPRESS)
    args = ap.parse_args()
    arm = load(args.armcheck, args.urdf)
    if args.only:
        print(timed(arm, args.only, args.symbolic_masses))
        return
    label = "symbolic masses" if args.symbolic_masses else "numeric geometry"
    print(f"{arm['name']} ({arm['dof']} joints), M, C (Christoffel, all entries), G, {label}")
    cmd = [sys.executable, __file__, args.urdf, "--armcheck", args.armcheck, "--only", "naive"]
    if args.symbolic_masses:
        cmd.append("--symbolic-masses")
    try:
        naive = float(subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout, check=True).stdout)
        naive_text = f"{naive:.3f} s"
    except subprocess.TimeoutExpired:
        naive = None
        naive_text = f"> {args.timeout:.0f} s (timeout)"
    ring_s = min(timed(arm, "ring", args.symbolic_masses) for _ in range(3))
    symbols = "mass" if args.symbolic_masses else "none"
    best_wall, best_inner = math.inf, math.inf
    for _ in range(5):
        t = time.perf_counter()
        out = subprocess.check_output([args.armcheck, "derive", args.urdf, "--terms", "M,C,G", "--symbols", symbols, "--json"])
        best_wall = min(best_wall, time.perf_counter() - t)
        best_inner = min(best_inner, json.loads(out)["stats"]["seconds"])
    print(f"  sympy naive (expand)       {naive_text}")
    print(f"  sympy sparse ring          {ring_s:.4f} s")
    print(f"  armcheck derive (process)  {best_wall:.4f} s")
    print(f"  armcheck derive (algebra)  {best_inner * 1e3:.3f} ms")
    print(f"  ratio ring / derive algebra: {ring_s / best_inner:.1f}x; ring / derive process: {ring_s / best_wall:.1f}x")
    if naive is not None:
        print(f"  ratio naive / derive algebra: {naive / best_inner:.0f}x")


if __name__ == "__main__":
    main()
