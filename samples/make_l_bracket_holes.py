#!/usr/bin/python3
# Generates samples/l_bracket_holes.brep (run once, with Debian's /usr/bin/python3 and its gmsh):
# an L profile (a 6 x 1 foot and a 1 x 4 upright) in the xy plane with two round holes of radius
# 0.25, extruded by 2.5 along z. A sweepable solid: `medmesh mesh` meshes it all-hex.
import sys
import gmsh

out = sys.argv[1] if len(sys.argv) > 1 else "l_bracket_holes.brep"
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.add("l_bracket_holes")
occ = gmsh.model.occ
pts = [(0, 0), (6, 0), (6, 1), (1, 1), (1, 4), (0, 4)]
p = [occ.addPoint(x, y, 0) for x, y in pts]
lines = [occ.addLine(p[i], p[(i + 1) % len(p)]) for i in range(len(p))]
outer = occ.addCurveLoop(lines)
h1 = occ.addCurveLoop([occ.addCircle(4.2, 0.5, 0, 0.25)])
h2 = occ.addCurveLoop([occ.addCircle(0.5, 2.8, 0, 0.25)])
s = occ.addPlaneSurface([outer, h1, h2])
occ.extrude([(2, s)], 0, 0, 2.5)
occ.synchronize()
gmsh.write(out)
gmsh.finalize()
