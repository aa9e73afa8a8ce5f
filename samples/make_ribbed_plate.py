#!/usr/bin/python3
# Generates samples/ribbed_plate.brep (run once, with Debian's /usr/bin/python3 and its gmsh): a base
# plate 8 x 5 x 0.5 with two bolt holes of radius 0.35, and an upright rib 0.5 thick, 3 long and 2.5
# high standing on its middle, shorter than the plate both ways: no single extrusion, so `medmesh mesh`
# cuts it into kernels from its medial surface (the thin plate regions and the rib are swept, the
# junction gets tets).
import sys
import gmsh

out = sys.argv[1] if len(sys.argv) > 1 else "ribbed_plate.brep"
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.model.add("ribbed_plate")
occ = gmsh.model.occ
plate = occ.addBox(0, 0, 0, 8, 5, 0.5)
rib = occ.addBox(2.5, 2.25, 0.5, 3, 0.5, 2.5)
holes = [(3, occ.addCylinder(1, 1, -1, 0, 0, 3, 0.35)), (3, occ.addCylinder(7, 4, -1, 0, 0, 3, 0.35))]
fused, _ = occ.fuse([(3, plate)], [(3, rib)])
occ.cut(fused, holes)
occ.synchronize()
gmsh.write(out)
gmsh.finalize()
