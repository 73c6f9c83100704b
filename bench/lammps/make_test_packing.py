#!/usr/bin/env python3
"""Make a dense periodic 2d packing of polydisperse disks as a granbend
assembly CSV (v1), for testing the LAMMPS benchmark without granbend.

Diameters are drawn uniformly from [dmin, dmax] (default 0.56-1.7), the disks
are put on a jittered square lattice in a periodic square cell sized for the
requested packing fraction, and the soft-disk energy sum (overlap^2)/2 is then
minimised with FIRE (overdamped inertial relaxation). At a packing fraction a
little above 2d jamming (~0.84 for this polydispersity) this gives a
mechanically stable packing where each disk touches about 4 neighbours with
small overlaps (relative overlap ~1e-3). All velocities are zero.

Standard library only; 4096 disks take about a minute.
"""

import argparse
import math
import random
import sys


def build_pairs(x, y, d, lx, ly, skin):
    """All pairs with centre distance < (di+dj)/2 + skin (cell list)."""
    n = len(x)
    cut = max(d) + skin
    ncx = max(1, int(lx / cut))
    ncy = max(1, int(ly / cut))
    cells = {}
    for i in range(n):
        cx = int(x[i] / lx * ncx) % ncx
        cy = int(y[i] / ly * ncy) % ncy
        cells.setdefault((cx, cy), []).append(i)
    pairs = []
    for (cx, cy), members in cells.items():
        neigh = set()
        for ox in (-1, 0, 1):
            for oy in (-1, 0, 1):
                neigh.add(((cx + ox) % ncx, (cy + oy) % ncy))
        for key in neigh:
            other = cells.get(key)
            if not other:
                continue
            for i in members:
                xi, yi, ri = x[i], y[i], 0.5 * d[i]
                for j in other:
                    if j <= i:
                        continue
                    dx = xi - x[j]
                    dy = yi - y[j]
                    dx -= lx * round(dx / lx)
                    dy -= ly * round(dy / ly)
                    c = ri + 0.5 * d[j] + skin
                    if dx * dx + dy * dy < c * c:
                        pairs.append((i, j))
    return pairs


def forces(x, y, d, lx, ly, pairs):
    n = len(x)
    fx = [0.0] * n
    fy = [0.0] * n
    energy = 0.0
    contacts = 0
    overlap_sum = 0.0
    for i, j in pairs:
        dx = x[i] - x[j]
        dy = y[i] - y[j]
        dx -= lx * round(dx / lx)
        dy -= ly * round(dy / ly)
        rsq = dx * dx + dy * dy
        rs = 0.5 * (d[i] + d[j])
        if rsq >= rs * rs:
            continue
        r = math.sqrt(rsq)
        ov = rs - r
        energy += 0.5 * ov * ov
        contacts += 1
        overlap_sum += ov / rs
        f = ov / r
        fx[i] += f * dx
        fy[i] += f * dy
        fx[j] -= f * dx
        fy[j] -= f * dy
    return fx, fy, energy, contacts, overlap_sum


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", help="CSV file to write")
    ap.add_argument("-n", type=int, default=4096, help="number of disks (default 4096)")
    ap.add_argument("--dmin", type=float, default=0.56)
    ap.add_argument("--dmax", type=float, default=1.7)
    ap.add_argument("--phi", type=float, default=0.85, help="packing fraction (default 0.85)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-iter", type=int, default=4000)
    ap.add_argument("--ftol", type=float, default=1e-6,
                    help="stop when the largest net force (units of k*d) is below this")
    args = ap.parse_args(argv)

    rng = random.Random(args.seed)
    n = args.n
    d = [rng.uniform(args.dmin, args.dmax) for _ in range(n)]
    area = sum(math.pi * di * di / 4.0 for di in d)
    lx = ly = math.sqrt(area / args.phi)

    side = math.ceil(math.sqrt(n))
    a = lx / side
    sites = [(ix, iy) for ix in range(side) for iy in range(side)]
    rng.shuffle(sites)
    x = [0.0] * n
    y = [0.0] * n
    for i in range(n):
        ix, iy = sites[i]
        x[i] = ((ix + 0.5 + rng.uniform(-0.25, 0.25)) * a) % lx
        y[i] = ((iy + 0.5 + rng.uniform(-0.25, 0.25)) * a) % ly

    # FIRE minimisation, unit masses, k = 1
    dt_max, dt = 0.5, 0.1
    alpha0, alpha = 0.1, 0.1
    n_pos = 0
    vx = [0.0] * n
    vy = [0.0] * n
    skin = 0.3
    pairs = build_pairs(x, y, d, lx, ly, skin)
    xref, yref = x[:], y[:]
    fx, fy, energy, contacts, ovs = forces(x, y, d, lx, ly, pairs)
    fmax = max(math.hypot(a_, b_) for a_, b_ in zip(fx, fy))
    it = 0
    for it in range(1, args.max_iter + 1):
        power = sum(fx[i] * vx[i] + fy[i] * vy[i] for i in range(n))
        if power > 0.0:
            vnorm = math.sqrt(sum(vx[i] ** 2 + vy[i] ** 2 for i in range(n)))
            fnorm = math.sqrt(sum(fx[i] ** 2 + fy[i] ** 2 for i in range(n))) or 1.0
            for i in range(n):
                vx[i] = (1 - alpha) * vx[i] + alpha * fx[i] / fnorm * vnorm
                vy[i] = (1 - alpha) * vy[i] + alpha * fy[i] / fnorm * vnorm
            n_pos += 1
            if n_pos > 5:
                dt = min(dt * 1.1, dt_max)
                alpha *= 0.99
        else:
            n_pos = 0
            dt *= 0.5
            alpha = alpha0
            vx = [0.0] * n
            vy = [0.0] * n
        for i in range(n):  # semi-implicit Euler
            vx[i] += dt * fx[i]
            vy[i] += dt * fy[i]
            x[i] += dt * vx[i]
            y[i] += dt * vy[i]
        # rebuild the pair list when some disk moved more than skin/2
        moved = max((x[i] - xref[i]) ** 2 + (y[i] - yref[i]) ** 2 for i in range(n))
        if moved > (0.5 * skin) ** 2:
            for i in range(n):
                x[i] %= lx
                y[i] %= ly
            pairs = build_pairs(x, y, d, lx, ly, skin)
            xref, yref = x[:], y[:]
        fx, fy, energy, contacts, ovs = forces(x, y, d, lx, ly, pairs)
        fmax = max(math.hypot(a_, b_) for a_, b_ in zip(fx, fy))
        if it % 200 == 0:
            print(f"iter {it}: energy/N={energy / n:.3e} fmax={fmax:.3e} "
                  f"contacts/disk={2 * contacts / n:.3f}", file=sys.stderr)
        if fmax < args.ftol:
            break

    for i in range(n):
        x[i] %= lx
        y[i] %= ly
    mean_rel_overlap = ovs / contacts if contacts else 0.0
    with open(args.out, "w", encoding="utf-8") as out:
        out.write("# granbend assembly v1\n")
        out.write(f"# made by bench/lammps/make_test_packing.py n={n} phi={args.phi} "
                  f"seed={args.seed} d=[{args.dmin},{args.dmax}] "
                  f"iterations={it} fmax={fmax:.3e} contacts_per_disk={2 * contacts / n:.3f} "
                  f"mean_relative_overlap={mean_rel_overlap:.3e}\n")
        out.write(f"# cell: {lx!r} {ly!r}\n")
        out.write("shape,size,x,y,angle,vx,vy,spin\n")
        for i in range(n):
            out.write(f"circle,{d[i]!r},{x[i]!r},{y[i]!r},0.0,0,0,0\n")
    print(f"wrote {args.out}: n={n} L={lx:.6f} phi={args.phi} iterations={it} "
          f"fmax={fmax:.3e} contacts/disk={2 * contacts / n:.3f} "
          f"mean relative overlap={mean_rel_overlap:.3e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
