# tandemtune::fit — the Takagi–Sugeno model, the Ceres fitter and the exporters (issue 4). For now
# only the target and its dependencies, so the build proves they are found.
add_library(tandemtune_fit INTERFACE)
add_library(tandemtune::fit ALIAS tandemtune_fit)
target_link_libraries(tandemtune_fit INTERFACE tandemtune::core Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json)
