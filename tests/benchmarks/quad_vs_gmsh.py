"""Side-by-side benchmark of `medmesh quad` against Gmsh's best all-quad recipe (issue 3, item 11).

For each planar face and one target size H per face, it measures two all-quad meshes:

* Gmsh 4.8 (the Python module of Debian's python3-gmsh, in-process API), with the recipe
    1. Mesh.Algorithm = 6 (Frontal-Delaunay), Mesh.RecombineAll = 1,
       Mesh.RecombinationAlgorithm = 3 (blossom full-quad), size H;
    2. if that fails or leaves triangles: the same with Mesh.RecombinationAlgorithm = 2
       (simple full-quad);
    3. if that still fails or leaves triangles: Mesh.RecombinationAlgorithm = 1 (blossom) with
       Mesh.SubdivisionAlgorithm = 1 (all quads) at size 2 H (subdivision halves the size back).
  (Mesh.Algorithm = 8 is not used: it crashes in Debian's Gmsh 4.8.4.) The size is imposed with
  Mesh.MeshSizeMin = Mesh.MeshSizeMax = the size. Each attempt runs in its own subprocess (this
  script with --gmsh-attempt), so that a crash or a hang of Gmsh is recorded, not fatal; its seconds
  are measured inside that process, from building or importing the geometry to writing the .msh
  file, and the Gmsh figure is the sum over the attempts the recipe needed.
* medmesh: `MEDMESH quad FACE --size H -o OUT.msh` (CAD faces: `MEDMESH quad PART --face TAG --size H
  -o OUT.msh`), timed as a subprocess (wall clock). A non-zero exit, a timeout, a missing or
  unreadable output file is recorded as a failure.

Both .msh files are then measured by the same code, quad_metrics.measure (meshio reader; see that
module for the definitions): quads, triangles, min and mean signed scaled Jacobian of the quads,
irregular interior vertices. A face counts for the goal when medmesh's mesh is all-quad, covers the
face (its area within 2 % of the face's and its boundary length within 2 % of Gmsh's mesh's: no
missing piece, no seam left open) and has min SJ >= Gmsh's and irregular <= Gmsh's (or Gmsh
failed); the goal is 80 % of the faces.

Faces: JSON face files (medmesh's format: {"loops": [{"points": [[x, y], ...], "bulges": [...]}]},
first loop outer, bulge = tan(theta / 4) of the arc to the next point, positive counter-clockwise),
rebuilt for Gmsh with the OpenCASCADE kernel (lines, and arcs by addCircleArc(start, centre, end),
arcs of 162 degrees or more split in two); and CAD faces `part.step#TAG`, the planar surface TAG
after occ.importShapes + synchronize, meshed alone (every other entity removed from the model).
Without FACE arguments the set is: samples/*.json, the faces of bench_faces.py, and one planar face
per CAD model of --cad-dir (the one with the most boundary curves, then the largest). Default size:
H = sqrt(area / 800) to 3 significant digits, i.e. some 800 quads of side H (roughly 200-2000).

Run with Debian's interpreter (gmsh, meshio, numpy, shapely):
    /usr/bin/python3 tests/benchmarks/quad_vs_gmsh.py --medmesh build/medmesh --out out/bench-quad.md
"""

import argparse
import glob
import json
import math
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

import quad_metrics  # noqa: E402

SJ_TOLERANCE = 1e-9          # "ours >= Gmsh's" up to rounding
COVERAGE_TOLERANCE = 0.02    # relative: mesh area vs face area, boundary length vs Gmsh's
GOAL_FRACTION = 0.8
ATTEMPTS = [
    # (label, Mesh.RecombinationAlgorithm, Mesh.SubdivisionAlgorithm, size factor)
    ("blossom full-quad", 3, 0, 1.0),
    ("simple full-quad", 2, 0, 1.0),
    ("subdivision at 2H", 1, 1, 2.0),
]
ATTEMPT_SHORT = {"blossom full-quad": "3", "simple full-quad": "2", "subdivision at 2H": "sub 2H"}


# ---------------------------------------------------------------------------------------------
# Face specifications

def parse_face(spec):
    """{"kind": "json", "path"} or {"kind": "cad", "path", "tag"} from FILE.json or PART.step#TAG."""
    if "#" in spec:
        path, tag = spec.rsplit("#", 1)
        return {"kind": "cad", "path": os.path.abspath(path), "tag": int(tag),
                "label": f"{os.path.basename(path)}#{tag}"}
    return {"kind": "json", "path": os.path.abspath(spec),
            "label": os.path.splitext(os.path.basename(spec))[0]}


# ---------------------------------------------------------------------------------------------
# Gmsh side (runs in worker subprocesses)

def arc_centre(p, q, theta):
    """Centre of the arc of signed angle theta (positive counter-clockwise) from p to q."""
    mx, my = (p[0] + q[0]) / 2, (p[1] + q[1]) / 2
    dx, dy = q[0] - p[0], q[1] - p[1]
    c = math.hypot(dx, dy)
    nx, ny = -dy / c, dx / c                      # left normal of the chord
    off = (c / 2) / math.tan(theta / 2)           # signed distance from the chord's middle
    return mx + nx * off, my + ny * off


def arc_point(p, centre, theta):
    """p rotated about centre by theta."""
    x, y = p[0] - centre[0], p[1] - centre[1]
    ct, st = math.cos(theta), math.sin(theta)
    return centre[0] + ct * x - st * y, centre[1] + st * x + ct * y


def loop_signed_area(pts, bulges):
    """Signed area of a closed loop of lines and bulge arcs (positive if counter-clockwise)."""
    area = 0.0
    for i, p in enumerate(pts):
        q, b = pts[(i + 1) % len(pts)], bulges[i]
        area += 0.5 * (p[0] * q[1] - q[0] * p[1])
        if b != 0:
            theta = 4 * math.atan(b)
            r = math.hypot(q[0] - p[0], q[1] - p[1]) / (2 * math.sin(abs(theta) / 2))
            area += 0.5 * r * r * (theta - math.sin(theta))   # the circular segment, signed
    return area


def counter_clockwise(pts, bulges):
    """The loop traversed counter-clockwise: reversed (points and negated bulges) if needed.
    OpenCASCADE faces built by Gmsh need every loop in the same sense (holes included)."""
    if loop_signed_area(pts, bulges) >= 0:
        return pts, bulges
    n = len(pts)
    # the piece from new point k = old point n-1-k to new point k+1 = old piece n-2-k, reversed
    return pts[::-1], [-bulges[(n - 2 - k) % n] for k in range(n)]


def build_json_face(gmsh, path):
    """Builds the JSON face as one OCC plane surface in z = 0 (every loop counter-clockwise);
    returns its tag."""
    occ = gmsh.model.occ
    with open(path) as f:
        data = json.load(f)
    loop_tags, helpers = [], []
    for lp in data["loops"]:
        pts = [tuple(map(float, p)) for p in lp["points"]]
        bulges = [float(b) for b in (lp.get("bulges") or [0.0] * len(pts))]
        # drop repeated points (the piece that matters is the one leaving the dropped point)
        keep = [i for i in range(len(pts)) if pts[i] != pts[(i + 1) % len(pts)]]
        pts, bulges = counter_clockwise([pts[i] for i in keep], [bulges[i] for i in keep])
        tags = [occ.addPoint(x, y, 0) for x, y in pts]
        curves = []
        for i, p in enumerate(pts):
            j = (i + 1) % len(pts)
            q, b = pts[j], bulges[i]
            if b == 0:
                curves.append(occ.addLine(tags[i], tags[j]))
                continue
            theta = 4 * math.atan(b)
            centre = arc_centre(p, q, theta)
            ctag = occ.addPoint(centre[0], centre[1], 0)
            helpers.append(ctag)
            if abs(theta) >= 0.9 * math.pi:       # addCircleArc takes the short way: split
                mid = arc_point(p, centre, theta / 2)
                mtag = occ.addPoint(mid[0], mid[1], 0)
                curves.append(occ.addCircleArc(tags[i], ctag, mtag))
                curves.append(occ.addCircleArc(mtag, ctag, tags[j]))
            else:
                curves.append(occ.addCircleArc(tags[i], ctag, tags[j]))
        loop_tags.append(occ.addCurveLoop(curves))
    surface = occ.addPlaneSurface(loop_tags)
    occ.remove([(0, t) for t in helpers])
    occ.synchronize()
    return surface


def isolate_cad_face(gmsh, path, tag):
    """Imports a CAD file and removes every entity but surface `tag` and its boundary."""
    gmsh.model.occ.importShapes(path)
    gmsh.model.occ.synchronize()
    kind = gmsh.model.getType(2, tag)
    if kind != "Plane":
        raise ValueError(f"surface {tag} is a {kind}, not a Plane")
    curves = {t for _, t in gmsh.model.getBoundary([(2, tag)], combined=False, oriented=False)}
    points = {t for _, t in gmsh.model.getBoundary([(2, tag)], combined=False, oriented=False, recursive=True)}
    keep = {(2, tag)} | {(1, c) for c in curves} | {(0, p) for p in points}
    for dim in (3, 2, 1, 0):
        drop = [dt for dt in gmsh.model.getEntities(dim) if dt not in keep]
        if drop:
            gmsh.model.removeEntities(drop)
    return tag


def gmsh_attempt(face_spec, size, recombination, subdivision, out):
    """One Gmsh meshing attempt (in this process); prints a JSON record and returns an exit code."""
    import gmsh

    face = parse_face(face_spec)
    record = {"ok": False}
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        t0 = time.perf_counter()
        if face["kind"] == "json":
            surface = build_json_face(gmsh, face["path"])
        else:
            surface = isolate_cad_face(gmsh, face["path"], face["tag"])
        gmsh.model.addPhysicalGroup(2, [surface], 1)
        # MEDMESH_BENCH_GMSH_ALGORITHM: another 2D algorithm, only to test the failure handling
        # (8, Frontal-Delaunay for quads, crashes Debian's 4.8.4)
        gmsh.option.setNumber("Mesh.Algorithm", float(os.environ.get("MEDMESH_BENCH_GMSH_ALGORITHM", 6)))
        gmsh.option.setNumber("Mesh.RecombineAll", 1)
        gmsh.option.setNumber("Mesh.RecombinationAlgorithm", recombination)
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", subdivision)
        gmsh.option.setNumber("Mesh.MeshSizeMin", size)
        gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        t1 = time.perf_counter()
        gmsh.model.mesh.generate(2)
        t2 = time.perf_counter()
        gmsh.write(out)
        t3 = time.perf_counter()
        record.update(ok=True, seconds=t3 - t0, mesh_seconds=t2 - t1, geometry_seconds=t1 - t0)
        rc = 0
    except Exception as e:  # noqa: BLE001 - any Gmsh error is a failed attempt
        record["error"] = f"{type(e).__name__}: {e}"
        rc = 1
    finally:
        gmsh.finalize()
    print(json.dumps(record))
    return rc


def probe(face_spec):
    """Area of a face as Gmsh sees it (JSON or CAD); prints JSON."""
    import gmsh

    face = parse_face(face_spec)
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        if face["kind"] == "json":
            s = build_json_face(gmsh, face["path"])
        else:
            s = isolate_cad_face(gmsh, face["path"], face["tag"])
        print(json.dumps({"area": gmsh.model.occ.getMass(2, s)}))
    finally:
        gmsh.finalize()
    return 0


def list_planar(path):
    """Planar surfaces of a CAD file: tag, area and number of boundary curves; prints JSON."""
    import gmsh

    gmsh.initialize()
    out = []
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.occ.importShapes(path)
        gmsh.model.occ.synchronize()
        for _, tag in gmsh.model.getEntities(2):
            if gmsh.model.getType(2, tag) != "Plane":
                continue
            curves = gmsh.model.getBoundary([(2, tag)], combined=False, oriented=False)
            out.append({"tag": tag, "area": gmsh.model.occ.getMass(2, tag), "curves": len(curves)})
    finally:
        gmsh.finalize()
    print(json.dumps(out))
    return 0


# ---------------------------------------------------------------------------------------------
# Driver

def run_worker(args, timeout):
    """Runs this script in worker mode; returns (parsed JSON or None, error text or None)."""
    cmd = [sys.executable, os.path.abspath(__file__)] + args
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, f"timeout after {timeout:g} s"
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("{") or ln.startswith("[")]
    result = None
    if lines:
        try:
            result = json.loads(lines[-1])
        except ValueError:
            result = None
    if p.returncode != 0:
        if result and result.get("error"):
            return result, result["error"]
        why = f"signal {-p.returncode}" if p.returncode < 0 else f"exit {p.returncode}"
        tail = (p.stderr.strip().splitlines() or [""])[-1]
        return result, f"{why}{': ' + tail if tail else ''}"
    if result is None:
        return None, "no result printed"
    return result, None


def measure_file(path):
    try:
        return quad_metrics.measure(path), None
    except Exception as e:  # noqa: BLE001 - an unreadable file is a failure of that mesher
        return None, f"unreadable .msh ({type(e).__name__}: {str(e)[:80]})"


def gmsh_recipe(face, size, mesh_dir, timeout, first=1):
    """Runs the attempts of the recipe (from number `first`) until one gives an all-quad mesh."""
    attempts, seconds, best = [], None, None
    for label, recombination, subdivision, factor in ATTEMPTS[first - 1:]:
        out = os.path.join(mesh_dir, f"{face['slug']}.gmsh-{ATTEMPT_SHORT[label].replace(' ', '')}.msh")
        if os.path.exists(out):
            os.remove(out)
        h = size * factor
        rec, err = run_worker(["--gmsh-attempt", face["spec"], repr(h), str(recombination),
                               str(subdivision), out], timeout)
        attempt = {"recipe": label, "size": h, "msh": out}
        if rec and rec.get("seconds") is not None:
            seconds = (seconds or 0.0) + rec["seconds"]
            attempt["seconds"] = rec["seconds"]
            attempt["mesh_seconds"] = rec.get("mesh_seconds")
        if err is None:
            metrics, err = measure_file(out)
            if metrics is not None:
                attempt["metrics"] = metrics
                if metrics["quads"] == 0:
                    err = "no quads"
        attempt["error"] = err
        attempts.append(attempt)
        m = attempt.get("metrics")
        if m and m["quads"] > 0:
            if best is None or m["triangles"] < best["metrics"]["triangles"]:
                best = attempt
            if m["triangles"] == 0:
                break
    result = {"attempts": attempts, "seconds": seconds}
    if best is None:
        result["error"] = "; ".join(f"{a['recipe']}: {a['error']}" for a in attempts)
    else:
        result.update(recipe=best["recipe"], metrics=best["metrics"], msh=best["msh"])
    return result


def msh_format_notes(path):
    """Whether the file is the promised MSH 4.1 (physical groups: see the metric cells_without_group)."""
    notes = []
    with open(path, "rb") as f:
        head = f.read(1 << 16).decode("latin-1")
    lines = head.splitlines()
    if "$MeshFormat" not in lines:
        return ["not a Gmsh .msh file"]
    k = lines.index("$MeshFormat")
    version = lines[k + 1].split()[0] if len(lines) > k + 1 and lines[k + 1].split() else "?"
    if version != "4.1":
        notes.append(f"MSH {version}, not 4.1")
    return notes


def run_ours(medmesh, face, size, mesh_dir, timeout):
    out = os.path.join(mesh_dir, f"{face['slug']}.medmesh.msh")
    if os.path.exists(out):
        os.remove(out)
    if face["kind"] == "json":
        cmd = [medmesh, "quad", face["path"], "--size", repr(size), "-o", out]
    else:
        cmd = [medmesh, "quad", face["path"], "--face", str(face["tag"]), "--size", repr(size), "-o", out]
    result = {"command": " ".join(cmd)}
    if not (os.path.isfile(medmesh) and os.access(medmesh, os.X_OK)):
        result["error"] = f"no executable {medmesh}"
        return result
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        result.update(error=f"timeout after {timeout:g} s", seconds=time.perf_counter() - t0)
        return result
    result["seconds"] = time.perf_counter() - t0
    if p.returncode != 0:
        msg = (p.stderr.strip().splitlines() or p.stdout.strip().splitlines() or [""])[0]
        result["error"] = f"exit {p.returncode}" + (f": {msg}" if msg else "")
        return result
    if not os.path.exists(out):
        result["error"] = "exit 0 but no output file"
        return result
    result["format_notes"] = msh_format_notes(out)
    metrics, err = measure_file(out)
    if metrics is None:
        result["error"] = err
    elif metrics["quads"] == 0:
        result["error"] = "no quads in the output"
        result["metrics"] = metrics
    else:
        result["metrics"] = metrics
    return result


def startup_seconds(medmesh, runs=3):
    """Best wall time of `medmesh --version` (process start and library loading), or None."""
    if not (os.path.isfile(medmesh) and os.access(medmesh, os.X_OK)):
        return None
    best = None
    for _ in range(runs):
        t0 = time.perf_counter()
        if subprocess.run([medmesh, "--version"], capture_output=True).returncode != 0:
            return None
        t = time.perf_counter() - t0
        best = t if best is None else min(best, t)
    return best


def coverage_problems(face, gm, ours):
    """Why ours' mesh does not cover the face properly, if it does not: its area more than
    COVERAGE_TOLERANCE off the face's, or its boundary longer or shorter than Gmsh's by as much
    (extra boundary edges inside the face: a non-conforming mesh)."""
    o, g, problems = ours.get("metrics"), gm.get("metrics"), []
    if not o:
        return problems
    if face.get("area"):
        err = o["area"] / face["area"] - 1
        if abs(err) > COVERAGE_TOLERANCE:
            problems.append(f"ours mesh area {100 * err:+.1f}% of the face's")
    if g and g["boundary_length"] > 0:
        err = o["boundary_length"] / g["boundary_length"] - 1
        if abs(err) > COVERAGE_TOLERANCE:
            problems.append(f"ours boundary length {100 * err:+.1f}% of Gmsh's (not conforming?)")
    return problems


def meets_goal(face, gm, ours):
    """True when ours is an all-quad mesh covering the face and at least as good as Gmsh on both
    counts (or Gmsh failed)."""
    om = ours.get("metrics")
    if ours.get("error") or om is None or om["triangles"] > 0 or coverage_problems(face, gm, ours):
        return False
    if gm.get("error"):
        return True
    g = gm["metrics"]
    return om["min_sj"] >= g["min_sj"] - SJ_TOLERANCE and om["irregular"] <= g["irregular"]


def default_faces(faces_dir, cad_dir, cad_count, timeout):
    specs = sorted(glob.glob(os.path.join(ROOT, "samples", "*.json")))
    import bench_faces

    specs += bench_faces.write_faces(faces_dir)
    models = sorted(glob.glob(os.path.join(cad_dir, "*.step")) + glob.glob(os.path.join(cad_dir, "*.stp")))
    chosen = []
    for model in models:
        faces, err = run_worker(["--list-planar", model], timeout)
        if err or not faces:
            print(f"  {os.path.basename(model)}: no planar face ({err or 'none'})", file=sys.stderr)
            continue
        best = sorted(faces, key=lambda f: (-f["curves"], -f["area"], f["tag"]))[0]
        chosen.append(f"{model}#{best['tag']}")
    return specs + chosen[:cad_count]


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.{digits}f}"


def cell(text, limit=60):
    text = str(text).replace("|", "\\|").replace("\n", " ")
    return text if len(text) <= limit else text[:limit - 3] + "..."


def row(face, gm, ours):
    g, o = gm.get("metrics"), ours.get("metrics")
    bound = (g or o or {}).get("corner_bound")
    cols = [face["label"], f"{face['size']:g}", fmt(bound)]
    if g:
        cols += [ATTEMPT_SHORT[gm["recipe"]], str(g["quads"]), str(g["triangles"]), fmt(g["min_sj"]),
                 fmt(g["mean_sj"]), str(g["irregular"]), fmt(gm["seconds"], 2)]
    else:
        cols += ["fail", "-", "-", "-", "-", "-", fmt(gm["seconds"], 2)]
    if o and not ours.get("error"):
        cols += [str(o["quads"]), str(o["triangles"]), fmt(o["min_sj"]), fmt(o["mean_sj"]),
                 str(o["irregular"]), fmt(ours.get("seconds"), 2)]
    else:
        cols += ["fail", "-", "-", "-", "-", fmt(ours.get("seconds"), 2)]
    cols.append("yes" if meets_goal(face, gm, ours) else "no")
    notes = []
    if gm.get("error"):
        notes.append("Gmsh: " + gm["error"])
    if ours.get("error"):
        notes.append("ours: " + ours["error"])
    for note in ours.get("format_notes", []):
        notes.append("ours: " + note)
    if o and o.get("cells_without_group"):
        notes.append(f"ours: {o['cells_without_group']} 2D cells in no physical group")
    if g and face.get("area"):
        err = g["area"] / face["area"] - 1
        if abs(err) > COVERAGE_TOLERANCE:
            notes.append(f"Gmsh mesh area {100 * err:+.1f}% of the face's")
    notes += coverage_problems(face, gm, ours)
    for who, m in (("Gmsh", g), ("ours", o)):
        if m and m["merged_nodes"]:
            notes.append(f"{who}: {m['merged_nodes']} coincident nodes merged")
        if m and m["inverted"]:
            notes.append(f"{who}: {m['inverted']} quads with SJ <= 0")
    cols.append(cell("; ".join(notes), 90))
    return "| " + " | ".join(cols) + " |"


HEADER = ("| face | H | SJ bound | Gmsh recipe | Gmsh quads | tris | min SJ | mean SJ | irreg. | s "
          "| ours quads | tris | min SJ | mean SJ | irreg. | s | goal | notes |\n"
          "|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("faces", nargs="*", help="FILE.json or PART.step#TAG (default: the standard set)")
    ap.add_argument("--medmesh", required=True, help="path of the medmesh executable")
    ap.add_argument("--out", required=True, help="Markdown file for the table")
    ap.add_argument("--json-out", help="all measurements as JSON")
    ap.add_argument("--mesh-dir", help="keep both meshes of every face here (default: a temporary directory)")
    ap.add_argument("--faces-dir", help="where the generated faces are written (default: temporary)")
    ap.add_argument("--cad-dir", default=os.path.join(os.path.dirname(ROOT), "shared", "models"))
    ap.add_argument("--cad-faces", type=int, default=12, help="at most this many CAD faces, one per model (default 12)")
    ap.add_argument("--elements", type=float, default=800, help="H = sqrt(area / ELEMENTS) (default 800)")
    ap.add_argument("--size", type=float, help="one size H for every face instead")
    ap.add_argument("--timeout", type=float, default=300, help="seconds per Gmsh attempt / medmesh run")
    ap.add_argument("--gmsh-start", type=int, choices=(1, 2, 3), default=1,
                    help="start Gmsh's recipe at this attempt (to test the fallbacks; default 1)")
    args = ap.parse_args()

    with tempfile.TemporaryDirectory(prefix="quad-vs-gmsh-") as tmp:
        mesh_dir = args.mesh_dir or os.path.join(tmp, "meshes")
        os.makedirs(mesh_dir, exist_ok=True)
        faces_dir = args.faces_dir or os.path.join(tmp, "faces")
        specs = args.faces or default_faces(faces_dir, args.cad_dir, args.cad_faces, args.timeout)
        medmesh = os.path.abspath(args.medmesh)
        startup = startup_seconds(medmesh)

        rows, records, wins, ours_fail, gmsh_fail = [], [], 0, 0, 0
        print(HEADER)
        for spec in specs:
            face = parse_face(spec)
            face["spec"] = spec
            face["slug"] = face["label"].replace("#", "_").replace(".", "_")
            info, err = run_worker(["--probe", spec], args.timeout)
            face["area"] = info["area"] if info else None
            if args.size:
                face["size"] = args.size
            elif face["area"]:
                face["size"] = float(f"{math.sqrt(face['area'] / args.elements):.3g}")
            else:
                line = ("| " + face["label"] + " | - | - | fail |" + " - |" * 6 + " fail |" + " - |" * 5
                        + " no | " + cell("cannot read the face: " + str(err), 90) + " |")
                print(line, flush=True)
                rows.append(line)
                ours_fail += 1
                gmsh_fail += 1
                records.append({"face": face, "error": err, "goal": False})
                continue
            gm = gmsh_recipe(face, face["size"], mesh_dir, args.timeout, args.gmsh_start)
            ours = run_ours(medmesh, face, face["size"], mesh_dir, args.timeout)
            line = row(face, gm, ours)
            print(line, flush=True)
            rows.append(line)
            wins += meets_goal(face, gm, ours)
            ours_fail += bool(ours.get("error"))
            gmsh_fail += bool(gm.get("error"))
            records.append({"face": face, "gmsh": gm, "ours": ours, "goal": meets_goal(face, gm, ours)})

        n = len(rows)
        pct = 100.0 * wins / n if n else 0.0
        summary = (f"medmesh all-quad, covering the face, with min SJ >= Gmsh's and irregular <= Gmsh's "
                   f"on {wins} of {n} faces "
                   f"({pct:.0f}%); goal >= {100 * GOAL_FRACTION:.0f}%: "
                   f"{'met' if n and wins >= GOAL_FRACTION * n else 'NOT met'}. "
                   f"Failures: medmesh {ours_fail}, Gmsh {gmsh_fail}.")
        print()
        print(summary)

        legend = (
            "Gmsh recipe: Mesh.Algorithm=6, Mesh.RecombineAll=1, Mesh.RecombinationAlgorithm=3 (\"3\"), "
            "else =2 (\"2\") if triangles remained or it failed, else RecombinationAlgorithm=1 with "
            "Mesh.SubdivisionAlgorithm=1 at size 2H (\"sub 2H\"); Mesh.MeshSizeMin=Max=size. "
            "Seconds: Gmsh, in-process geometry + meshing + writing, summed over the attempts needed; "
            "ours, the wall time of `medmesh quad`, process start included"
            + (f" (`medmesh --version` takes {startup:.2f} s here)" if startup is not None else "") + ". SJ: per quad the min over its corners of the signed "
            "sine of the corner angle (orientation chosen once per mesh); irreg.: interior vertices of "
            "valence != 4. Goal: ours all-quad, covering the face (area within 2% of the face's, boundary "
            "length within 2% of Gmsh's mesh), with min SJ >= Gmsh's and irreg. <= Gmsh's. "
            "SJ bound: no quad mesh with the boundary vertices of Gmsh's mesh can have a higher min SJ "
            "(min over boundary vertices of max_k sin(corner angle / k)). "
            "Notes flag coverage problems, coincident nodes (merged before counting) and quads with SJ <= 0.")
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        with open(args.out, "w") as f:
            f.write("# medmesh quad vs Gmsh 4.8 all-quad recipe\n\n")
            f.write(f"medmesh: `{medmesh}`; {n} faces; H = "
                    + (f"{args.size:g}" if args.size else f"sqrt(area / {args.elements:g}) to 3 digits") + "\n\n")
            f.write(HEADER + "\n" + "\n".join(rows) + "\n\n" + summary + "\n\n" + legend + "\n")
        if args.json_out:
            with open(args.json_out, "w") as f:
                json.dump(records, f, indent=1)
    return 0


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--gmsh-attempt":
        _, _, spec, size, recomb, subdiv, out = sys.argv
        sys.exit(gmsh_attempt(spec, float(size), int(recomb), int(subdiv), out))
    if len(sys.argv) == 3 and sys.argv[1] == "--probe":
        sys.exit(probe(sys.argv[2]))
    if len(sys.argv) == 3 and sys.argv[1] == "--list-planar":
        sys.exit(list_planar(sys.argv[2]))
    sys.exit(main())
