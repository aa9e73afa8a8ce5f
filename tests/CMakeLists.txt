# One GoogleTest executable for the unit tests (fewer links, faster build), test files found by
# glob so that a new tests/<folder>/test_*.cpp needs no edit here.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB MEDMESH_UNIT_TESTS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/core/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/geometry/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/io/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/medial/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/toolkit/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/subdivide/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/meshing/test_*.cpp)
add_executable(medmesh_tests ${MEDMESH_UNIT_TESTS} support/test_faces.cpp support/analytic_solids.cpp
  support/box_medial.cpp support/test_solids.cpp)
target_include_directories(medmesh_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Gmsh directly: the CAD tests build their inputs with the Gmsh API (read_cad_face itself loads
# the medmesh_cad module).
target_link_libraries(medmesh_tests PRIVATE medmesh_meshing GTest::gtest_main ${GMSH_LIBRARY} OpenMP::OpenMP_CXX)
target_include_directories(medmesh_tests PRIVATE ${GMSH_INCLUDE_DIR})
add_dependencies(medmesh_tests medmesh_cad)
target_compile_definitions(medmesh_tests PRIVATE
  MEDMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MEDMESH_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
gtest_discover_tests(medmesh_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# End-to-end tests of the medmesh command (run the built executable, check outputs with
# Debian's /usr/bin/python3 where an independent reader is needed).
file(GLOB MEDMESH_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.cpp)
if(MEDMESH_CLI_TESTS)
  add_executable(medmesh_cli_tests ${MEDMESH_CLI_TESTS} support/test_faces.cpp)
  target_include_directories(medmesh_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(medmesh_cli_tests PRIVATE medmesh_meshing GTest::gtest_main)
  target_compile_definitions(medmesh_cli_tests PRIVATE
    MEDMESH_EXE="$<TARGET_FILE:medmesh>"
    MEDMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MEDMESH_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  add_dependencies(medmesh_cli_tests medmesh)
  gtest_discover_tests(medmesh_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()

if(MEDMESH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# The metric code of the quad benchmark against Gmsh (tests/benchmarks/quad_vs_gmsh.py), checked on
# hand-made meshes with Debian's /usr/bin/python3 (meshio, numpy, gmsh).
if(EXISTS /usr/bin/python3)
  add_test(NAME quad_benchmark_metrics
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/test_quad_metrics.py)
  set_tests_properties(quad_benchmark_metrics PROPERTIES TIMEOUT 120)
  # Issue 5, item 11: CalculiX (calculix-ccx, from scripts/setup-deps) solves a cantilever meshed all-hex
  # by `medmesh mesh`; the tip deflection must be within 3% of Euler-Bernoulli.
  add_test(NAME calculix_cantilever
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_calculix_cantilever.py $<TARGET_FILE:medmesh>
                   ${CMAKE_CURRENT_BINARY_DIR}/calculix_cantilever)
  set_tests_properties(calculix_cantilever PROPERTIES TIMEOUT 300)
  # Issue 5, item 10: generated parts and every shared model meshed, each output checked independently
  # (meshio, numpy, Gmsh's reader): conformal, no inverted element, volume within 0.5%, physical groups.
  add_test(NAME mesh_parts
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_mesh_parts.py $<TARGET_FILE:medmesh>
                   ${CMAKE_CURRENT_BINARY_DIR}/mesh_parts ${PROJECT_SOURCE_DIR}/../shared/models)
  set_tests_properties(mesh_parts PROPERTIES TIMEOUT 900)
endif()
