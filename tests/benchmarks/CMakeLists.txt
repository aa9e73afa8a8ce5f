# Google Benchmark programs. Not registered with ctest: run them by hand or with scripts/bench-medial.
find_package(benchmark REQUIRED)

# The 2D medial axis against the raw Boost.Polygon segment Voronoi diagram it is built on.
add_executable(bench_medial_2d bench_medial_2d.cpp ../support/test_faces.cpp)
target_include_directories(bench_medial_2d PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# Boost::headers: the raw benchmark includes Boost.Polygon itself (medmesh_core keeps it private).
target_link_libraries(bench_medial_2d PRIVATE medmesh_core benchmark::benchmark Boost::headers)

# CGAL's Segment_Delaunay_graph_2 against the Boost.Polygon construction on the same star polygons,
# to measure the choice of Voronoi backend. Off by default: CGAL headers compile slowly and CI must
# stay fast (scripts/bench-medial turns it on).
option(MEDMESH_BUILD_CGAL_BENCH "Build bench_cgal_sdg (CGAL segment Delaunay graph vs Boost.Polygon)" OFF)
if(MEDMESH_BUILD_CGAL_BENCH)
  find_package(CGAL REQUIRED)
  add_executable(bench_cgal_sdg bench_cgal_sdg.cpp ../support/test_faces.cpp)
  target_include_directories(bench_cgal_sdg PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(bench_cgal_sdg PRIVATE medmesh_core benchmark::benchmark Boost::headers CGAL::CGAL)
endif()

# Robustness sweep of the quad mesher over random faces (a plain program; see its header).
add_executable(quad_random_faces quad_random_faces.cpp ../support/test_faces.cpp)
target_include_directories(quad_random_faces PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(quad_random_faces PRIVATE medmesh_meshing)

# Cost of SurfaceGeometry::closest_point per face kind (CAD through the Gmsh module, STL).
add_executable(bench_surface_geometry bench_surface_geometry.cpp ../support/test_solids.cpp)
target_include_directories(bench_surface_geometry PRIVATE ${PROJECT_SOURCE_DIR}/tests ${GMSH_INCLUDE_DIR})
target_link_libraries(bench_surface_geometry PRIVATE medmesh_core benchmark::benchmark ${GMSH_LIBRARY})
add_dependencies(bench_surface_geometry medmesh_cad)
