# Google Benchmark programs. Not registered with ctest: run them by hand or with scripts/bench-medial.
find_package(benchmark REQUIRED)

# The 2D medial axis against the raw Boost.Polygon segment Voronoi diagram it is built on.
add_executable(bench_medial_2d bench_medial_2d.cpp ../support/test_faces.cpp)
target_include_directories(bench_medial_2d PRIVATE ${PROJECT_SOURCE_DIR}/tests)
# Boost::headers: the raw benchmark includes Boost.Polygon itself (medmesh_core keeps it private).
target_link_libraries(bench_medial_2d PRIVATE medmesh_core benchmark::benchmark Boost::headers)
