"""Meshes every planar face of the STEP models in ../shared/models with `medmesh quad` at
H = sqrt(area / 800) and lists the faces that fail or whose min scaled Jacobian is below 0.3.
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
        res.append((os.path.basename(path), t, r['quality']['scaled_jacobian']['min'], r['quality']['irregular_interior_nodes']))
for r in res: print(*r)
ok = [r for r in res if r[2] != 'FAIL']
print('faces', len(res), 'failed', len(res) - len(ok), 'below 0.3', sum(1 for r in ok if r[2] < 0.3))
