# corvus_optimize: the deterministic optimum of a scenario's transcription by a real NLP solver
# (NLopt's SLSQP, Debian's libnlopt-cxx-dev), the reference a trained policy's optimality gap is
# measured against. Over corvus_sim; no DDS.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
add_library(corvus_optimize STATIC low_thrust_optimum.cpp)
corvus_headers(corvus_optimize DIRS optimize)
target_link_libraries(corvus_optimize PUBLIC corvus_sim PRIVATE PkgConfig::NLOPT)
