# From replica results to the numbers a user sees: estimates with errors, the steady-state
# verdict, distribution fits, theory for a scene.
roughgas_module(analysis roughgas_ensemble roughgas_fitting roughgas_theory roughgas_format
                nlohmann_json::nlohmann_json)
# roughgas::version() (analysis/version.hpp), generated at every build.
add_library(roughgas_version STATIC ${ROUGHGAS_VERSION_CPP})
add_library(roughgas::version ALIAS roughgas_version)
add_dependencies(roughgas_version roughgas_git_version)
set_target_properties(roughgas_version PROPERTIES EXPORT_NAME version)
target_include_directories(roughgas_version PRIVATE ${CMAKE_SOURCE_DIR})
install(TARGETS roughgas_version EXPORT roughgasTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
target_link_libraries(roughgas_analysis PUBLIC roughgas_version)
