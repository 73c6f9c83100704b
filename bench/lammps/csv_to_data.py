#!/usr/bin/env python3
"""Convert a granbend assembly CSV (v1) of disks to a LAMMPS data file.

Input format (granbend assembly v1):

    # granbend assembly v1
    # cell: Lx Ly
    shape,size,x,y,angle,vx,vy,spin
    circle,1.0312,0.52,3.1,0.0,0,0,0
    ...

Lines starting with '#' are comments, except "# cell: Lx Ly", which gives the
periodic cell [0,Lx) x [0,Ly). `size` is the disk diameter. The columns
angle, vx, vy and spin (angular velocity about +z, counter-clockwise positive)
are optional and default to 0. Only shape=circle can be represented in
LAMMPS; any other shape is an error.

Output: a LAMMPS data file for `atom_style sphere`, `dimension 2`, with z = 0
and z bounds -0.5..0.5. The 2D density of granbend is 1 (mass per unit area),
so every disk must get mass m = pi d^2 / 4.

LAMMPS's read_data turns the per-atom "density" column of atom_style sphere
into a mass. In LAMMPS 29 Sep 2021 (the Debian bookworm package) this is
*always* the sphere volume, also in 2d:  m = 4/3 pi r^3 * density
(AtomVecSphere::data_atom_post). To get m = pi d^2/4 we therefore write
density = (pi d^2/4) / (pi d^3/6) = 1.5 / d  ("volume" convention, default).
Should a LAMMPS version compute 2d masses from the area (m = pi r^2 density),
use --density-convention area, which writes density = 1. The LAMMPS input
in.granbend_disks checks mass / (pi r^2) == 1 for every atom and aborts if the
convention is wrong, so a mismatch cannot go unnoticed.

Standard library only.
"""

import argparse
import csv
import math
import re
import sys

REQUIRED = ("shape", "size", "x", "y")
OPTIONAL = ("angle", "vx", "vy", "spin")
CELL_RE = re.compile(r"^#\s*cell\s*:\s*(\S+)\s+(\S+)\s*$", re.IGNORECASE)
MAGIC_RE = re.compile(r"^#\s*granbend\s+assembly\s+v(\S+)\s*$", re.IGNORECASE)


class ConversionError(Exception):
    pass


def parse_float(text, what, lineno):
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise ConversionError(f"line {lineno}: {what} is not a number: {text!r}")
    if not math.isfinite(value):
        raise ConversionError(f"line {lineno}: {what} is not finite: {text!r}")
    return value


def wrap(coord, length):
    """Map coord into [0, length)."""
    w = math.fmod(coord, length)
    if w < 0.0:
        w += length
    if w >= length:  # fmod/round-off can land exactly on the upper bound
        w = 0.0
    return w


def read_assembly(path):
    """Return (Lx, Ly, disks) with disks = list of dicts d, x, y, vx, vy, spin."""
    cell = None
    magic_seen = False
    data_lines = []  # (lineno, text)
    try:
        fh = open(path, newline="", encoding="utf-8")
    except OSError as exc:
        raise ConversionError(f"cannot open {path}: {exc.strerror}")
    with fh:
        for lineno, raw in enumerate(fh, start=1):
            line = raw.strip()
            if not line:
                continue
            if line.startswith("#"):
                m = CELL_RE.match(line)
                if m:
                    if cell is not None:
                        raise ConversionError(f"line {lineno}: second '# cell:' line")
                    lx = parse_float(m.group(1), "cell Lx", lineno)
                    ly = parse_float(m.group(2), "cell Ly", lineno)
                    if lx <= 0.0 or ly <= 0.0:
                        raise ConversionError(f"line {lineno}: cell sizes must be > 0")
                    cell = (lx, ly)
                    continue
                if line[1:].strip().lower().startswith("cell"):
                    raise ConversionError(
                        f"line {lineno}: malformed cell line {line!r} "
                        "(expected '# cell: Lx Ly')")
                m = MAGIC_RE.match(line)
                if m:
                    if m.group(1) != "1":
                        raise ConversionError(
                            f"line {lineno}: unsupported assembly format version "
                            f"v{m.group(1)} (this converter reads v1)")
                    magic_seen = True
                continue
            data_lines.append((lineno, line))

    if not magic_seen:
        print(f"csv_to_data: warning: {path} has no '# granbend assembly v1' line",
              file=sys.stderr)
    if cell is None:
        raise ConversionError(f"{path}: no '# cell: Lx Ly' line (periodic cell is required)")
    if not data_lines:
        raise ConversionError(f"{path}: no header/data rows")

    header_lineno, header_text = data_lines[0]
    header = [h.strip().lower() for h in next(csv.reader([header_text]))]
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        raise ConversionError(
            f"line {header_lineno}: header {header_text!r} lacks column(s) {', '.join(missing)}")
    col = {name: header.index(name) for name in header}

    lx, ly = cell
    disks = []
    for lineno, text in data_lines[1:]:
        fields = [f.strip() for f in next(csv.reader([text]))]
        if len(fields) < len(REQUIRED) or len(fields) > len(header):
            raise ConversionError(
                f"line {lineno}: expected {len(header)} fields, found {len(fields)}")

        def get(name, default=None):
            i = col.get(name)
            if i is None or i >= len(fields) or fields[i] == "":
                if default is None:
                    raise ConversionError(f"line {lineno}: missing value for {name}")
                return default
            return fields[i]

        shape = get("shape").lower()
        if shape != "circle":
            raise ConversionError(
                f"line {lineno}: shape {shape!r} is not supported: LAMMPS atom_style sphere "
                "can only represent shape=circle")
        d = parse_float(get("size"), "size", lineno)
        if d <= 0.0:
            raise ConversionError(f"line {lineno}: size (diameter) must be > 0, got {d}")
        disk = {
            "d": d,
            "x": wrap(parse_float(get("x"), "x", lineno), lx),
            "y": wrap(parse_float(get("y"), "y", lineno), ly),
            "vx": parse_float(get("vx", "0"), "vx", lineno),
            "vy": parse_float(get("vy", "0"), "vy", lineno),
            "spin": parse_float(get("spin", "0"), "spin", lineno),
        }
        parse_float(get("angle", "0"), "angle", lineno)  # validated, irrelevant for disks
        disks.append(disk)
    if not disks:
        raise ConversionError(f"{path}: no particles")
    return lx, ly, disks


def write_data(path, lx, ly, disks, convention, source):
    r = repr  # shortest round-trip representation of a double
    n = len(disks)
    with open(path, "w", encoding="utf-8") as out:
        out.write(f"LAMMPS data file from granbend assembly {source} "
                  f"(2d disks, area density 1, density convention {convention})\n\n")
        out.write(f"{n} atoms\n1 atom types\n\n")
        out.write(f"0.0 {r(lx)} xlo xhi\n0.0 {r(ly)} ylo yhi\n-0.5 0.5 zlo zhi\n\n")
        out.write("Atoms # sphere\n\n")
        for i, p in enumerate(disks, start=1):
            d = p["d"]
            rho = 1.5 / d if convention == "volume" else 1.0
            out.write(f"{i} 1 {r(d)} {r(rho)} {r(p['x'])} {r(p['y'])} 0.0\n")
        if any(p["vx"] or p["vy"] or p["spin"] for p in disks):
            out.write("\nVelocities\n\n")
            for i, p in enumerate(disks, start=1):
                out.write(f"{i} {r(p['vx'])} {r(p['vy'])} 0.0 0.0 0.0 {r(p['spin'])}\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("csv", help="granbend assembly CSV (v1)")
    ap.add_argument("data", help="LAMMPS data file to write")
    ap.add_argument("--density-convention", choices=("volume", "area"), default="volume",
                    help="how the LAMMPS build turns density into mass for 2d spheres "
                         "(volume: m = 4/3 pi r^3 rho, LAMMPS 29Sep2021; area: m = pi r^2 rho)")
    args = ap.parse_args(argv)
    try:
        lx, ly, disks = read_assembly(args.csv)
        write_data(args.data, lx, ly, disks, args.density_convention, args.csv)
    except ConversionError as exc:
        print(f"csv_to_data: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"csv_to_data: error: {exc}", file=sys.stderr)
        return 2
    ds = [p["d"] for p in disks]
    area = sum(math.pi * d * d / 4.0 for d in ds)
    dmin = min(ds)
    # machine-readable summary on stdout
    print(f"atoms={len(disks)} Lx={lx!r} Ly={ly!r} packing_fraction={area / (lx * ly):.6f} "
          f"dmin={dmin!r} dmax={max(ds)!r} mmin={math.pi * dmin * dmin / 4.0!r}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
