// CAD and STL test solids for the solid reader and the medial surface (issues 4 and 5), written
// with the Gmsh OCC API into a per-process temporary folder and returned as paths. Each file is
// generated once per process and parameter set. Gmsh's entity tags in these files are those of
// occ.importShapes + synchronize of the written file (tests ask Gmsh, they do not assume them).
#pragma once
#include <string>

#include "geometry/solid.hpp"

namespace medmesh::test {

/// The folder the files go to (created on first use, per process).
std::string solid_fixture_dir();

/// Box [0, lx] x [0, ly] x [0, lz].
std::string box_step(double lx = 4, double ly = 3, double lz = 1);
/// The same box in another format Gmsh writes (extension "brep"; Gmsh 4.8 writes no IGES).
std::string box_file(const std::string& extension, double lx = 4, double ly = 3, double lz = 1);
/// Cylinder of radius r, axis z from z = 0 to z = h (h > 2 r for the exact case).
std::string cylinder_step(double r = 1, double h = 5);
/// A pointed cone: base radius `r` at z = 0, apex at z = h.
std::string cone_step(double r = 10, double h = 20);
/// The same cylinder made by extruding a disk: OpenCASCADE stores its lateral face as the linear
/// extrusion of a circle, a surface type Gmsh names "Unknown" (as in the shared model s11o).
std::string extruded_cylinder_step(double r = 1, double h = 5);
/// The same cylinder as a B-spline: lofted through three equal circles at z = 0, h / 2 and h
/// (BREP: the STEP round trip would make its lateral face a cylinder again).
std::string bspline_cylinder_brep(double r = 1, double h = 5);
/// A closed B-spline profile through 8 points on the ellipse of semi-axes 2 and 1 in the xy plane
/// (a curve of varying curvature, read as a polyline edge), extruded by h along z.
std::string spline_prism_step(double h = 1);
/// An elliptic cylinder: the ellipse of semi-axes 2 and 1 in the xy plane extruded by h along z
/// (its lateral face a linear extrusion, "Unknown" to Gmsh, no analytic model: sampled).
std::string elliptic_cylinder_step(double h = 6);
/// A solid torus segment: the disc of radius r centred at (R, 0, 0) in the xz plane turned about
/// the z axis by `degrees`.
std::string torus_segment_step(double R = 10, double r = 1, double degrees = 90);
/// A plate [0, 10] x [0, 10] x [0, 4] with a pin of radius 1 and height 3 standing on its middle.
std::string plate_with_pin_step();
/// An L-bracket of two plates 5 thick, base [0, 60] x [0, 40] x [0, 5] and upright
/// [0, 5] x [0, 40] x [0, 50], with a hole of radius 4 through the base at (35, 20), every face
/// a B-spline surface (dilated by 1): exact volume 21000 - 80 pi (OpenCASCADE's integration puts
/// it 7.1e-5 above that).
std::string l_bracket_with_hole_step();
/// A cube of side `side` with a ball of `radius` centred at its corner (0, 0, side) cut away.
std::string box_minus_corner_sphere_step(double side = 10, double radius = 4);
/// Sphere of radius r centred at the origin.
std::string sphere_step(double r = 1);
/// The sphere of radius r scaled by (a, b, c) about the origin with OpenCASCADE's general
/// transformation: one B-spline face (an ellipsoid unless a = b = c).
std::string scaled_sphere_step(double r = 1, double a = 1, double b = 1, double c = 1);
/// Torus around the z axis, centre-circle radius R, tube radius r.
std::string torus_step(double R = 2, double r = 0.5);
/// Plate [0, lx] x [0, ly] x [0, t] with a through hole of radius hole_r at its centre.
/// One volume bounded by the faces of two unit boxes touching along an edge (x = y = 1): a curve
/// on four of its faces, a non-manifold solid (BREP).
std::string edge_touching_boxes_brep();
std::string plate_with_hole_step(double lx = 6, double ly = 4, double t = 0.5, double hole_r = 1);
/// L-bracket: the L profile (legs a along x and b along z, thickness t) in the xz plane extruded
/// by w along y.
std::string l_bracket_step(double a = 4, double b = 3, double t = 0.5, double w = 2);
/// T-junction of two plates: a flange [0, a] x [0, w] x [0, t] and a web of thickness t2 and
/// height h standing on its middle (x in [a/2 - t2/2, a/2 + t2/2]), extruded along y by w.
std::string t_junction_step(double a = 4, double t = 0.5, double t2 = 0.4, double h = 2, double w = 2);
/// Box [0, 4] x [0, 3] x [0, 1] fused with a cylindrical boss of radius 0.6, height 1 on its top.
std::string box_with_boss_step();
/// Thin plate [0, 8] x [0, 6] x [0, 0.5] fused with a cylindrical boss of radius 1, height 1.5 on
/// its top at (4, 3).
std::string thin_plate_with_boss_step();
/// Two plates [-20, 20]^2 x [0, 2] and x [12, 14] joined by a tube of radii 5 and 6 about the z axis
/// from z = 2 to 12, closed by the plates (a can with flanges: the plates are not holed).
std::string tube_between_plates_step();
/// An open box tray: [0, 60] x [0, 40] x [0, 20] less the pocket [2, 58] x [2, 38] x [2, 20] (floor and
/// walls 2 thick).
std::string open_box_tray_step();
/// T-junction whose upright is shorter than the base: base [0, 6] x [0, 4] x [0, 0.6], upright
/// x in [2.8, 3.2], y in [1, 3], z in [0.6, 3] (not one extrusion).
std::string short_web_t_junction_step();
/// L of two plates of different thickness and width: base [0, 6] x [0, 4] x [0, 0.5], upright
/// x in [0, 1], y in [0, 2.5], z in [0.5, 4.5] (not one extrusion).
std::string two_thickness_l_step();
/// Two ribs crossing on a plate [0, 6] x [0, 6] x [0, 0.5]: one x in [2.75, 3.25], y in [0.5, 5.5],
/// the other of thickness t2 centred on y = 3, x in [0.5, 5.5]; both z in [0.5, 2.5].
std::string crossing_ribs_step(double t2 = 0.5);
/// Plate [0, 12] x [0, 8] x [0, 0.6] with two bosses (radius 0.8, height 1.2, at (3, 4) and (9, 4))
/// joined by a rib (y in [3.85, 4.15], height 0.8), and a through hole of radius 0.5 at (6, 1.5).
std::string ribbed_plate_step();
/// A loft from a circle (radius 1, z = 0) to an ellipse (semi-axes 1.5, 0.8, z = 2): a solid
/// whose lateral face is a B-spline surface.
std::string loft_step();
/// A flat closed surface (a triangle and its reverse): closed and manifold but of zero volume.
std::string flat_stl();
/// A pipe bend: the annulus of radii r_in < r_out centred at (R, 0, 0) in the xz plane, turned
/// about the z axis by `degrees` (a part of a hollow torus).
std::string bent_pipe_step(double R = 5, double r_out = 1, double r_in = 0.8, double degrees = 90);
/// A straight tube along z: the annulus of radii r_in < r_out from z = 0 to h; its axis is
/// (ox, oy) + t (dx, dy, dz) when a direction is given (normalised by the caller's choice of it).
std::string tube_step(double r_out = 1, double r_in = 0.8, double h = 10, double ox = 0, double oy = 0,
                      double dx = 0, double dy = 0, double dz = 1);
/// bent_pipe_step(5, 1, 0.8, 90) with its outer wall cut flat at x = 5.9 near the start (a plane
/// that is no surface of revolution about the bend's axis, unlike a plane z = const): no sweep.
std::string flattened_bent_pipe_step();
/// A pipe run (radii 1 and 0.8): a straight length 3 along -y from (5, 0, 0), the 90-degree bend of
/// bent_pipe_step(5, 1, 0.8, 90), a straight length 2 along -x from (0, 5, 0); one solid, its
/// straight and bent faces meeting at smooth seams in the planes y = 0 and x = 0. The second straight
/// tube is turned about its axis by `turned` radians (then its seam vertices are not where the
/// bend's other end has them).
std::string pipe_run_step(double turned = 0);
/// Box [0, lx] x [0, ly] x [0, lz] with every edge rounded by a fillet of `radius`: its fillets'
/// arcs are smooth planar curves ending on straight ones.
std::string rounded_box_step(double lx = 3, double ly = 2, double lz = 1, double radius = 0.2);
/// An L-shaped section in the xz plane (x in [2, 4], z in [0, 0.5], plus x in [2, 2.5],
/// z in [0.5, 2]) revolved about the z axis by `degrees`: planar, cylindrical and ring faces.
std::string revolved_l_step(double degrees = 120);
/// Two disjoint unit boxes in one file (two volumes).
std::string two_boxes_step();
/// The six faces of a box as surfaces, without a solid.
std::string surfaces_only_step();

/// STL of a solid's boundary mesh (its triangles as they are).
void write_stl_ascii(const Solid& solid, const std::string& path);
void write_stl_binary(const Solid& solid, const std::string& path);
/// Broken STL files: a box missing one triangle (open); two tetrahedra sharing an edge
/// (an edge in four triangles); two tetrahedra sharing only a vertex (two fans at a vertex).
std::string open_stl();
std::string non_manifold_edge_stl();
std::string non_manifold_vertex_stl();
/// A file with the given bytes in the fixture folder.
std::string write_bytes(const std::string& name, const std::string& bytes);

}  // namespace medmesh::test
