"""A real solver on medmesh's output (issue 5, item 11): CalculiX (Debian's calculix-ccx, installed by
scripts/setup-deps) solves a cantilever beam meshed all-hex by `medmesh mesh` (through the sweep) under a
tip load, and the tip deflection must be within 3% of the Euler-Bernoulli value P L^3 / (3 E I).

The beam is built here with Gmsh's OpenCASCADE kernel (a box L x b x h, L / h = 20, so shear deflection
adds only about 0.2% to the bending value), meshed by medmesh at size h / 8 (8 hexes through the height: C3D8R, reduced integration with
hourglass control, converges from the flexible side; measured +6.2% at h / 4, +2.6% at h / 6, +1.4% at h / 8),
and written as .inp: medmesh's C3D8R hexes in ELSET KERNEL_k and one NSET FACE_f per CAD face. This script
finds the clamped face (x = 0) and the loaded face (x = L) among those NSETs from the node coordinates,
writes the analysis deck around the mesh (*INCLUDE), runs ccx and reads the displacements of the tip nodes
from its .dat file. The tip deflection is the mean vertical displacement of the tip face's nodes.

Usage: /usr/bin/python3 test_calculix_cantilever.py MEDMESH [WORKDIR]
Exit 0 when the deflection holds; 1 with one line saying what failed.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

L, B, H = 20.0, 1.0, 1.0        # length (x), width (y), height (z)
E, NU = 210000.0, 0.3           # steel, N/mm^2
P = 10.0                        # total tip load, N, in -z
TOLERANCE = 0.03


def fail(msg):
    print("calculix cantilever: " + msg)
    sys.exit(1)


def make_beam(path):
    import gmsh
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.occ.addBox(0, 0, 0, L, B, H)
    gmsh.model.occ.synchronize()
    gmsh.write(path)
    gmsh.finalize()


def read_inp(path):
    """Nodes {id: (x, y, z)}, node sets {name: [ids]}, element sets (names) and element types."""
    nodes, nsets, elsets, types = {}, {}, set(), set()
    mode, current = None, None
    for raw in open(path):
        line = raw.strip()
        if not line or line.startswith("**"):
            continue
        if line.startswith("*"):
            key = line.upper()
            mode, current = None, None
            if key.startswith("*NODE") and not key.startswith("*NODE PRINT"):
                mode = "node"
            elif key.startswith("*NSET"):
                current = re.search(r"NSET\s*=\s*([^,\s]+)", line, re.I).group(1)
                nsets[current] = []
                mode = "nset"
            elif key.startswith("*ELEMENT"):
                m = re.search(r"ELSET\s*=\s*([^,\s]+)", line, re.I)
                if m:
                    elsets.add(m.group(1))
                types.add(re.search(r"TYPE\s*=\s*([^,\s]+)", line, re.I).group(1).upper())
            continue
        if mode == "node":
            f = [v for v in line.split(",") if v.strip()]
            nodes[int(f[0])] = tuple(float(v) for v in f[1:4])
        elif mode == "nset":
            nsets[current] += [int(v) for v in line.split(",") if v.strip()]
    return nodes, nsets, elsets, types


def face_set(nodes, nsets, axis, value):
    for name, ids in nsets.items():
        if ids and all(abs(nodes[i][axis] - value) < 1e-9 * L for i in ids):
            return name, ids
    return None, None


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    medmesh = sys.argv[1]
    ccx = shutil.which("ccx")
    if not ccx:
        fail("ccx not found: run scripts/setup-deps (Debian package calculix-ccx)")
    work = sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp(prefix="medmesh-ccx-")
    os.makedirs(work, exist_ok=True)
    beam = os.path.join(work, "beam.brep")
    make_beam(beam)
    size = H / 8
    run = subprocess.run([medmesh, "mesh", beam, "--size", str(size), "-o", os.path.join(work, "beam.msh"),
                          "--inp", os.path.join(work, "beam.inp"), "--report", os.path.join(work, "report.json"),
                          "--quiet"], capture_output=True, text=True, timeout=300)
    if run.returncode != 0:
        fail("medmesh mesh exited %d: %s" % (run.returncode, run.stderr.strip()))
    report = json.load(open(os.path.join(work, "report.json")))
    hex_share = report["volume"]["hex_share"]
    if hex_share < 1 - 1e-12:
        fail("the beam is not all-hex (hex share %.4f)" % hex_share)

    nodes, nsets, elsets, types = read_inp(os.path.join(work, "beam.inp"))
    if types - {"C3D8R"}:
        fail("element types other than C3D8R: %s" % sorted(types))
    root, root_ids = face_set(nodes, nsets, 0, 0.0)
    tip, tip_ids = face_set(nodes, nsets, 0, L)
    if not root or not tip:
        fail("no NSET for the faces x = 0 and x = L among %s" % sorted(nsets))

    deck = ["*INCLUDE, INPUT=beam.inp",
            "*MATERIAL, NAME=STEEL", "*ELASTIC", "%g, %g" % (E, NU)]
    for es in sorted(elsets):
        deck.append("*SOLID SECTION, ELSET=%s, MATERIAL=STEEL" % es)
    deck += ["*BOUNDARY", "%s, 1, 3" % root,
             "*STEP", "*STATIC", "*CLOAD"]
    # Equal nodal forces over the tip face: a resultant P at the tip (how it is spread over the end
    # face changes the deflection far from it by St-Venant's principle only).
    deck += ["%d, 3, %.12g" % (n, -P / len(tip_ids)) for n in tip_ids]
    deck += ["*NODE PRINT, NSET=%s" % tip, "U", "*END STEP"]
    open(os.path.join(work, "cantilever.inp"), "w").write("\n".join(deck) + "\n")
    solve = subprocess.run([ccx, "-i", "cantilever"], cwd=work, capture_output=True, text=True, timeout=600,
                           env=dict(os.environ, OMP_NUM_THREADS="1"))
    dat = os.path.join(work, "cantilever.dat")
    if solve.returncode != 0 or not os.path.exists(dat):
        tail = (solve.stdout + solve.stderr).strip().splitlines()[-3:]
        fail("ccx failed (exit %d): %s" % (solve.returncode, " / ".join(tail)))
    uz = {}
    for line in open(dat):
        f = line.split()
        if len(f) == 4:
            try:
                uz[int(f[0])] = float(f[3])
            except ValueError:
                pass
    missing = [n for n in tip_ids if n not in uz]
    if missing:
        fail("ccx printed no displacement for %d tip nodes" % len(missing))
    deflection = -sum(uz[n] for n in tip_ids) / len(tip_ids)
    inertia = B * H ** 3 / 12
    exact = P * L ** 3 / (3 * E * inertia)
    error = deflection / exact - 1
    print("calculix cantilever: %d hexes (C3D8R), tip deflection %.6g, Euler-Bernoulli %.6g, error %+.2f%%"
          % (report["cells"].get("hexahedron", 0), deflection, exact, 100 * error))
    if abs(error) > TOLERANCE:
        fail("tip deflection %.6g is %.2f%% off the Euler-Bernoulli value %.6g (goal 3%%)"
             % (deflection, 100 * error, exact))
    return 0


if __name__ == "__main__":
    sys.exit(main())
