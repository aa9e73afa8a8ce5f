"""Meshes every planar face of the STEP models in ../shared/models with `medmesh quad` at
H = sqrt(area / 800) and lists the faces that fail or miss the quality goal (min scaled Jacobian
0.3, or 0.9 sin(a) on a face with a corner of angle a under 20 degrees; the report's
goal_min_scaled_jacobian).
Run from the repository root with Debian's Python: /usr/bin/python3 tests/benchmarks/quad_cad_faces.py
"""
import gmsh, subprocess, glob, math, json, os
gmsh.initialize(); gmsh.option.setNumber('General.Terminal', 0)
res = []
for path in sorted(glob.glob(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..', 'shared', 'models', '*.step'))):
    gmsh.clear(); gmsh.model.occ.importShapes(path); gmsh.model.occ.synchronize()
    for d, t in gmsh.model.getEntities(2):
        if gmsh.model.getType(2, t) != 'Plane': continue
        a = gmsh.model.occ.getMass(2, t)
        h = math.sqrt(a / 800)
        out = '/tmp/medmesh-cadq.msh'; rep = '/tmp/medmesh-cadq.json'
        p = subprocess.run(['build/medmesh', 'quad', path, '--face', str(t), '--size', str(h), '-o', out, '--report', rep, '-q'], capture_output=True, text=True, timeout=300)
        if p.returncode != 0:
            res.append((os.path.basename(path), t, 'FAIL', p.stderr.strip()[:150])); continue
        r = json.load(open(rep))
        q = r['quality']
        res.append((os.path.basename(path), t, q['scaled_jacobian']['min'], q['irregular_interior_nodes'],
                    round(q['sharpest_corner_degrees'], 2), q['goal_min_scaled_jacobian'], q['goal_met']))
for r in res: print(*r)
ok = [r for r in res if r[2] != 'FAIL']
print('faces', len(res), 'failed', len(res) - len(ok), 'below 0.3', sum(1 for r in ok if r[2] < 0.3),
      'missed the goal', sum(1 for r in ok if not r[6]))
