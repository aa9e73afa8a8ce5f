cmake_minimum_required(VERSION 3.25)
project(medmesh VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MEDMESH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MEDMESH_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

find_package(Boost 1.74 REQUIRED)              # Boost.Polygon segment Voronoi (header only)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(CGAL REQUIRED)                    # Delaunay_triangulation_3 for the medial surface (one .cpp)                  # two cores: edge geometry and vertices in parallel
find_library(GMSH_LIBRARY NAMES gmsh REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(TETGEN_LIBRARY NAMES tet REQUIRED)   # TetGen 1.5 (Debian libtet1.5-dev), meshing/tet_mesher.cpp only
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# ---------------------------------------------------------------- core (src/)
add_library(medmesh_core
  src/geometry/face.cpp
  src/geometry/face_builder.cpp
  src/geometry/face_validation.cpp
  src/geometry/solid.cpp
  src/geometry/triangle_bvh.cpp
  src/geometry/curvature_size.cpp
  src/geometry/closed_surface.cpp
  src/geometry/curve_order.cpp
  src/io/face_json.cpp
  src/io/cad_face.cpp
  src/io/solid_reader.cpp
  src/io/stl_solid.cpp
  src/io/atomic_file.cpp
  src/core/module_loader.cpp
  src/core/child_process.cpp
  src/core/process_heap.cpp
  src/core/temp_files.cpp
  src/io/medial_json.cpp
  src/io/medial_svg.cpp
  src/io/medial_vtu.cpp
  src/medial/degenerate_edges_3d.cpp
  src/medial/medial_object.cpp
  src/medial/medial_axis_2d.cpp
  src/medial/medial_surface_3d.cpp
  src/toolkit/toolkit.cpp
  src/toolkit/inspect.cpp
)
target_include_directories(medmesh_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(medmesh_core PUBLIC nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS}
                                   PRIVATE Boost::headers Eigen3::Eigen OpenMP::OpenMP_CXX CGAL::CGAL)
# Position independent (the CAD module below links it); no semantic interposition, so that
# calls inside the library are still inlined as in an executable.
set_target_properties(medmesh_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(medmesh_core PRIVATE -fno-semantic-interposition)
target_compile_definitions(medmesh_core PRIVATE MEDMESH_CAD_MODULE="$<TARGET_FILE:medmesh_cad>")

# The Gmsh (OpenCASCADE) CAD reader: a module loaded by src/io/cad_face.cpp on the first CAD file,
# so that programs reading JSON faces do not load Gmsh's ~90 shared libraries at start-up.
add_library(medmesh_cad MODULE src/io/cad_face_gmsh.cpp src/io/cad_solid_gmsh.cpp)
target_link_libraries(medmesh_cad PRIVATE medmesh_core Eigen3::Eigen OpenMP::OpenMP_CXX ${GMSH_LIBRARY})
target_include_directories(medmesh_cad PRIVATE ${GMSH_INCLUDE_DIR})
target_link_options(medmesh_cad PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
set_target_properties(medmesh_cad PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# ---------------------------------------------------------------- applications (subdivide/)
add_library(medmesh_subdivide
  subdivide/subdivide.cpp
  subdivide/kernels_2d.cpp
  subdivide/medial_subdivision_2d.cpp
  subdivide/kernels_io.cpp
  subdivide/sweep_recognition.cpp
  subdivide/mapped_recognition.cpp
  subdivide/solid_decomposition.cpp
  subdivide/coplanar_cuts.cpp
  subdivide/seam_split.cpp
  subdivide/occ_cuts.cpp
)
target_include_directories(medmesh_subdivide PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(medmesh_subdivide PUBLIC medmesh_core ${CMAKE_DL_LIBS} PRIVATE Boost::headers)
target_compile_definitions(medmesh_subdivide PRIVATE MEDMESH_OCC_MODULE="$<TARGET_FILE:medmesh_occ>")
add_dependencies(medmesh_subdivide medmesh_occ)

# The OCC cuts of the solid decomposition (occ::fragment, STEP export): a Gmsh module loaded by
# subdivide/occ_cuts.cpp, like the CAD reader.
add_library(medmesh_occ MODULE subdivide/occ_cuts_gmsh.cpp)
target_include_directories(medmesh_occ PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${GMSH_INCLUDE_DIR})
target_link_libraries(medmesh_occ PRIVATE medmesh_core OpenMP::OpenMP_CXX ${GMSH_LIBRARY})
target_link_options(medmesh_occ PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
set_target_properties(medmesh_occ PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# ---------------------------------------------------------------- meshers and writers (meshing/)
add_library(medmesh_meshing
  meshing/mesh.cpp
  meshing/cell_topology.cpp
  meshing/quality.cpp
  meshing/mesh_writers.cpp
  meshing/write_msh.cpp
  meshing/write_vtu.cpp
  meshing/write_inp.cpp
  meshing/interval_assignment.cpp
  meshing/quad_mesher_2d.cpp
  meshing/kernel_intervals.cpp
  meshing/size_field.cpp
  meshing/mesh_svg.cpp
  meshing/sweep_mesher.cpp
  meshing/mapped_hex_mesher.cpp
  meshing/tet_mesher.cpp
  meshing/kernel_mesher.cpp
  meshing/mesh_assembly_check.cpp
)
target_include_directories(medmesh_meshing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(medmesh_meshing PUBLIC medmesh_subdivide ${CMAKE_DL_LIBS})
target_compile_definitions(medmesh_meshing PRIVATE MEDMESH_TETGEN_MODULE="$<TARGET_FILE:medmesh_tetgen>")
target_compile_definitions(medmesh_meshing PRIVATE MEDMESH_GMSH_SURFACE_MODULE="$<TARGET_FILE:medmesh_gmsh_surface>")
add_dependencies(medmesh_meshing medmesh_tetgen medmesh_gmsh_surface)

# TetGen as a module opened with RTLD_DEEPBIND by meshing/tet_mesher.cpp: libgmsh carries its own,
# different TetGen classes under the same symbol names (see meshing/detail/tetgen_call.hpp).
add_library(medmesh_tetgen MODULE meshing/tetgen_module.cpp)
target_include_directories(medmesh_tetgen PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${TETGEN_INCLUDE_DIR})
target_link_libraries(medmesh_tetgen PRIVATE ${TETGEN_LIBRARY})
target_link_options(medmesh_tetgen PRIVATE -Wl,--no-undefined)
set_target_properties(medmesh_tetgen PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Gmsh's 2D mesher on the faces of fragmented kernels (meshing/kernel_mesher.cpp), a module like
# the CAD reader: Gmsh stays out of programs that do not mesh kernels.
add_library(medmesh_gmsh_surface MODULE meshing/gmsh_surface_module.cpp)
target_include_directories(medmesh_gmsh_surface PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${GMSH_INCLUDE_DIR})
target_link_libraries(medmesh_gmsh_surface PRIVATE medmesh_core ${GMSH_LIBRARY})
target_link_options(medmesh_gmsh_surface PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
set_target_properties(medmesh_gmsh_surface PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# ---------------------------------------------------------------- the command
add_executable(medmesh
  src/cli/main.cpp
  src/cli/cmd_medial.cpp
  src/cli/cmd_inspect.cpp
  src/cli/cmd_subdivide.cpp
  src/cli/cmd_quad.cpp
  src/cli/solid_pipeline.cpp
  src/cli/cmd_mesh.cpp
)
target_link_libraries(medmesh PRIVATE medmesh_meshing CLI11::CLI11 OpenMP::OpenMP_CXX)
add_dependencies(medmesh medmesh_cad)  # loaded at run time for CAD files

if(MEDMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
