add_executable(dextrack main.cpp render.cpp deploy_cli.cpp mine_cli.cpp mpi_ranks.cpp)
# `dextrack mine` spreads a mining stage over MPI ranks (OpenMPI from Debian).
find_package(MPI REQUIRED COMPONENTS C)
# The app links no engine: render.cpp asks a physics plugin with the render capability to draw.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
target_link_libraries(dextrack PRIVATE dextrack_core CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::PNG MPI::MPI_C)
dextrack_warnings(dextrack)
install(TARGETS dextrack RUNTIME DESTINATION bin)
