# Install rules and the CMake/pkg-config package files (included from the top CMakeLists.txt).
include(CMakePackageConfigHelpers)

set(_modules serial engine stats structure format theory scene ensemble fitting analysis reports app)
# roughgas::roughgas: every module (the executable target is called roughgas, hence _all).
add_library(roughgas_all INTERFACE)
set_target_properties(roughgas_all PROPERTIES EXPORT_NAME roughgas)
foreach(_m ${_modules})
  target_link_libraries(roughgas_all INTERFACE roughgas_${_m})
endforeach()
add_library(roughgas::roughgas ALIAS roughgas_all)
target_compile_features(roughgas_all INTERFACE cxx_std_20)  # as each module: the headers are C++20

install(TARGETS roughgas_all EXPORT roughgasTargets)
install(TARGETS roughgas RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT roughgasTargets NAMESPACE roughgas::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/roughgas)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/roughgasConfig.cmake.in
  ${CMAKE_BINARY_DIR}/roughgasConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/roughgas)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/roughgasConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/roughgasConfig.cmake
              ${CMAKE_BINARY_DIR}/roughgasConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/roughgas)

# pkg-config: the module libraries in link order (highest first), then the system libraries.
set(_libs "")
foreach(_m app reports analysis version fitting ensemble scene theory format structure stats engine serial)
  string(APPEND _libs " -lroughgas_${_m}")
endforeach()
configure_file(${CMAKE_CURRENT_LIST_DIR}/roughgas.pc.in ${CMAKE_BINARY_DIR}/roughgas.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/roughgas.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

install(DIRECTORY ${CMAKE_SOURCE_DIR}/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/roughgas/scenes)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/roughgas/docs)
install(FILES ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/ARCHITECTURE.md
              ${CMAKE_SOURCE_DIR}/LICENSE ${CMAKE_SOURCE_DIR}/CITATION.cff
        DESTINATION ${CMAKE_INSTALL_DATADIR}/roughgas)
